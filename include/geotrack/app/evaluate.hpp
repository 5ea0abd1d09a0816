// SPDX-License-Identifier: MIT
/// @file Evaluations as library calls: detection sets scored against ground truth (precision,
/// recall, mAP; `geotrack det-eval`, `geotrack.metrics.detection`): the typed options, reading
/// YOLO, COCO or VOC sets, pairing the images by name, the JSON of the metrics; and the JSON of a
/// MOT evaluation (`geotrack mot-eval --json`, `geotrack.metrics.mot`).
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "geotrack/app/yaml_values.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/io/coco.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "geotrack/io/voc.hpp"
#include "geotrack/metrics/detection.hpp"
#include "geotrack/metrics/mot.hpp"

namespace geotrack::app {

/// The form of a detection set: a YOLO label folder, a COCO JSON file, a Pascal VOC XML folder,
/// or `automatic` (a .json file is COCO, a folder of .xml VOC, of .txt YOLO).
enum class DetectionSetFormat : std::uint8_t { automatic, yolo, coco, voc };

namespace detail {
inline constexpr const char* kDetectionSetFormatNames[] = {"auto", "yolo", "coco", "voc"};
}  // namespace detail

[[nodiscard]] constexpr std::string_view to_string(DetectionSetFormat f) noexcept {
  return detail::kDetectionSetFormatNames[static_cast<int>(f)];
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline DetectionSetFormat parse_detection_set_format(std::string_view s,
                                                                   const SourceLocation& where = {"", 0, "format"}) {
  return detail::parse_enum<DetectionSetFormat>(detail::kDetectionSetFormatNames, s, where,
                                                "expected auto, yolo, coco or voc");
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline metrics::PrTail parse_pr_tail(std::string_view s, const SourceLocation& where = {"", 0, "tail"}) {
  if (s == "ramp") return metrics::PrTail::ramp_to_zero;
  if (s == "step") return metrics::PrTail::step_to_zero;
  throw make_error(where, "expected ramp or step", std::string(s));
}

/// The options of a detection evaluation (defaults: the YOLO validators' conventions, paper
/// Table 3).
struct DetectionEvalConfig {
  DetectionSetFormat format = DetectionSetFormat::automatic;  ///< format of both sets; default auto
  std::optional<DetectionSetFormat> gt_format;                ///< format of the ground truth only; unset = format
  std::optional<DetectionSetFormat> pred_format;              ///< format of the predictions only; unset = format
  std::vector<ClassId> classes;                               ///< evaluate only these class ids; empty = all
  /// Class names by id, for VOC names and the table; empty = car, bus, truck, motorcycle,
  /// pedestrian, bicycle (COCO: its categories)
  std::vector<std::string> names;
  /// Confidence threshold of precision, recall, confusion matrix and centre error (unitless),
  /// [0, 1]; AP uses every prediction; default 0.25
  double conf = 0.25;
  /// Image size (width, height) in px for YOLO labels; unset = the image beside each label file,
  /// or the ground truth's size
  std::optional<std::pair<double, double>> image_size;
  double gsd_cm = 0;  ///< ground sampling distance (cm/px) for the centre error in cm, >= 0; 0 = none
  /// PR curve beyond the last recall: ramp (to (1, 0), the YOLO validators', default) or step
  /// (precision 0, COCO-style)
  metrics::PrTail tail = metrics::PrTail::ramp_to_zero;
  bool group_ties = false;       ///< one PR point per distinct confidence; default off: one per prediction
  bool coco_zero_based = false;  ///< map COCO categories to 0..K-1 in id order; default off: class = category_id
};

/// Checks the options' values. @throws Error naming the key and the value.
inline void validate(const DetectionEvalConfig& c) {
  if (!(c.conf >= 0 && c.conf <= 1)) throw make_error({"", 0, "conf"}, "must be in [0, 1]", value_text(c.conf));
  if (!(c.gsd_cm >= 0)) throw make_error({"", 0, "gsd_cm"}, "must be >= 0 cm/px", value_text(c.gsd_cm));
  if (c.image_size && !(c.image_size->first > 0 && c.image_size->second > 0))
    throw make_error({"", 0, "image_size"}, "must be positive",
                     value_text(c.image_size->first) + "x" + value_text(c.image_size->second));
}

/// The format of a detection set from its path. @throws Error naming the path when it says nothing.
[[nodiscard]] inline DetectionSetFormat detect_detection_format(const std::filesystem::path& p) {
  if (std::filesystem::is_regular_file(p) && p.extension() == ".json") return DetectionSetFormat::coco;
  if (std::filesystem::is_directory(p)) {
    std::size_t xml = 0, txt = 0;
    for (const auto& e : std::filesystem::directory_iterator(p))
      xml += e.path().extension() == ".xml", txt += e.path().extension() == ".txt";
    if (xml > 0 && xml >= txt) return DetectionSetFormat::voc;
    if (txt > 0) return DetectionSetFormat::yolo;
  }
  throw make_error({p.string()},
                   "cannot tell the format (a .json file is COCO, a folder of .xml VOC, of .txt YOLO); pass --format");
}

/// The size of the image beside a YOLO label file: same stem in the label folder, or in the
/// `images` folder of an Ultralytics layout (`.../labels/x.txt` -> `.../images/x.jpg`); zero when
/// there is none. @throws Error naming an image that cannot be read.
[[nodiscard]] inline io::ImageSize size_from_image(const std::filesystem::path& label) {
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

/// The evaluator's options of a configuration.
[[nodiscard]] inline metrics::DetectionEvaluator::Options detection_eval_options(const DetectionEvalConfig& c) {
  return {.conf_threshold = c.conf,
          .tail = c.tail,
          .group_ties = c.group_ties,
          .gsd_cm_per_px = c.gsd_cm,
          .classes = c.classes};
}

/// The class names of a configuration (default: the paper's six classes).
[[nodiscard]] inline io::VocOptions detection_voc_options(const DetectionEvalConfig& c) {
  io::VocOptions voc;
  if (!c.names.empty()) voc.class_names = c.names;
  return voc;
}

namespace detail {
inline io::DetectionSet read_detection_set(const std::string& path, DetectionSetFormat format,
                                           const DetectionEvalConfig& c, const io::VocOptions& voc,
                                           const io::DetectionSet* gt_set, const io::CocoDataset* gt_coco,
                                           std::optional<io::CocoDataset>* coco_out) {
  const io::CocoOptions coco_opt{.zero_based_categories = c.coco_zero_based};
  if (format == DetectionSetFormat::coco) {
    if (gt_coco) return io::read_coco_results(path, *gt_coco, coco_opt);
    *coco_out = io::read_coco_dataset(path, coco_opt);
    return (*coco_out)->set;
  }
  if (format == DetectionSetFormat::voc) return io::read_voc_folder(path, voc);
  return io::read_yolo_folder(path, [&](const std::filesystem::path& label) -> io::ImageSize {
    if (gt_set) {
      const auto it = gt_set->images.find(label.stem().string());
      if (it != gt_set->images.end() && it->second.width > 0) return {it->second.width, it->second.height};
    }
    if (c.image_size) return {c.image_size->first, c.image_size->second};
    return size_from_image(label);
  });
}
}  // namespace detail

/// What evaluating two detection sets gave.
struct DetectionEvalRun {
  io::DetectionSet gt;              ///< the ground truth as read
  metrics::DetectionReport report;  ///< the scores
  std::size_t pred_only = 0;        ///< prediction files without a ground-truth image (scored as false positives)
};

/// Reads the ground truth `gt` and the predictions `pred` (formats from `c` or guessed), pairs
/// the images by name and scores them. @throws Error naming the file for unreadable or
/// inconsistent inputs, or the key of a bad option.
[[nodiscard]] inline DetectionEvalRun evaluate_detection_files(const std::string& gt, const std::string& pred,
                                                               const DetectionEvalConfig& c) {
  validate(c);
  const auto gt_format = c.gt_format                                 ? *c.gt_format
                         : c.format == DetectionSetFormat::automatic ? detect_detection_format(gt)
                                                                     : c.format;
  const auto pred_format = c.pred_format                               ? *c.pred_format
                           : c.format == DetectionSetFormat::automatic ? detect_detection_format(pred)
                                                                       : c.format;
  if (gt_format == DetectionSetFormat::automatic || pred_format == DetectionSetFormat::automatic)
    throw make_error({"", 0, "--format"}, "auto is for format, not gt_format or pred_format", "auto");
  const io::VocOptions voc = detection_voc_options(c);
  DetectionEvalRun run;
  std::optional<io::CocoDataset> coco_gt;
  run.gt = detail::read_detection_set(gt, gt_format, c, voc, nullptr, nullptr, &coco_gt);
  if (pred_format == DetectionSetFormat::coco && !coco_gt)
    throw make_error({pred}, "COCO predictions need COCO ground truth (the image ids refer to it)");
  std::optional<io::CocoDataset> unused;
  const auto p = detail::read_detection_set(pred, pred_format, c, voc, &run.gt, coco_gt ? &*coco_gt : nullptr, &unused);

  // Pair images by name; an image without predictions has none, a prediction without GT image is
  // scored as false positives.
  std::vector<metrics::EvalImage> images;
  for (const auto& [name, im] : run.gt.images) {
    const auto it = p.images.find(name);
    images.push_back({im.boxes, it == p.images.end() ? Detections{} : it->second.boxes});
  }
  for (const auto& [name, im] : p.images)
    if (!run.gt.images.count(name)) images.push_back({{}, im.boxes}), ++run.pred_only;
  run.report = metrics::DetectionEvaluator(detection_eval_options(c)).evaluate(images);
  return run;
}

namespace detail {
inline nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
inline nlohmann::json detection_metrics_json(const metrics::ClassMetrics& m) {
  return {{"precision", number_or_null(m.precision)},
          {"recall", number_or_null(m.recall)},
          {"ap50", number_or_null(m.ap50)},
          {"ap50_95", number_or_null(m.ap50_95)}};
}
}  // namespace detail

/// The JSON of `geotrack det-eval --json`: all, classes by id, the centre error (NaN as null).
[[nodiscard]] inline nlohmann::json detection_json(const metrics::DetectionReport& rep) {
  nlohmann::json j;
  j["all"] = detail::detection_metrics_json(rep.all);
  j["classes"] = nlohmann::json::object();
  for (const auto& c : rep.classes) j["classes"][std::to_string(c.class_id)] = detail::detection_metrics_json(c);
  j["center_error_px_mean"] = detail::number_or_null(rep.center.mean_px);
  j["center_error_px_sd"] = detail::number_or_null(rep.center.sd_px);
  return j;
}

/// The scores of a MOT evaluation by their usual names (MOTA, MOTP, IDF1, HOTA, ...; the
/// py-motmetrics / TrackEval names), as `geotrack mot-eval --json` prints them.
[[nodiscard]] inline nlohmann::ordered_json mot_eval_json(const metrics::MotEvaluation& e) {
  const auto& c = e.clear;
  const auto& i = e.identity;
  const auto& h = e.hota;
  return {{"IDF1", i.idf1},
          {"IDP", i.idp},
          {"IDR", i.idr},
          {"Recall", c.recall},
          {"Precision", c.precision},
          {"GT", c.num_unique_objects},
          {"MT", c.mostly_tracked},
          {"PT", c.partially_tracked},
          {"ML", c.mostly_lost},
          {"FP", c.false_positives},
          {"FN", c.misses},
          {"IDSW", c.id_switches},
          {"FM", c.fragmentations},
          {"MOTA", c.mota},
          {"MOTP", c.motp},
          {"HOTA", h.hota},
          {"DetA", h.det_a},
          {"AssA", h.ass_a_mean},
          {"LocA", h.loc_a_mean},
          {"DetRe", h.det_re},
          {"DetPr", h.det_pr},
          {"AssRe", h.ass_re_mean},
          {"AssPr", h.ass_pr_mean},
          {"frames", c.num_frames},
          {"gt_boxes", c.num_objects},
          {"tracker_boxes", c.num_predictions}};
}

}  // namespace geotrack::app
