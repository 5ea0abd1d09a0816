// SPDX-License-Identifier: MIT
/// @file `geotrack tune-smoothing`: a grid search over the speed smoother's parameters (Gaussian
/// sigma; Savitzky-Golay window x order) against a probe vehicle's reference trajectory (paper
/// Appendix B; geo-trax 1.1's smoothing-filter tuning tool): for every setting the vehicle's speeds
/// are recomputed from its raw positions as the dataset computes them and compared with the probe
/// through the matching and metrics of `geotrack compare-probe` (d_P, speed difference). Writes a
/// table of every setting and prints the best (minimum mean |dv|, the paper's criterion).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <numeric>

#include "command.hpp"
#include "config_files.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/metrics/smoothing_tuning.hpp"

namespace cmd_tune_smoothing {  // not anonymous: the program is a unity build (CMakeLists.txt)

using namespace geotrack;

struct Args {
  std::string dataset, reference, out = "tune_smoothing.csv";
  long long vehicle = 0, reference_id = -1;
  std::vector<double> sigmas{1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 25, 30};
  std::vector<int> windows{5, 11, 15, 21, 31, 41, 61};
  std::vector<int> orders{1, 2, 3};
  double fps = 29.97002997, min_speed = 1.0;
  bool smooth_positions = false, json = false;
};

std::string fmt_num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return std::isfinite(x) ? b : "";
}

