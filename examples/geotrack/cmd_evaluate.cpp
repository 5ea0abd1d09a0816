// SPDX-License-Identifier: MIT
/// @file `geotrack evaluate`: accuracy of an extraction against a synthetic flight's ground truth
/// (positional deviation d_P, speed/acceleration differences, length/width errors, MOT metrics of
/// the pixel tracks, stabilisation corner error and HEA), as a table like the paper's Table
/// tab:av_error or one JSON object (docs/accuracy.md).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "command.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/sim/evaluate.hpp"

namespace cmd_evaluate {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

struct EvalArgs {
  std::string extracted, truth, run_dir, truth_dir, tracks, truth_mot, vid_transf, truth_vid_transf, frame_size, out;
  double fps = 30000.0 / 1001.0;
  bool json = false, check = false;
  sim::EvaluationOptions options{};
};

/// The one file in `dir` whose name ends with `suffix` and satisfies `ok`; "" when none.
std::string find_one(const fs::path& dir, const std::string& suffix, bool (*ok)(const std::string&)) {
  std::string found;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (!e.is_regular_file() || n.size() < suffix.size() ||
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0 || !ok(n))
      continue;
    if (!found.empty())
      throw make_error({dir.string()}, "more than one file ending in " + suffix + "; name them explicitly", n);
    found = e.path().string();
  }
  return found;
}
bool any(const std::string&) { return true; }
/// Not one of the run folder's other products that share a suffix with the track file (.txt) or
/// the dataset CSV (.csv).
bool main_product(const std::string& n) {
  for (const char* p : {"_vid_transf", "_geo_transf", "_warps", "_reg_sigma", "_registration", "batch_report"})
    if (n.find(p) != std::string::npos) return false;
  return true;
}

std::string fmt(double x, int d) {
  if (!std::isfinite(x)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, x);
  return b;
}

struct Target {
  const char* name;
  bool ok;
  std::string value, bound;
};

