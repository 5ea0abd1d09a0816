// SPDX-License-Identifier: MIT
/// @file `geotrack check-dataset`: plausibility checks of an extracted dataset CSV (Appendix C).
#include <cstdio>

#include "command.hpp"
#include "geotrack/core/csv_table.hpp"
#include "geotrack/wrangling/dataset_checks.hpp"
#include "wrangling_common.hpp"

namespace cmd_check_dataset {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string csv, id_map;
  std::int64_t trace = -1;
  bool json = false;
  geotrack::wrangling::DatasetCheckOptions opt;
};

/// "hh:mm:ss.sss" -> seconds.
double parse_local_time(const std::string& s, const geotrack::SourceLocation& where) {
  int h = 0, m = 0;
  double sec = 0;
  if (std::sscanf(s.c_str(), "%d:%d:%lf", &h, &m, &sec) != 3)
    throw geotrack::make_error(where, "expected hh:mm:ss.sss", s);
  return h * 3600.0 + m * 60.0 + sec;
}

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto& o = args->opt;
  auto* cmd = app.add_subcommand("check-dataset",
                                 "Check a dataset CSV: speed/acceleration outliers per class, track jumps, "
                                 "duplicate rows; --trace follows an aggregated ID to its clip. Exit 3 on errors");
  cmd->add_option("CSV", args->csv, "Dataset CSV (per video, with Frame_Number, or aggregated, with Local_Time)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--max-speed", o.max_speed_kmh,
                  "Speed limits per class car,bus,truck,motorcycle (km/h, default 130,100,110,140)")
      ->expected(4)
      ->delimiter(',');
  cmd->add_option("--max-accel", o.max_abs_accel, "|Acceleration| limits per class (m/s^2, default 8,4,5,9)")
      ->expected(4)
      ->delimiter(',');
  cmd->add_option("--max-implied-speed", o.max_implied_speed_kmh,
                  "Consecutive-row speed above which a track jumps (km/h, default 200)");
  cmd->add_option("--fps", o.fps, "Frame rate for Frame_Number timing (frames/s, default 29.97002997)");
  cmd->add_option(
      "--trace", args->trace,
      "Aggregated vehicle ID to trace back to its source clip and original ID; default: none (run the checks)");
  cmd->add_option("--id-map", args->id_map,
                  "ID map written by `geotrack aggregate` (Vehicle_ID,Source,Original_ID; default CSV with _ids.csv)");
  cmd->add_flag("--json", args->json, "Print the findings as JSON");
  cmd->callback([args] {
    const geotrack::io::CsvTable csv(args->csv);
    if (args->trace >= 0) {
      const std::string map = args->id_map.empty()
                                  ? std::filesystem::path(args->csv).replace_extension("").string() + "_ids.csv"
                                  : args->id_map;
      const auto o = geotrack::wrangling::trace_vehicle(geotrack::io::CsvTable(map), args->trace);
      if (!o) throw geotrack::make_error({map}, "vehicle not in the ID map", geotrack::value_text(args->trace));
      std::printf("vehicle %lld comes from %s, original ID %lld\n", static_cast<long long>(o->aggregated_id),
                  o->source.c_str(), static_cast<long long>(o->original_id));
      return;
    }
    const auto id = csv.integers("Vehicle_ID"), cls = csv.integers("Vehicle_Class");
    const auto x = csv.numbers("Local_X"), y = csv.numbers("Local_Y");
    const auto v = csv.has("Vehicle_Speed") ? csv.numbers("Vehicle_Speed") : std::vector<double>{};
    const auto a = csv.has("Vehicle_Acceleration") ? csv.numbers("Vehicle_Acceleration") : std::vector<double>{};
    std::vector<double> t(csv.size());
    if (csv.has("Frame_Number")) {
      const auto f = csv.integers("Frame_Number");
      for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<double>(f[i]) / args->opt.fps;
    } else {
      const std::size_t c = csv.require("Local_Time");
      for (std::size_t i = 0; i < t.size(); ++i)
        t[i] = parse_local_time(csv.text(i, c), {csv.file(), csv.line_of(i), "Local_Time"});
    }
    const auto f = geotrack::wrangling::check_dataset({id, t, cls, v, a, x, y}, args->opt);
    if (geotrack::cli::print_findings(f, args->json) > 0) throw CLI::RuntimeError(3);
  });
}

GEOTRACK_REGISTER_COMMAND("check-dataset", setup);

}  // namespace cmd_check_dataset
