// SPDX-License-Identifier: MIT
/// @file `geotrack det-eval GT PRED`: scores predicted boxes against ground truth (paper §3.2,
/// Table 3): prints precision, recall, mAP@50 and mAP@50-95 per class, the box-centre error, and
/// writes the normalised confusion matrix and the PR curves as PNG; `--json` prints the numbers.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "command.hpp"
#include "det_eval.hpp"
#include "plot/detection_figures.hpp"

namespace cmd_det_eval {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

void run(const cli::DetEvalArgs& a) {
  const cli::DetectionEvalConfig c = cli::detection_eval_config(a);
  const cli::DetectionEvalRun r = cli::evaluate_detection_files(a.gt, a.pred, c);
  const auto& gt = r.gt;
  const auto& rep = r.report;
  if (r.pred_only > 0 && !cli::global_options().quiet)
    std::fprintf(
        stderr, "geotrack det-eval: warning: %zu prediction file(s) have no ground truth (scored as false positives)\n",
        r.pred_only);

  std::map<ClassId, std::string> names = gt.class_names;
  if (names.empty()) {
    const auto paper = cli::detection_voc_options(c).class_names;
    for (std::size_t i = 0; i < paper.size(); ++i) names[static_cast<ClassId>(i)] = paper[i];
  }
  const auto name_of = [&](ClassId c) {
    const auto it = names.find(c);
    return it == names.end() ? std::to_string(c) : it->second;
  };

  if (!a.no_plots) {
    const fs::path dir(a.plots);
    const cli::plot::Output o{.width_px = 900, .height_px = 760, .svg = a.svg};
    cli::plot::confusion_matrix_figure(dir / "confusion_matrix.png", rep.confusion, name_of, o);
    cli::plot::pr_curve_figure(dir / "pr_curve.png", rep, name_of, o);
  }

  if (a.json) {
    std::cout << cli::detection_json(rep).dump(2) << '\n';
    return;
  }
  std::printf("%-12s %7s %9s %9s %7s %7s %10s\n", "Class", "Images", "Instances", "Precision", "Recall", "mAP@50",
              "mAP@50-95");
  // Images column: all images for "all", the images whose ground truth has the class otherwise.
  std::map<ClassId, std::size_t> images_with;
  for (const auto& [n, im] : gt.images) {
    std::set<ClassId> cs;
    for (const auto& d : im.boxes) cs.insert(d.class_id);
    for (const auto c : cs) ++images_with[c];
  }
  const auto line = [&](const std::string& n, std::size_t n_images, const metrics::ClassMetrics& m) {
    std::printf("%-12s %7zu %9zu %9.3f %7.3f %7.3f %10.3f\n", n.c_str(), n_images, m.n_gt, m.precision, m.recall,
                m.ap50, m.ap50_95);
  };
  line("all", gt.images.size(), rep.all);
  for (const auto& c : rep.classes) line(name_of(c.class_id), images_with[c.class_id], c);
  if (rep.status != Status::ok)
    std::printf("status: %s (no ground-truth box)\n", std::string(to_string(rep.status)).c_str());
  std::printf("box-centre error: %.2f +- %.2f px", rep.center.mean_px, rep.center.sd_px);
  if (a.gsd_cm > 0) std::printf(" (%.1f +- %.1f cm)", rep.center.mean_cm, rep.center.sd_cm);
  std::printf(" over %zu matched boxes (IoU >= 0.5, conf >= %g)\n", rep.center.n, a.conf);
  if (!a.no_plots) std::printf("figures: %s/confusion_matrix.png, %s/pr_curve.png\n", a.plots.c_str(), a.plots.c_str());
}

void setup(CLI::App& app) {
  auto args = std::make_shared<cli::DetEvalArgs>();
  auto* cmd = app.add_subcommand("det-eval",
                                 "Score predicted boxes against ground truth (precision, recall, mAP@50, mAP@50-95, "
                                 "confusion matrix, box-centre error; paper Table 3)");
  cmd->add_option("GT", args->gt, "Ground truth: a YOLO label folder, a Pascal VOC XML folder or a COCO JSON file")
      ->required();
  cmd->add_option("PRED", args->pred, "Predictions, same kinds (YOLO lines `class xc yc w h conf`; COCO results array)")
      ->required();
  cli::add_det_eval_options(cmd, *args);
  cmd->add_flag("--json", args->json, "Print the metrics as JSON instead of the table (default off)");
  cmd->add_option("--plots", args->plots, "Folder for confusion_matrix.png and pr_curve.png (default det-eval)");
  cmd->add_flag("--no-plots", args->no_plots, "Do not write the figures (default off)");
  cmd->add_flag("--svg", args->svg, "Also write SVG figures (default off)");
  cmd->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("det-eval", setup);

}  // namespace cmd_det_eval
