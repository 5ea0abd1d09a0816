// SPDX-License-Identifier: MIT
/// @file `geotrack sweep`: the registration campaign (paper §3.4.3; stabilo-optimize) over a
/// scene folder, resumable, with summary CSV and figure; `--compare` prints a result set next to
/// a stored reference set, `--plot` draws a result set's figure. Parses the options into
/// app::SweepConfig and calls app::run_sweep, app::compare_sweeps or app::plot_sweep_results
/// (include/geotrack/app/sweep.hpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/app/sweep.hpp"

namespace cmd_sweep {  // not anonymous: the program is a unity build (CMakeLists.txt)

/// The typed configuration and the command's files.
struct Args {
  geotrack::app::SweepConfig c;
  std::string spec, scenes, out;
  std::vector<std::string> compare, plot;
};

void run(const Args& a) {
  namespace app = geotrack::app;
  if (!a.compare.empty())
    return (void)std::fputs(app::compare_sweeps(a.compare[0], a.compare[1], a.c.hea_eps).c_str(), stdout);
  if (!a.plot.empty()) return app::plot_sweep_results(a.plot[0], a.plot[1], a.c.hea_eps.front());
  if (a.spec.empty() || a.scenes.empty() || a.out.empty())
    throw geotrack::Error("sweep needs SPEC.json, --scenes DIR and --out DIR (or --compare OUT_DIR REFERENCE_DIR)");
  const app::SweepResult r = app::run_sweep(a.spec, a.scenes, a.out, a.c);
  if (app::global_options().quiet) return;
  std::printf(
      "%zu combinations: %zu computed, %zu skipped (finished before); %lld registrations, %zu dropped; "
      "wall %.1f s on %d thread(s)\n",
      r.selected, r.report.computed, r.report.skipped, r.report.registrations, r.report.dropped, r.report.wall_s,
      a.c.threads);
  std::fputs(geotrack::io::read_file(r.summary_csv).c_str(), stdout);
}

void setup(CLI::App& app) {
  namespace gapp = geotrack::app;
  auto args = std::make_shared<Args>();
  auto& c = args->c;
  auto* cmd = app.add_subcommand("sweep",
                                 "Registration parameter sweep (paper 3.4.3): N distorted trials per scene "
                                 "per combination, resumable; or --compare two result sets");
  cmd->add_option("spec", args->spec,
                  "sweep specification (reference JSON format: lists per parameter, "
                  "per-detector values as objects)");
  cmd->add_option("--scenes", args->scenes,
                  "scene folder: images + YOLO .txt boxes, visited in sorted order (required to run a sweep)");
  cmd->add_option("--out", args->out,
                  "output folder (RUNS.json, %07d.json per combination, summary.csv, sweep.png); "
                  "finished combinations there are skipped (required to run a sweep)");
  cmd->add_option("--threads", c.threads, "worker threads over trials (default 1); results do not depend on it")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--trials", c.trials, "trials per scene (default 0 = the spec's N)")->check(CLI::NonNegativeNumber);
  cmd->add_option_function<std::uint32_t>(
      "--seed", [&c](std::uint32_t v) { c.seed = v; }, "generator seed (default: the spec's seed)");
  cmd->add_option("--hea-eps", c.hea_eps, "HEA thresholds in px, comma-separated (default 1,2); the first is plotted")
      ->delimiter(',');
  cmd->add_option("--batch", c.batch, "combinations sharing one distorted image per trial (default 10)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--runs", c.runs, "only these run numbers, e.g. 9 or 1-10,31 (default all)");
  cmd->add_option("--opencv-threads", c.opencv_threads,
                  "OpenCV's internal threads (default: 1 when --threads > 1, else OpenCV's default)");
  cmd->add_option_function<std::string>(
         "--policies",
         [&c](const std::string& v) {
           c.policies = gapp::parse_campaign_policies(v, {"", 0, "--policies"});
         },
         "exact-fast (geotrack's ORB and, for matcher bf, its exact SIMD Hamming or L2 matcher: "
         "the same estimates, faster) or opencv (cv::ORB and the combination's OpenCV matcher); default exact-fast")
      ->check(CLI::IsMember({"exact-fast", "opencv"}));
  cmd->add_option_function<std::string>(
         "--trial-images",
         [&c](const std::string& v) {
           c.trial_images = gapp::parse_trial_image(v, {"", 0, "--trial-images"});
         },
         "grey (each trial's warp and grey conversion in one exact pass: the registrations see the same "
         "bytes, faster) or colour (the distorted BGR image through cv::warpPerspective); default grey")
      ->check(CLI::IsMember({"grey", "colour"}));
  cmd->add_flag("--no-plot", c.no_plot, "do not draw sweep.png (default: drawn with gnuplot)");
  cmd->add_option("--compare", args->compare,
                  "OUT_DIR REFERENCE_DIR (or a result file): print per combination our "
                  "HEA/MIoU/time next to the reference; default: run the sweep instead")
      ->expected(2);
  cmd->add_option(
         "--plot", args->plot,
         "RESULT_DIR PNG: only draw the figure of a result set (ours or a stored one); default: run the sweep instead")
      ->expected(2);
  cmd->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("sweep", setup);

}  // namespace cmd_sweep
