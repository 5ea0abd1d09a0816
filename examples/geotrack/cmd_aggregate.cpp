// SPDX-License-Identifier: MIT
/// @file `geotrack aggregate`: merge the per-video CSVs of one (date, location, session) recorded
/// by several drones into one file (paper §3.6.3): Local_Time, Drone_ID, unique vehicle IDs.
#include <cstdio>
#include <regex>

#include "command.hpp"
#include "geotrack/io/aggregate.hpp"

namespace cmd_aggregate {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::vector<std::string> inputs;
  std::string out;
};

/// `PATH[:DRONE]`; without a number the drone is the first path component like `D7`.
geotrack::io::AggregateInput parse_input(const std::string& s) {
  const auto colon = s.rfind(':');
  if (colon != std::string::npos && colon + 1 < s.size() &&
      s.find_first_not_of("0123456789", colon + 1) == std::string::npos)
    return {s.substr(0, colon), std::stoll(s.substr(colon + 1))};
  static const std::regex drone("^[Dd]([0-9]+)$");
  for (const auto& part : std::filesystem::path(s)) {
    std::smatch m;
    const std::string p = part.string();
    if (std::regex_match(p, m, drone)) return {s, std::stoll(m[1].str())};
  }
  throw geotrack::make_error({"", 0, "inputs"}, "give the drone as PATH:ID (no D<n> folder in the path)", s);
}

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "aggregate", "Merge per-video dataset CSVs of one session across drones (Local_Time, Drone_ID, unique IDs)");
  c->add_option("inputs", args->inputs,
                "Per-video CSVs as PATH[:DRONE_ID] (default drone: a D<n> folder in the path), merged in this order")
      ->required();
  c->add_option("--out,-o", args->out, "Aggregated CSV, e.g. 2022-10-04_S_AM1.csv (written atomically)")->required();
  c->callback([args] {
    std::vector<geotrack::io::AggregateInput> in;
    for (const auto& s : args->inputs) in.push_back(parse_input(s));
    const auto r = geotrack::io::aggregate_csvs(in);
    geotrack::io::write_file_atomic(args->out, r.csv);
    if (!geotrack::cli::global_options().quiet)
      std::fprintf(stderr, "geotrack aggregate: %zu files, %zu rows -> %s\n", in.size(), r.rows, args->out.c_str());
  });
}

GEOTRACK_REGISTER_COMMAND("aggregate", setup);

}  // namespace cmd_aggregate