void run(EvalArgs a) {
  double frame_w = 3840, frame_h = 2160;
  if (!a.truth_dir.empty()) {
    const fs::path t(a.truth_dir);
    if (a.truth.empty()) a.truth = (t / "truth" / "trajectories.csv").string();
    if (a.truth_mot.empty()) a.truth_mot = (t / "truth" / "tracks_mot.txt").string();
    if (a.truth_vid_transf.empty()) a.truth_vid_transf = (t / "truth" / "vid_transf.txt").string();
    if (fs::exists(t / "synth.json")) {
      try {
        const auto j = nlohmann::json::parse(io::read_file(t / "synth.json"));
        frame_w = j.at("frame_w").get<double>(), frame_h = j.at("frame_h").get<double>();
        a.fps = j.at("fps").get<double>();
      } catch (const nlohmann::json::exception& e) {  // malformed, a missing key or a wrong type
        throw make_error({(t / "synth.json").string()}, std::string("not a synth.json of geotrack synth: ") + e.what());
      }
    }
  }
  if (!a.run_dir.empty()) {
    const fs::path r(a.run_dir);
    if (!fs::is_directory(r)) throw make_error({a.run_dir}, "--run: not a folder");
    if (a.extracted.empty()) a.extracted = find_one(r, ".csv", main_product);
    if (a.vid_transf.empty()) a.vid_transf = find_one(r, "_vid_transf.txt", any);
    if (a.tracks.empty()) a.tracks = find_one(r, ".txt", main_product);
  }
  if (!a.frame_size.empty()) {
    const auto [w, h] = io::parse_wxh(a.frame_size, {"", 0, "--frame-size"});
    frame_w = w, frame_h = h;
  }
  if (a.truth.empty() || (a.extracted.empty() && a.tracks.empty() && a.vid_transf.empty()))
    throw make_error({"", 0, "inputs"}, "need EXTRACTED.csv and TRUTH.csv, or --run RUN_DIR --truth SYNTH_DIR");

  // without a dataset CSV (a run of extract only) the trajectory part is left out
  const bool has_traj = !a.extracted.empty();
  sim::Evaluation e;
  if (has_traj)
    e = sim::evaluate_trajectories(io::read_dataset(a.extracted), io::read_dataset(a.truth), a.fps, a.options);
  if (!a.tracks.empty() && !a.truth_mot.empty() && fs::exists(a.truth_mot))
    sim::add_mot_metrics(e, io::read_mot(a.truth_mot), sim::mot_of_tracks(io::read_tracks(a.tracks)));
  if (!a.vid_transf.empty() && !a.truth_vid_transf.empty() && fs::exists(a.truth_vid_transf))
    sim::add_stabilisation(e, io::read_vid_transf(a.vid_transf), io::read_vid_transf(a.truth_vid_transf), frame_w,
                           frame_h, a.options);

  // the accuracy targets (docs/accuracy.md; 60-second default flight)
  std::vector<Target> targets;
  if (has_traj)
    targets = {
        {"position_dev_m_mean < 0.3", e.position_dev_m.mean < 0.3, fmt(e.position_dev_m.mean, 3), "< 0.3"},
        {"|speed_diff_kmh_mean| <= 0.5", std::abs(e.speed_diff_kmh.mean) <= 0.5, fmt(e.speed_diff_kmh.mean, 3),
         "within +-0.5"},
        {"speed_diff_kmh_sd < 1.5", e.speed_diff_kmh.sd < 1.5, fmt(e.speed_diff_kmh.sd, 3), "< 1.5"},
        {"length_err_m_median (cars) < 0.3", e.length_err_m_median < 0.3, fmt(e.length_err_m_median, 3), "< 0.3"},
        {"width_err_m_median (cars) < 0.15", e.width_err_m_median < 0.15, fmt(e.width_err_m_median, 3), "< 0.15"}};
  if (e.has_stabilisation) targets.push_back({"hea_1px >= 0.98", e.hea_1px >= 0.98, fmt(e.hea_1px, 4), ">= 0.98"});
  if (e.has_mot) targets.push_back({"idf1 >= 0.98", e.idf1 >= 0.98, fmt(e.idf1, 4), ">= 0.98"});
  bool all_ok = true;
  for (const auto& t : targets) all_ok = all_ok && t.ok;

  std::string text;
  if (a.json) {
    nlohmann::ordered_json j;
    const auto num = [](double x) {
      return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
    };
    j["trajectories_evaluated"] = has_traj;
    j["vehicles_truth"] = e.vehicles_truth;
    j["vehicles_extracted"] = e.vehicles_extracted;
    j["vehicles_matched"] = e.vehicles_matched;
    j["position_dev_m_mean"] = num(e.position_dev_m.mean);
    j["position_dev_m_sd"] = num(e.position_dev_m.sd);
    j["position_samples"] = e.position_dev_m.n;
    j["speed_diff_kmh_mean"] = num(e.speed_diff_kmh.mean);
    j["speed_diff_kmh_sd"] = num(e.speed_diff_kmh.sd);
    j["speed_samples"] = e.speed_diff_kmh.n;
    j["accel_diff_mps2_mean"] = num(e.accel_diff_mps2.mean);
    j["accel_diff_mps2_sd"] = num(e.accel_diff_mps2.sd);
    j["length_err_m_median"] = num(e.length_err_m_median);
    j["width_err_m_median"] = num(e.width_err_m_median);
    j["length_err_m_median_signed"] = num(e.length_err_m_median_signed);
    j["width_err_m_median_signed"] = num(e.width_err_m_median_signed);
    j["length_err_m_median_all_classes"] = num(e.length_err_m_median_all);
    j["width_err_m_median_all_classes"] = num(e.width_err_m_median_all);
    j["dimension_class"] = a.options.dimension_class;
    j["dimension_vehicles"] = e.dimension_vehicles;
    j["class_accuracy"] = num(e.class_accuracy);
    j["trajectory_length_m_mean"] = e.trajectory_length_m_mean;
    j["trajectory_duration_s_mean"] = e.trajectory_duration_s_mean;
    j["hea_1px"] = num(e.hea_1px);
    j["corner_err_px_mean"] = num(e.corner_err_px_mean);
    j["corner_err_px_median"] = num(e.corner_err_px_median);
    j["corner_err_px_max"] = num(e.corner_err_px_max);
    j["stabilisation_frames"] = e.stabilisation_frames;
    j["idf1"] = num(e.idf1);
    j["idp"] = num(e.idp);
    j["idr"] = num(e.idr);
    j["mota"] = num(e.mota);
    j["hota"] = num(e.hota);
    j["id_switches"] = e.id_switches;
    j["targets_met"] = all_ok;
    text = j.dump(2) + "\n";
  } else {
    char b[512];
    text += "Accuracy against the synthetic ground truth (cf. paper Table tab:av_error)\n";
    std::snprintf(b, sizeof b,
                  "vehicles: %zu true, %zu extracted, %zu matched (%.1f %%) within %.1f m on >= %zu frames\n\n",
                  e.vehicles_truth, e.vehicles_extracted, e.vehicles_matched,
                  e.vehicles_truth ? 100.0 * e.vehicles_matched / e.vehicles_truth : 0.0, a.options.match_radius_m,
                  a.options.min_common_frames);
    text += b;
    if (!has_traj) text += "NOTE: no dataset CSV in the run (extract only): trajectory accuracy not evaluated\n\n";
    text += "| quantity | value |\n|---|---|\n";
    text += "| Positional deviation d_P (m), mean +- sd | " + fmt(e.position_dev_m.mean, 3) + " +- " +
            fmt(e.position_dev_m.sd, 3) + " (" + std::to_string(e.position_dev_m.n) + " samples) |\n";
    text += "| Speed difference true - extracted (km/h), mean +- sd | " + fmt(e.speed_diff_kmh.mean, 3) + " +- " +
            fmt(e.speed_diff_kmh.sd, 3) + " (" + std::to_string(e.speed_diff_kmh.n) + " samples) |\n";
    text += "| Acceleration difference extracted - true (m/s^2), mean +- sd | " + fmt(e.accel_diff_mps2.mean, 3) +
            " +- " + fmt(e.accel_diff_mps2.sd, 3) + " |\n";
    text += "| Length error, class " + std::to_string(a.options.dimension_class) + ", median abs (signed) (m) | " +
            fmt(e.length_err_m_median, 3) + " (" + fmt(e.length_err_m_median_signed, 3) + "), " +
            std::to_string(e.dimension_vehicles) + " vehicles |\n";
    text += "| Width error, class " + std::to_string(a.options.dimension_class) + ", median abs (signed) (m) | " +
            fmt(e.width_err_m_median, 3) + " (" + fmt(e.width_err_m_median_signed, 3) + ") |\n";
    text += "| Length / width error, all classes, median abs (m) | " + fmt(e.length_err_m_median_all, 3) + " / " +
            fmt(e.width_err_m_median_all, 3) + " |\n";
    text += "| Class accuracy of matched vehicles | " + fmt(e.class_accuracy, 4) + " |\n";
    text += "| Trajectory length (m) / duration (s), mean | " + fmt(e.trajectory_length_m_mean, 1) + " / " +
            fmt(e.trajectory_duration_s_mean, 1) + " |\n";
    if (e.has_stabilisation)
      text += "| Stabilisation corner error (px), mean / median / max; HEA@1px | " + fmt(e.corner_err_px_mean, 3) +
              " / " + fmt(e.corner_err_px_median, 3) + " / " + fmt(e.corner_err_px_max, 3) + "; " + fmt(e.hea_1px, 4) +
              " (" + std::to_string(e.stabilisation_frames) + " frames) |\n";
    if (e.has_mot)
      text += "| Pixel tracks: IDF1 / IDP / IDR, MOTA, HOTA, ID switches | " + fmt(e.idf1, 4) + " / " + fmt(e.idp, 4) +
              " / " + fmt(e.idr, 4) + ", " + fmt(e.mota, 4) + ", " + fmt(e.hota, 4) + ", " +
              std::to_string(e.id_switches) + " |\n";
    text += "\n| target (60-s default flight) | measured | met |\n|---|---|---|\n";
    for (const auto& t : targets)
      text += std::string("| ") + t.name + " | " + t.value + " | " + (t.ok ? "yes" : "NO") + " |\n";
  }
  std::fputs(text.c_str(), stdout);
  if (!a.out.empty()) io::write_file_atomic(a.out, text);
  if (a.check && !all_ok) throw Error("evaluate: some accuracy targets are not met (see the table)");
}

