// SPDX-License-Identifier: MIT
/// @file `geotrack compare-probe`: positional deviation d_P and speed difference of one vehicle of
/// a dataset CSV against a probe vehicle's reference track (paper §4.2, metrics/probe.hpp).
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "config_files.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/metrics/probe.hpp"

namespace cmd_compare_probe {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string dataset, reference, out;
  long long vehicle = 0;
  double min_speed = 1.0;
};

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "compare-probe", "Compare one vehicle's trajectory with a probe vehicle's reference (d_P, speed difference)");
  c->add_option("dataset", a->dataset, "Dataset CSV (geotrack georeference output)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--vehicle-id", a->vehicle, "Vehicle_ID of the probe vehicle in the dataset")->required();
  c->add_option("--reference", a->reference, "Reference CSV with x, y (local CRS, m) and speed (km/h) columns")
      ->required();
  c->add_option("--min-speed", a->min_speed,
                "Leave out speed differences where the reference speed <= this (km/h; default 1)");
  c->add_option("--out,-o", a->out, "JSON report (default: stdout)");
  c->callback([a] {
    using namespace geotrack;
    const auto d = io::read_dataset(a->dataset);
    std::vector<Vec2> traj;
    std::vector<double> speed;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d.vehicle_id[i] == a->vehicle && std::isfinite(d.local_x[i]))
        traj.emplace_back(d.local_x[i], d.local_y[i]), speed.push_back(d.speed_kmh[i]);
    if (traj.empty())
      throw make_error({a->dataset, 0, "Vehicle_ID"}, "no rows for this vehicle", value_text(a->vehicle));
    std::vector<Vec2> ref;
    std::vector<double> rv;
    geotrack::cli::read_probe_reference(a->reference, ref, rv);
    const auto s = metrics::compare_probe(traj, speed, ref, rv, {.min_ref_speed = a->min_speed});
    nlohmann::json j = {{"status", std::string(to_string(s.status))},
                        {"vehicle_id", a->vehicle},
                        {"trajectory_points", traj.size()},
                        {"reference_points", ref.size()},
                        {"d_p_m", {{"mean", s.mean_d_p_m}, {"std", s.std_d_p_m}}},
                        {"dv_kmh", {{"mean", s.mean_dv}, {"std", s.std_dv}, {"samples", s.speed_samples}}}};
    const std::string text = j.dump(2) + "\n";
    if (a->out.empty())
      std::cout << text;
    else
      io::write_file_atomic(a->out, text);
  });
}

GEOTRACK_REGISTER_COMMAND("compare-probe", setup);

}  // namespace cmd_compare_probe