void run(const Args& a) {
  for (const double s : a.sigmas)
    if (!(s > 0)) throw make_error({"", 0, "--sigmas"}, "every sigma must be > 0", value_text(s));
  for (const int w : a.windows)
    if (w < 1 || w % 2 == 0) throw make_error({"", 0, "--windows"}, "every window must be odd and >= 1", value_text(w));
  for (const int o : a.orders)
    if (o < 0) throw make_error({"", 0, "--orders"}, "every order must be >= 0", value_text(o));
  const auto d = io::read_dataset(a.dataset);
  // The vehicle's usable rows (visible, not interpolated), by frame: what the dataset's speeds use.
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.vehicle_id[i] == a.vehicle && std::isfinite(d.local_x[i]) && std::isfinite(d.local_y[i]) &&
        d.visibility[i] == 1 && !(d.has_interpolated && d.interpolated[i]))
      rows.push_back(i);
  std::stable_sort(rows.begin(), rows.end(), [&](auto x, auto y) { return d.frame[x] < d.frame[y]; });
  std::vector<FrameIndex> frame;
  std::vector<double> x, y, written_kmh;
  std::vector<Vec2> traj;
  for (const auto i : rows) {
    if (!frame.empty() && d.frame[i] == frame.back())
      throw make_error({a.dataset, 0, "Frame_Number"}, "the vehicle has two rows in one frame", value_text(d.frame[i]));
    frame.push_back(d.frame[i]), x.push_back(d.local_x[i]), y.push_back(d.local_y[i]),
        written_kmh.push_back(d.speed_kmh[i]);
    traj.emplace_back(d.local_x[i], d.local_y[i]);
  }
  if (frame.size() < 3)
    throw make_error({a.dataset, 0, "Vehicle_ID"}, "fewer than 3 usable (visible) rows for this vehicle",
                     value_text(a.vehicle));
  std::vector<Vec2> ref;
  std::vector<double> rv;
  if (a.reference_id >= 0) {  // a dataset-layout reference (e.g. a synthetic flight's truth/trajectories.csv)
    const auto r = io::read_dataset(a.reference);
    for (std::size_t i = 0; i < r.size(); ++i)
      if (r.vehicle_id[i] == a.reference_id && std::isfinite(r.local_x[i]))
        ref.emplace_back(r.local_x[i], r.local_y[i]), rv.push_back(r.speed_kmh[i]);
    if (ref.empty())
      throw make_error({a.reference, 0, "Vehicle_ID"}, "no rows for this reference vehicle",
                       value_text(a.reference_id));
  } else {
    cli::read_probe_reference(a.reference, ref, rv);
    if (ref.empty()) throw make_error({a.reference}, "the reference CSV has no rows");
  }
  metrics::TuningGrid g;
  g.sigmas = a.sigmas, g.windows = a.windows, g.orders = a.orders, g.smooth_positions = a.smooth_positions;
  g.kinematics.fps = a.fps, g.probe.min_ref_speed = a.min_speed;
  const auto r = metrics::tune_smoothing(frame, x, y, ref, rv, g);
  if (r.status != Status::ok) throw make_error({a.reference}, "no speed sample above --min-speed for any setting");
  // The speeds as written in the dataset, for comparison.
  const auto written = metrics::compare_probe(traj, written_kmh, ref, rv, g.probe);
  double written_abs = 0;
  for (std::size_t j = 0; j < written.samples.size(); ++j)
    if (rv[j] > a.min_speed && std::isfinite(written.samples[j].dv)) written_abs += std::abs(written.samples[j].dv);
  if (written.speed_samples > 0) written_abs /= static_cast<double>(written.speed_samples);

  std::string csv =
      "filter,sigma,window,order,smooth_positions,mean_d_p_m,std_d_p_m,mean_dv_kmh,std_dv_kmh,mean_abs_dv_kmh,speed_"
      "samples,best\n";
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& row = r.rows[i];
    const bool gauss = row.setting.kind == metrics::SmootherSetting::Kind::gaussian;
    csv += std::string(gauss ? "gaussian" : "savgol") + "," + (gauss ? fmt_num(row.setting.sigma) : "") + "," +
           (gauss ? "" : std::to_string(row.setting.window)) + "," + (gauss ? "" : std::to_string(row.setting.order)) +
           "," + (a.smooth_positions ? "1" : "0") + "," + fmt_num(row.mean_d_p_m) + "," + fmt_num(row.std_d_p_m) + "," +
           fmt_num(row.mean_dv_kmh) + "," + fmt_num(row.std_dv_kmh) + "," + fmt_num(row.mean_abs_dv_kmh) + "," +
           std::to_string(row.speed_samples) + "," + (i == r.best_abs_dv ? "abs_dv" : "") +
           (i == r.best_sd_dv ? (i == r.best_abs_dv ? "+sd_dv" : "sd_dv") : "") + "\n";
  }
  io::write_file_atomic(a.out, csv);
  const auto& b = r.rows[r.best_abs_dv];
  auto row_json = [](const metrics::TuningRow& w) {
    return nlohmann::json{{"setting", w.setting.label()},    {"mean_d_p_m", w.mean_d_p_m},
                          {"std_d_p_m", w.std_d_p_m},        {"mean_dv_kmh", w.mean_dv_kmh},
                          {"std_dv_kmh", w.std_dv_kmh},      {"mean_abs_dv_kmh", w.mean_abs_dv_kmh},
                          {"speed_samples", w.speed_samples}};
  };
  nlohmann::json j = {{"vehicle_id", a.vehicle},
                      {"trajectory_points", frame.size()},
                      {"reference_points", ref.size()},
                      {"settings", r.rows.size()},
                      {"best_abs_dv", row_json(b)},
                      {"best_sd_dv", row_json(r.rows[r.best_sd_dv])},
                      {"best_d_p", row_json(r.rows[r.best_d_p])},
                      {"dataset_speeds",
                       {{"mean_dv_kmh", written.mean_dv},
                        {"std_dv_kmh", written.std_dv},
                        {"mean_abs_dv_kmh", written_abs},
                        {"speed_samples", written.speed_samples}}},
                      {"table", a.out}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  if (cli::global_options().quiet) return;
  std::printf("vehicle %lld: %zu usable rows, %zu reference points, %zu settings\n", a.vehicle, frame.size(),
              ref.size(), r.rows.size());
  std::printf("%-28s %10s %10s %10s %10s\n", "setting", "d_P (m)", "dv (km/h)", "sd dv", "|dv|");
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const auto& w = r.rows[i];
    std::printf("%-28s %10.4f %10.3f %10.3f %10.3f%s\n", w.setting.label().c_str(), w.mean_d_p_m, w.mean_dv_kmh,
                w.std_dv_kmh, w.mean_abs_dv_kmh, i == r.best_abs_dv ? "  <- best |dv|" : "");
  }
  std::printf("%-28s %10s %10.3f %10.3f %10.3f\n", "(speeds of the dataset)", "", written.mean_dv, written.std_dv,
              written_abs);
  std::printf("best: %s (mean |dv| %.3f km/h, dv %.3f +- %.3f km/h, d_P %.4f m); lowest sd of dv: %s\n%s\n",
              b.setting.label().c_str(), b.mean_abs_dv_kmh, b.mean_dv_kmh, b.std_dv_kmh, b.mean_d_p_m,
              r.rows[r.best_sd_dv].setting.label().c_str(), a.out.c_str());
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "tune-smoothing",
      "Grid search of the speed smoother (Gaussian sigma, Savitzky-Golay window/order) against a probe "
      "vehicle: d_P and speed difference per setting, and the best");
  c->add_option("dataset", a->dataset,
                "Dataset CSV (geotrack georeference output) with the probe vehicle's raw positions")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--vehicle-id", a->vehicle, "Vehicle_ID of the probe vehicle in the dataset (required)")->required();
  c->add_option(
       "--reference", a->reference,
       "Reference CSV: x, y (local CRS, m) and speed (km/h) columns as for compare-probe, or a dataset-layout CSV "
       "with --reference-id (required)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--reference-id", a->reference_id,
                "Take the reference from the rows of this Vehicle_ID of a dataset-layout reference (Local_X, Local_Y, "
                "Vehicle_Speed), e.g. a synthetic flight's truth/trajectories.csv (default: every row)");
  c->add_option("--sigmas", a->sigmas, "Gaussian sigmas to try (frames; default 1 2 4 6 8 10 12 14 16 18 20 25 30)");
  c->add_option("--windows", a->windows, "Savitzky-Golay windows to try (frames, odd; default 5 11 15 21 31 41 61)");
  c->add_option("--orders", a->orders,
                "Savitzky-Golay polynomial orders to try (default 1 2 3; pairs with order >= window are left out)");
  c->add_flag("--smooth-positions", a->smooth_positions,
              "Also smooth the positions with each setting, so that d_P depends on it (default off: the dataset keeps "
              "raw positions)");
  c->add_option("--fps", a->fps, "Video frame rate (frames/s; default 29.97002997)");
  c->add_option("--min-speed", a->min_speed,
                "Leave out speed differences where the reference speed <= this (km/h; default 1)");
  c->add_option("--out,-o", a->out, "Table of every setting (CSV; default tune_smoothing.csv)");
  c->add_flag("--json", a->json, "Print the best settings as JSON on stdout instead of the table (default off)");
  c->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("tune-smoothing", setup);

}  // namespace cmd_tune_smoothing
