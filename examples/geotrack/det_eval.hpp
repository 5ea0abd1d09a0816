// SPDX-License-Identifier: MIT
/// @file The logic of `geotrack det-eval`, shared by the program and the Python module
/// (`geotrack.metrics.detection`): its options (names, defaults), reading ground truth and
/// predictions in YOLO, COCO or VOC form, pairing the images by name, and the JSON of the metrics.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/io/coco.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "geotrack/io/voc.hpp"
#include "geotrack/metrics/detection.hpp"

namespace geotrack::cli {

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

/// Adds the evaluation options (everything but GT, PRED, --json and the figure options) to `cmd`.
inline void add_det_eval_options(CLI::App* cmd, DetEvalArgs& a) {
  cmd->add_option("--format", a.format,
                  "Format of both: yolo, coco, voc or auto (default auto: .json = coco, "
                  "folder of .xml = voc, folder of .txt = yolo)")
      ->check(CLI::IsMember({"auto", "yolo", "coco", "voc"}));
  cmd->add_option("--gt-format", a.gt_format, "Format of GT only (overrides --format; default: --format)")
      ->check(CLI::IsMember({"yolo", "coco", "voc"}));
  cmd->add_option("--pred-format", a.pred_format, "Format of PRED only (overrides --format; default: --format)")
      ->check(CLI::IsMember({"yolo", "coco", "voc"}));
  cmd->add_option("--classes", a.classes, "Evaluate only these class ids, e.g. --classes 0 1 2 3 (default: all)");
  cmd->add_option("--names", a.names,
                  "Comma-separated class names by id, for VOC names and the table "
                  "(default: car,bus,truck,motorcycle,pedestrian,bicycle; COCO: its categories)");
  cmd->add_option("--conf", a.conf,
                  "Confidence threshold of precision, recall, confusion matrix and centre error "
                  "(unitless, default 0.25; AP uses every prediction)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--image-size", a.image_size,
                  "Image size WxH in px for YOLO labels (default: read from the "
                  "image beside each label file, or the GT's size)");
  cmd->add_option("--gsd", a.gsd_cm, "Ground sampling distance in cm/px for the centre error in cm (default 0 = none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--tail", a.tail,
                  "PR curve beyond the last recall: ramp (to (1, 0), the YOLO validators' "
                  "convention, default) or step (precision 0, COCO-style)")
      ->check(CLI::IsMember({"ramp", "step"}));
  cmd->add_flag("--group-ties", a.group_ties, "One PR point per distinct confidence (default off: one per prediction)");
  cmd->add_flag("--coco-zero-based", a.zero_based,
                "Map COCO categories to 0..K-1 in id order (default off: class = category_id)");
}

inline std::string detect_detection_format(const std::filesystem::path& p) {
  if (std::filesystem::is_regular_file(p) && p.extension() == ".json") return "coco";
  if (std::filesystem::is_directory(p)) {
    std::size_t xml = 0, txt = 0;
    for (const auto& e : std::filesystem::directory_iterator(p))
      xml += e.path().extension() == ".xml", txt += e.path().extension() == ".txt";
    if (xml > 0 && xml >= txt) return "voc";
    if (txt > 0) return "yolo";
  }
  throw make_error({p.string()},
                   "cannot tell the format (a .json file is COCO, a folder of .xml VOC, of .txt YOLO); pass --format");
}

/// WxH -> size; "" -> nullopt.
inline std::optional<io::ImageSize> parse_image_size(const std::string& s) {
  if (s.empty()) return std::nullopt;
  const auto [w, h] = io::parse_wxh(s, {"", 0, "--image-size"});
  if (!(w > 0 && h > 0)) throw make_error({"", 0, "--image-size"}, "must be positive", s);
  return io::ImageSize{w, h};
}

/// The size of the image beside a YOLO label file: same stem in the label folder, or in the
/// `images` folder of an Ultralytics layout (`.../labels/x.txt` -> `.../images/x.jpg`).
inline io::ImageSize size_from_image(const std::filesystem::path& label) {
  std::vector<std::filesystem::path> dirs{label.parent_path()};
  if (label.parent_path().filename() == "labels") dirs.push_back(label.parent_path().parent_path() / "images");
  for (const auto& d : dirs)
    for (const char* ext : {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".JPG", ".PNG"}) {
      const std::filesystem::path img = d / (label.stem().string() + ext);
      if (!std::filesystem::exists(img)) continue;
      const cv::Mat m = cv::imread(img.string(), cv::IMREAD_UNCHANGED);
      if (m.empty()) throw make_error({img.string()}, "cannot read the image to get its size");
      return {static_cast<double>(m.cols), static_cast<double>(m.rows)};
    }
  return {};
}

inline io::DetectionSet read_detection_set(const std::string& path, const std::string& format, const DetEvalArgs& a,
                                           const io::VocOptions& voc, const io::DetectionSet* gt_set,
                                           const io::CocoDataset* gt_coco, std::optional<io::CocoDataset>* coco_out) {
  const io::CocoOptions coco_opt{.zero_based_categories = a.zero_based};
  if (format == "coco") {
    if (gt_coco) return io::read_coco_results(path, *gt_coco, coco_opt);
    *coco_out = io::read_coco_dataset(path, coco_opt);
    return (*coco_out)->set;
  }
  if (format == "voc") return io::read_voc_folder(path, voc);
  if (format == "yolo") {
    const auto fixed = parse_image_size(a.image_size);
    return io::read_yolo_folder(path, [&](const std::filesystem::path& label) -> io::ImageSize {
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

inline nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

inline nlohmann::json detection_metrics_json(const metrics::ClassMetrics& m) {
  return {{"precision", number_or_null(m.precision)},
          {"recall", number_or_null(m.recall)},
          {"ap50", number_or_null(m.ap50)},
          {"ap50_95", number_or_null(m.ap50_95)}};
}

/// The evaluator's options of the parsed arguments.
[[nodiscard]] inline metrics::DetectionEvaluator::Options detection_eval_options(const DetEvalArgs& a) {
  return {.conf_threshold = a.conf,
          .tail = a.tail == "step" ? metrics::PrTail::step_to_zero : metrics::PrTail::ramp_to_zero,
          .group_ties = a.group_ties,
          .gsd_cm_per_px = a.gsd_cm,
          .classes = a.classes};
}

/// The class names of --names (default: the paper's six classes).
[[nodiscard]] inline io::VocOptions detection_voc_options(const DetEvalArgs& a) {
  io::VocOptions voc;
  if (!a.names.empty()) {
    voc.class_names.clear();
    for (const auto f : io::split(a.names, ',')) voc.class_names.emplace_back(f);
  }
  return voc;
}

/// What evaluating two sets gave.
struct DetEvalRun {
  io::DetectionSet gt;
  metrics::DetectionReport report;
  std::size_t pred_only = 0;  ///< prediction files without a ground-truth image (scored as false positives)
};

/// Reads GT and PRED (formats from the options or guessed), pairs the images by name and scores
/// them. @throws Error naming the file for unreadable or inconsistent inputs.
[[nodiscard]] inline DetEvalRun evaluate_detection_files(const DetEvalArgs& a) {
  const auto gt_format = !a.gt_format.empty() ? a.gt_format
                         : a.format == "auto" ? detect_detection_format(a.gt)
                                              : a.format;
  const auto pred_format = !a.pred_format.empty() ? a.pred_format
                           : a.format == "auto"   ? detect_detection_format(a.pred)
                                                  : a.format;
  const io::VocOptions voc = detection_voc_options(a);
  DetEvalRun run;
  std::optional<io::CocoDataset> coco_gt;
  run.gt = read_detection_set(a.gt, gt_format, a, voc, nullptr, nullptr, &coco_gt);
  if (pred_format == "coco" && !coco_gt)
    throw make_error({a.pred}, "COCO predictions need COCO ground truth (the image ids refer to it)");
  std::optional<io::CocoDataset> unused;
  const auto pred = read_detection_set(a.pred, pred_format, a, voc, &run.gt, coco_gt ? &*coco_gt : nullptr, &unused);

  // Pair images by name; an image without predictions has none, a prediction without GT image is
  // scored as false positives.
  std::vector<metrics::EvalImage> images;
  for (const auto& [name, im] : run.gt.images) {
    const auto it = pred.images.find(name);
    images.push_back({im.boxes, it == pred.images.end() ? Detections{} : it->second.boxes});
  }
  for (const auto& [name, im] : pred.images)
    if (!run.gt.images.count(name)) images.push_back({{}, im.boxes}), ++run.pred_only;
  run.report = metrics::DetectionEvaluator(detection_eval_options(a)).evaluate(images);
  return run;
}

/// The JSON of `geotrack det-eval --json` (NaN as null).
[[nodiscard]] inline nlohmann::json detection_json(const metrics::DetectionReport& rep) {
  nlohmann::json j;
  j["all"] = detection_metrics_json(rep.all);
  j["classes"] = nlohmann::json::object();
  for (const auto& c : rep.classes) j["classes"][std::to_string(c.class_id)] = detection_metrics_json(c);
  j["center_error_px_mean"] = number_or_null(rep.center.mean_px);
  j["center_error_px_sd"] = number_or_null(rep.center.sd_px);
  return j;
}

}  // namespace geotrack::cli
