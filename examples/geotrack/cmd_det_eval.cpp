// SPDX-License-Identifier: MIT
/// @file `geotrack det-eval GT PRED`: scores predicted boxes against ground truth (paper §3.2,
/// Table 3): prints precision, recall, mAP@50 and mAP@50-95 per class, the box-centre error, and
/// writes the normalised confusion matrix and the PR curves as PNG; `--json` prints the numbers.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "command.hpp"
#include "geotrack/io/coco.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "geotrack/io/voc.hpp"
#include "geotrack/metrics/detection.hpp"
#include "plot/detection_figures.hpp"

namespace {

namespace fs = std::filesystem;
using namespace geotrack;

struct DetEvalArgs {
  std::string gt, pred;
  std::string format = "auto", gt_format, pred_format;
  std::vector<ClassId> classes;
  std::string names;
  double conf = 0.25;
  bool json = false;
  std::string image_size;
  double gsd_cm = 0;
  std::string plots = "det-eval";
  bool no_plots = false;
  bool svg = false;
  std::string tail = "ramp";
  bool group_ties = false;
  bool zero_based = false;
};

std::string detect_format(const fs::path& p) {
  if (fs::is_regular_file(p) && p.extension() == ".json") return "coco";
  if (fs::is_directory(p)) {
    std::size_t xml = 0, txt = 0;
    for (const auto& e : fs::directory_iterator(p)) xml += e.path().extension() == ".xml", txt += e.path().extension() == ".txt";
    if (xml > 0 && xml >= txt) return "voc";
    if (txt > 0) return "yolo";
  }
  throw make_error({p.string()}, "cannot tell the format (a .json file is COCO, a folder of .xml VOC, of .txt YOLO); pass --format");
}

/// WxH -> size; "" -> nullopt.
std::optional<io::ImageSize> parse_size(const std::string& s) {
  if (s.empty()) return std::nullopt;
  const auto x = s.find('x');
  if (x == std::string::npos) throw make_error({"", 0, "--image-size"}, "expected WxH", s);
  const double w = io::parse_double(s.substr(0, x), {"", 0, "--image-size"});
  const double h = io::parse_double(s.substr(x + 1), {"", 0, "--image-size"});
  if (!(w > 0 && h > 0)) throw make_error({"", 0, "--image-size"}, "must be positive", s);
  return io::ImageSize{w, h};
}

/// The size of the image beside a YOLO label file: same stem in the label folder, or in the
/// `images` folder of an Ultralytics layout (`.../labels/x.txt` -> `.../images/x.jpg`).
io::ImageSize size_from_image(const fs::path& label) {
  std::vector<fs::path> dirs{label.parent_path()};
  if (label.parent_path().filename() == "labels") dirs.push_back(label.parent_path().parent_path() / "images");
  for (const auto& d : dirs)
    for (const char* ext : {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".JPG", ".PNG"}) {
      const fs::path img = d / (label.stem().string() + ext);
      if (!fs::exists(img)) continue;
      const cv::Mat m = cv::imread(img.string(), cv::IMREAD_UNCHANGED);
      if (m.empty()) throw make_error({img.string()}, "cannot read the image to get its size");
      return {static_cast<double>(m.cols), static_cast<double>(m.rows)};
    }
  return {};
}

io::DetectionSet read_set(const std::string& path, const std::string& format, const DetEvalArgs& a,
                          const io::VocOptions& voc, const io::DetectionSet* gt_set, const io::CocoDataset* gt_coco,
                          std::optional<io::CocoDataset>* coco_out) {
  const io::CocoOptions coco_opt{.zero_based_categories = a.zero_based};
  if (format == "coco") {
    if (gt_coco) return io::read_coco_results(path, *gt_coco, coco_opt);
    *coco_out = io::read_coco_dataset(path, coco_opt);
    return (*coco_out)->set;
  }
  if (format == "voc") return io::read_voc_folder(path, voc);
  if (format == "yolo") {
    const auto fixed = parse_size(a.image_size);
    return io::read_yolo_folder(path, [&](const fs::path& label) -> io::ImageSize {
      if (gt_set) {
        const auto it = gt_set->images.find(label.stem().string());
        if (it != gt_set->images.end() && it->second.width > 0) return {it->second.width, it->second.height};
      }
      if (fixed) return *fixed;
      return size_from_image(label);
    });
  }
  throw make_error({"", 0, "--format"}, "unknown format (yolo, coco, voc, auto)", format);
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json metrics_json(const metrics::ClassMetrics& m) {
  return {{"precision", number_or_null(m.precision)}, {"recall", number_or_null(m.recall)},
          {"ap50", number_or_null(m.ap50)}, {"ap50_95", number_or_null(m.ap50_95)}};
}

void run(const DetEvalArgs& a) {
  const auto gt_format = !a.gt_format.empty() ? a.gt_format : a.format == "auto" ? detect_format(a.gt) : a.format;
  const auto pred_format = !a.pred_format.empty() ? a.pred_format : a.format == "auto" ? detect_format(a.pred) : a.format;
  io::VocOptions voc;
  if (!a.names.empty()) {
    voc.class_names.clear();
    for (const auto f : io::split(a.names, ',')) voc.class_names.emplace_back(f);
  }
  std::optional<io::CocoDataset> coco_gt;
  const auto gt = read_set(a.gt, gt_format, a, voc, nullptr, nullptr, &coco_gt);
  if (pred_format == "coco" && !coco_gt)
    throw make_error({a.pred}, "COCO predictions need COCO ground truth (the image ids refer to it)");
  std::optional<io::CocoDataset> unused;
  const auto pred = read_set(a.pred, pred_format, a, voc, &gt, coco_gt ? &*coco_gt : nullptr, &unused);

  // Pair images by name; an image without predictions has none, a prediction without GT image is
  // reported and scored as false positives.
  std::vector<metrics::EvalImage> images;
  std::size_t pred_only = 0;
  for (const auto& [name, im] : gt.images) {
    const auto it = pred.images.find(name);
    images.push_back({im.boxes, it == pred.images.end() ? Detections{} : it->second.boxes});
  }
  for (const auto& [name, im] : pred.images)
    if (!gt.images.count(name)) images.push_back({{}, im.boxes}), ++pred_only;
  if (pred_only > 0 && !cli::global_options().quiet)
    std::fprintf(stderr, "geotrack det-eval: warning: %zu prediction file(s) have no ground truth (scored as false positives)\n", pred_only);

  metrics::DetectionEvaluator::Options opt{
      .conf_threshold = a.conf,
      .tail = a.tail == "step" ? metrics::PrTail::step_to_zero : metrics::PrTail::ramp_to_zero,
      .group_ties = a.group_ties,
      .gsd_cm_per_px = a.gsd_cm,
      .classes = a.classes};
  const auto rep = metrics::DetectionEvaluator(opt).evaluate(images);

  std::map<ClassId, std::string> names = gt.class_names;
  if (names.empty()) {
    const auto paper = voc.class_names;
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
    nlohmann::json j;
    j["all"] = metrics_json(rep.all);
    j["classes"] = nlohmann::json::object();
    for (const auto& c : rep.classes) j["classes"][std::to_string(c.class_id)] = metrics_json(c);
    j["center_error_px_mean"] = number_or_null(rep.center.mean_px);
    j["center_error_px_sd"] = number_or_null(rep.center.sd_px);
    std::cout << j.dump(2) << '\n';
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
  if (rep.status != Status::ok) std::printf("status: %s (no ground-truth box)\n", std::string(to_string(rep.status)).c_str());
  std::printf("box-centre error: %.2f +- %.2f px", rep.center.mean_px, rep.center.sd_px);
  if (a.gsd_cm > 0) std::printf(" (%.1f +- %.1f cm)", rep.center.mean_cm, rep.center.sd_cm);
  std::printf(" over %zu matched boxes (IoU >= 0.5, conf >= %g)\n", rep.center.n, a.conf);
  if (!a.no_plots) std::printf("figures: %s/confusion_matrix.png, %s/pr_curve.png\n", a.plots.c_str(), a.plots.c_str());
}

void setup(CLI::App& app) {
  auto args = std::make_shared<DetEvalArgs>();
  auto* cmd = app.add_subcommand("det-eval",
                                 "Score predicted boxes against ground truth (precision, recall, mAP@50, mAP@50-95, "
                                 "confusion matrix, box-centre error; paper Table 3)");
  cmd->add_option("GT", args->gt, "Ground truth: a YOLO label folder, a Pascal VOC XML folder or a COCO JSON file")->required();
  cmd->add_option("PRED", args->pred, "Predictions, same kinds (YOLO lines `class xc yc w h conf`; COCO results array)")->required();
  cmd->add_option("--format", args->format, "Format of both: yolo, coco, voc or auto (default auto: .json = coco, "
                                            "folder of .xml = voc, folder of .txt = yolo)")
      ->check(CLI::IsMember({"auto", "yolo", "coco", "voc"}));
  cmd->add_option("--gt-format", args->gt_format, "Format of GT only (overrides --format; default: --format)")
      ->check(CLI::IsMember({"yolo", "coco", "voc"}));
  cmd->add_option("--pred-format", args->pred_format, "Format of PRED only (overrides --format; default: --format)")
      ->check(CLI::IsMember({"yolo", "coco", "voc"}));
  cmd->add_option("--classes", args->classes, "Evaluate only these class ids, e.g. --classes 0 1 2 3 (default: all)");
  cmd->add_option("--names", args->names, "Comma-separated class names by id, for VOC names and the table "
                                          "(default: car,bus,truck,motorcycle,pedestrian,bicycle; COCO: its categories)");
  cmd->add_option("--conf", args->conf, "Confidence threshold of precision, recall, confusion matrix and centre error "
                                        "(unitless, default 0.25; AP uses every prediction)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--json", args->json, "Print the metrics as JSON instead of the table (default off)");
  cmd->add_option("--image-size", args->image_size, "Image size WxH in px for YOLO labels (default: read from the "
                                                    "image beside each label file, or the GT's size)");
  cmd->add_option("--gsd", args->gsd_cm, "Ground sampling distance in cm/px for the centre error in cm (default 0 = none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--plots", args->plots, "Folder for confusion_matrix.png and pr_curve.png (default det-eval)");
  cmd->add_flag("--no-plots", args->no_plots, "Do not write the figures (default off)");
  cmd->add_flag("--svg", args->svg, "Also write SVG figures (default off)");
  cmd->add_option("--tail", args->tail, "PR curve beyond the last recall: ramp (to (1, 0), the YOLO validators' "
                                        "convention, default) or step (precision 0, COCO-style)")
      ->check(CLI::IsMember({"ramp", "step"}));
  cmd->add_flag("--group-ties", args->group_ties, "One PR point per distinct confidence (default off: one per prediction)");
  cmd->add_flag("--coco-zero-based", args->zero_based, "Map COCO categories to 0..K-1 in id order (default off: class = category_id)");
  cmd->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("det-eval", setup);

}  // namespace
