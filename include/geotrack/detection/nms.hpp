// SPDX-License-Identifier: MIT
/// @file Greedy non-maximum suppression, class-agnostic (the paper's setting, §3.2) and per
/// class, as reusable functions over detections or plain boxes and scores.
#pragma once

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <span>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"

namespace geotrack::detection {

/// Options of non-maximum suppression.
struct NmsOptions {
  double iou_threshold =
      0.7;  ///< a box is suppressed when its IoU with a kept box is > this; [0, 1]; default 0.7 (paper)
  std::size_t max_detections = 300;  ///< keep at most this many boxes (0 = no limit); default 300
  bool class_agnostic = true;        ///< suppress across classes (paper §3.2); false = per class
};

/// @throws Error for a threshold outside [0, 1].
inline void validate(const NmsOptions& o) {
  if (!(o.iou_threshold >= 0.0 && o.iou_threshold <= 1.0))
    throw make_error({"", 0, "iou_threshold"}, "must be in [0, 1]", value_text(o.iou_threshold));
}

/// Greedy NMS: visits boxes by decreasing score (ties: lower index first) and keeps a box unless
/// its IoU with an already kept box of the same group is strictly greater than the threshold.
/// Boxes that are not finite or have no area are dropped. `groups` (optional, one per box) makes
/// suppression per group (per class); empty = class-agnostic.
/// @return indices of the kept boxes, by decreasing score. Complexity O(n log n + n k), k = kept.
[[nodiscard]] inline std::vector<std::size_t> nms_indices(std::span<const Box> boxes, std::span<const double> scores,
                                                          double iou_threshold, std::size_t max_detections = 0,
                                                          std::span<const ClassId> groups = {}) {
  GEOTRACK_ASSERT(boxes.size() == scores.size(), "one score per box");
  GEOTRACK_ASSERT(groups.empty() || groups.size() == boxes.size(), "one group per box or none");
  std::vector<std::size_t> order;
  order.reserve(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i)
    if (boxes[i].is_valid() && scores[i] == scores[i]) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  std::vector<std::size_t> keep;
  for (const std::size_t i : order) {
    if (max_detections != 0 && keep.size() >= max_detections) break;
    bool suppressed = false;
    for (const std::size_t j : keep) {
      if (!groups.empty() && groups[i] != groups[j]) continue;
      if (iou(boxes[i], boxes[j]) > iou_threshold) {
        suppressed = true;
        break;
      }
    }
    if (!suppressed) keep.push_back(i);
  }
  return keep;
}

/// Class-agnostic NMS over detections (paper §3.2). @return kept detections by decreasing score.
[[nodiscard]] inline Detections nms_class_agnostic(std::span<const Detection> dets, double iou_threshold = 0.7,
                                                   std::size_t max_detections = 0) {
  std::vector<Box> boxes;
  std::vector<double> scores;
  boxes.reserve(dets.size()), scores.reserve(dets.size());
  for (const auto& d : dets) boxes.push_back(d.box), scores.push_back(d.score);
  Detections out;
  for (const std::size_t i : nms_indices(boxes, scores, iou_threshold, max_detections)) out.push_back(dets[i]);
  return out;
}

/// Per-class NMS: boxes of different classes never suppress each other.
/// @return kept detections by decreasing score (all classes interleaved).
[[nodiscard]] inline Detections nms_per_class(std::span<const Detection> dets, double iou_threshold = 0.7,
                                              std::size_t max_detections = 0) {
  std::vector<Box> boxes;
  std::vector<double> scores;
  std::vector<ClassId> classes;
  for (const auto& d : dets) boxes.push_back(d.box), scores.push_back(d.score), classes.push_back(d.class_id);
  Detections out;
  for (const std::size_t i : nms_indices(boxes, scores, iou_threshold, max_detections, classes)) out.push_back(dets[i]);
  return out;
}

/// NMS with the options (agnostic or per class, threshold, cap).
[[nodiscard]] inline Detections nms(std::span<const Detection> dets, const NmsOptions& o) {
  return o.class_agnostic ? nms_class_agnostic(dets, o.iou_threshold, o.max_detections)
                          : nms_per_class(dets, o.iou_threshold, o.max_detections);
}

}  // namespace geotrack::detection