void setup(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand(
      "evaluate",
      "Accuracy of extracted trajectories against a synthetic flight's truth (docs/accuracy.md).\n"
      "Forms: `evaluate EXTRACTED.csv TRUTH.csv [--tracks T --truth-mot M --vid-transf V --truth-vid-transf TV]`\n"
      "or `evaluate --run RUN_DIR --truth SYNTH_DIR` (files found by name).");
  cmd->add_option("extracted", a->extracted, "Extracted dataset CSV (geotrack georeference / batch output)");
  cmd->add_option("truth_csv", a->truth, "True dataset CSV (SYNTH_DIR/truth/trajectories.csv)");
  cmd->add_option("--run", a->run_dir,
                  "Run folder with <stem>.csv, <stem>.txt and <stem>_vid_transf.txt; default none");
  cmd->add_option("--truth", a->truth_dir, "Synthetic flight folder (geotrack synth --out); default none");
  cmd->add_option("--tracks", a->tracks,
                  "Track file of the run (pixel tracks) for MOT metrics; default: found in --run");
  cmd->add_option("--truth-mot", a->truth_mot, "True MOT file; default SYNTH_DIR/truth/tracks_mot.txt");
  cmd->add_option("--vid-transf", a->vid_transf, "Estimated _vid_transf.txt; default: found in --run");
  cmd->add_option("--truth-vid-transf", a->truth_vid_transf,
                  "True vid_transf.txt; default SYNTH_DIR/truth/vid_transf.txt");
  cmd->add_option("--frame-size", a->frame_size,
                  "Frame size WxH in px for the corner error; default from synth.json, else 3840x2160");
  cmd->add_option("--fps", a->fps,
                  "Frame rate in frames/s (trajectory durations); default from synth.json, else 29.97");
  cmd->add_option("--match-radius", a->options.match_radius_m, "Matching radius in m; default 2");
  cmd->add_option("--min-common-frames", a->options.min_common_frames,
                  "Frames within the radius needed to match; default 15");
  cmd->add_option("--hea-epsilon", a->options.hea_epsilon_px, "HEA threshold in px; default 1");
  cmd->add_option("--dimension-class", a->options.dimension_class,
                  "Class of the headline length/width errors; default 0 (cars)");
  cmd->add_flag("--json", a->json, "Print one JSON object instead of the table; default off");
  cmd->add_option("--out", a->out, "Also write the table (or JSON) to this file; default none");
  cmd->add_flag("--check", a->check,
                "Exit with status 1 when an accuracy target (docs/accuracy.md) is not met; default off");
  cmd->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("evaluate", setup);

}  // namespace cmd_evaluate
