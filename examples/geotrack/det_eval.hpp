// SPDX-License-Identifier: MIT
/// @file The command-line edge of `geotrack det-eval`: its CLI11 options (names, help, defaults,
/// checks) and the typed evaluation options they give; reading the sets, pairing and scoring
/// them and the JSON are the application layer's (geotrack/app/evaluate.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/app/evaluate.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::cli {

/// The arguments of `geotrack det-eval` as the command line gives them.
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

/// WxH -> (W, H) in px; "" -> unset. @throws Error naming --image-size.
[[nodiscard]] inline std::optional<std::pair<double, double>> parse_image_size(const std::string& s) {
  if (s.empty()) return std::nullopt;
  const auto [w, h] = io::parse_wxh(s, {"", 0, "--image-size"});
  if (!(w > 0 && h > 0)) throw make_error({"", 0, "--image-size"}, "must be positive", s);
  return std::pair{w, h};
}

/// The typed evaluation options of the parsed arguments. @throws Error naming the option.
[[nodiscard]] inline DetectionEvalConfig detection_eval_config(const DetEvalArgs& a) {
  DetectionEvalConfig c;
  c.format = parse_detection_set_format(a.format, {"", 0, "--format"});
  if (!a.gt_format.empty()) c.gt_format = parse_detection_set_format(a.gt_format, {"", 0, "--gt-format"});
  if (!a.pred_format.empty()) c.pred_format = parse_detection_set_format(a.pred_format, {"", 0, "--pred-format"});
  c.classes = a.classes;
  if (!a.names.empty())
    for (const auto f : io::split(a.names, ',')) c.names.emplace_back(f);
  c.conf = a.conf;
  c.image_size = parse_image_size(a.image_size);
  c.gsd_cm = a.gsd_cm;
  c.tail = parse_pr_tail(a.tail, {"", 0, "--tail"});
  c.group_ties = a.group_ties;
  c.coco_zero_based = a.zero_based;
  return c;
}

}  // namespace geotrack::cli
