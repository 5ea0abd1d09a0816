// SPDX-License-Identifier: MIT
/// @file Object-detection metrics of paper §3.2 (Table 3, Fig. confusion_matrix_and_PR_curve):
/// precision and recall at a confidence threshold, AP@50 and AP@50-95 from the 101-point precision
/// envelope, mAP over the classes of the ground truth, a normalised confusion matrix with a
/// background row and column, and the box-centre error of matched predictions (px, cm).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::metrics {

/// The IoU thresholds of AP@50-95: 0.50, 0.55, ..., 0.95 (index 0 is AP@50).
inline constexpr std::array<double, 10> kIouThresholds = {0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95};
/// Number of recall sample points of the precision envelope: 0, 0.01, ..., 1.
inline constexpr std::size_t kRecallPoints = 101;

/// How the precision-recall curve is closed beyond the largest recall reached.
enum class PrTail {
  /// The curve ends at the point (recall 1, precision 0) and is linear up to it: the convention of
  /// the YOLOv5/YOLOv8 validators that produced the paper's Table 3 (default). A perfect detector
  /// scores 0.995, not 1, because the sample at recall 1 is 0.
  ramp_to_zero,
  /// Precision is 0 for recall strictly above the largest recall reached (COCO-style); a perfect
  /// detector scores 1.
  step_to_zero,
};

/// The tail's name: "ramp" (ramp_to_zero) or "step" (step_to_zero).
[[nodiscard]] constexpr std::string_view to_string(PrTail t) noexcept {
  return t == PrTail::step_to_zero ? "step" : "ramp";
}

/// The ground truth and the predictions of one image, in pixels.
struct EvalImage {
  Detections ground_truth;  ///< boxes and classes (score ignored)
  Detections predictions;   ///< boxes, classes and confidences
};

/// Metrics of one class, or of all classes (then the means over the classes of the ground truth).
struct ClassMetrics {
  ClassId class_id = -1;        ///< -1 for the "all" row
  std::size_t n_gt = 0;         ///< ground-truth boxes
  std::size_t n_pred = 0;       ///< predictions with score >= conf_threshold
  std::size_t tp = 0;           ///< true positives at IoU 0.5 among those predictions
  double precision = 0;         ///< tp / n_pred at the confidence threshold (0 when n_pred = 0)
  double recall = 0;            ///< tp / n_gt at the confidence threshold
  double ap50 = 0;              ///< AP at IoU 0.5
  double ap50_95 = 0;           ///< mean AP over IoU 0.50:0.05:0.95
  std::array<double, 10> ap{};  ///< AP at each of kIouThresholds
  /// Precision envelope at IoU 0.5 sampled at recall j / 100, j = 0..100 (the PR-curve figure).
  std::array<double, kRecallPoints> envelope50{};
};

/// Confusion matrix of the predictions above the confidence threshold, matched class-agnostically.
/// Rows are predicted classes, columns true classes; the last row/column is the background.
struct ConfusionMatrix {
  std::vector<ClassId> classes;                  ///< class of each row/column index (background last, not listed)
  std::vector<std::vector<std::size_t>> counts;  ///< [predicted][true], size (classes + 1)^2
  /// Each column divided by its sum (a column of zeros stays zero): the fraction of the true
  /// class's boxes that were predicted as each row (paper Fig. confusion_matrix_and_PR_curve).
  [[nodiscard]] std::vector<std::vector<double>> normalized() const {
    const std::size_t n = counts.size();
    std::vector<std::vector<double>> out(n, std::vector<double>(n, 0.0));
    for (std::size_t c = 0; c < n; ++c) {
      std::size_t sum = 0;
      for (std::size_t r = 0; r < n; ++r) sum += counts[r][c];
      if (sum == 0) continue;
      for (std::size_t r = 0; r < n; ++r) out[r][c] = static_cast<double>(counts[r][c]) / static_cast<double>(sum);
    }
    return out;
  }
};

/// Euclidean distance between the centres of matched prediction / ground-truth pairs.
struct CenterError {
  std::size_t n = 0;  ///< matched pairs (same class, IoU >= 0.5, score >= conf_threshold)
  double mean_px = std::numeric_limits<double>::quiet_NaN();
  double sd_px = std::numeric_limits<double>::quiet_NaN();    ///< population standard deviation
  double mean_cm = std::numeric_limits<double>::quiet_NaN();  ///< NaN without a GSD
  double sd_cm = std::numeric_limits<double>::quiet_NaN();
};

/// Result of DetectionEvaluator::evaluate.
struct [[nodiscard]] DetectionReport {
  Status status = Status::ok;         ///< empty_input when the ground truth has no box
  ClassMetrics all;                   ///< means over `classes` (mAP = all.ap50, all.ap50_95)
  std::vector<ClassMetrics> classes;  ///< one per class present in the ground truth, ascending id
  ConfusionMatrix confusion;
  CenterError center;
};

/// Precision envelope of a precision-recall sequence sampled at recall j / 100 (j = 0..100).
/// The points (recall[i], precision[i]) are in the order of descending confidence. The curve
/// starts at (0, 1); with PrTail::ramp_to_zero it ends at (1, 0). The envelope is the running
/// maximum of the precisions from the right; a sample at recall x is the linear interpolation
/// between the last point with recall <= x and the next one (NumPy `interp` semantics).
/// An empty sequence (no prediction) gives all zeros.
/// @pre recall is non-decreasing, both spans have the same size.
[[nodiscard]] inline std::array<double, kRecallPoints> precision_envelope(std::span<const double> recall,
                                                                          std::span<const double> precision,
                                                                          PrTail tail = PrTail::ramp_to_zero) {
  GEOTRACK_ASSERT(recall.size() == precision.size(), "recall and precision must have the same size");
  std::array<double, kRecallPoints> out{};
  if (recall.empty()) return out;
  std::vector<double> r, p;
  r.reserve(recall.size() + 2), p.reserve(recall.size() + 2);
  r.push_back(0.0), p.push_back(1.0);
  r.insert(r.end(), recall.begin(), recall.end());
  p.insert(p.end(), precision.begin(), precision.end());
  if (tail == PrTail::ramp_to_zero) r.push_back(1.0), p.push_back(0.0);
  for (std::size_t i = p.size() - 1; i-- > 0;) p[i] = std::max(p[i], p[i + 1]);
  const double r_max = recall.back();
  std::size_t i = 0;
  for (std::size_t j = 0; j < kRecallPoints; ++j) {
    const double x = static_cast<double>(j) / 100.0;
    if (tail == PrTail::step_to_zero && x > r_max) {
      out[j] = 0.0;
      continue;
    }
    while (i + 1 < r.size() && r[i + 1] <= x) ++i;  // last point with recall <= x
    if (i + 1 == r.size() || r[i + 1] == r[i]) {
      out[j] = p[i];
    } else {
      out[j] = p[i] + (p[i + 1] - p[i]) * (x - r[i]) / (r[i + 1] - r[i]);
    }
  }
  return out;
}

/// Area under the sampled envelope by the trapezoidal rule over recall 0..1 (step 0.01).
[[nodiscard]] inline double envelope_area(const std::array<double, kRecallPoints>& env) noexcept {
  double s = 0;
  for (std::size_t j = 0; j + 1 < kRecallPoints; ++j) s += (env[j] + env[j + 1]) / 2.0;
  return s / 100.0;
}

/// Average precision: envelope_area(precision_envelope(recall, precision, tail)).
[[nodiscard]] inline double average_precision(std::span<const double> recall, std::span<const double> precision,
                                              PrTail tail = PrTail::ramp_to_zero) {
  return envelope_area(precision_envelope(recall, precision, tail));
}

namespace detail {

/// Indices of `dets` sorted by descending score, ties in input order (stable).
inline std::vector<std::size_t> by_descending_score(const Detections& dets) {
  std::vector<std::size_t> order(dets.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return dets[a].score > dets[b].score; });
  return order;
}

/// Greedy matching of one image: predictions in descending confidence take the unmatched ground
/// truth with the highest IoU >= threshold (ties -> lowest ground-truth index); with
/// `same_class` only ground truth of the prediction's class is eligible. Predictions with
/// score < min_score are skipped. Returns, per prediction, the matched ground-truth index or -1.
inline std::vector<std::ptrdiff_t> greedy_match(const Detections& gt, const Detections& pred,
                                                const std::vector<std::size_t>& order,
                                                const std::vector<std::vector<double>>& ious, double threshold,
                                                bool same_class, double min_score) {
  std::vector<std::ptrdiff_t> match(pred.size(), -1);
  std::vector<char> taken(gt.size(), 0);
  for (const std::size_t p : order) {
    if (pred[p].score < min_score) continue;
    std::ptrdiff_t best = -1;
    double best_iou = -1;
    for (std::size_t g = 0; g < gt.size(); ++g) {
      if (taken[g] || (same_class && gt[g].class_id != pred[p].class_id)) continue;
      const double v = ious[p][g];
      if (v >= threshold && v > best_iou) best = static_cast<std::ptrdiff_t>(g), best_iou = v;
    }
    if (best >= 0) taken[static_cast<std::size_t>(best)] = 1, match[p] = best;
  }
  return match;
}

}  // namespace detail

/// Scores predicted boxes against ground truth (paper §3.2, Table 3).
///
/// Matching (per image and IoU threshold t): predictions in descending confidence (ties in input
/// order) each take the unmatched ground-truth box of the same class with the highest IoU >= t.
/// A class's predictions over all images, sorted by descending confidence (ties: image order, then
/// input order), give the precision-recall sequence whose 101-point envelope area is the AP
/// (see precision_envelope). AP uses every prediction regardless of the confidence threshold;
/// precision, recall, the centre error and the confusion matrix use those with
/// score >= conf_threshold. The "all" row is the mean over the classes present in the ground
/// truth (mAP). Thread safety: evaluate is const and re-entrant.
class DetectionEvaluator {
 public:
  struct Options {
    double conf_threshold =
        0.25;  ///< confidence threshold of P, R, confusion and centre error, [0, 1] (paper tau_d 0.25)
    double confusion_iou = 0.5;          ///< IoU threshold of the class-agnostic confusion matching, (0, 1]
    PrTail tail = PrTail::ramp_to_zero;  ///< how the PR curve ends beyond the largest recall
    /// Collapse predictions of equal confidence of a class into one PR point (the curve then does
    /// not depend on the order of tied predictions); false = one point per prediction (default).
    bool group_ties = false;
    double gsd_cm_per_px = 0;      ///< ground sampling distance (cm/px) for the centre error in cm; 0 = none
    std::vector<ClassId> classes;  ///< evaluate only these classes (others dropped from both sides); empty = all
  };

  /// @throws Error when an option is out of range.
  static void validate(const Options& o) {
    if (!(o.conf_threshold >= 0 && o.conf_threshold <= 1))
      throw make_error({"", 0, "conf_threshold"}, "must be in [0, 1]", value_text(o.conf_threshold));
    if (!(o.confusion_iou > 0 && o.confusion_iou <= 1))
      throw make_error({"", 0, "confusion_iou"}, "must be in (0, 1]", value_text(o.confusion_iou));
    if (!(o.gsd_cm_per_px >= 0) || !std::isfinite(o.gsd_cm_per_px))
      throw make_error({"", 0, "gsd_cm_per_px"}, "must be finite and >= 0", value_text(o.gsd_cm_per_px));
  }

  DetectionEvaluator() : DetectionEvaluator(Options{}) {}
  explicit DetectionEvaluator(Options options) : options_(std::move(options)) { validate(options_); }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

  /// @param images ground truth and predictions per image (boxes in pixels).
  /// Complexity O(sum over images of n_pred * n_gt * 10) plus a sort per class.
  [[nodiscard]] DetectionReport evaluate(std::span<const EvalImage> images) const {
    DetectionReport rep;
    const std::vector<EvalImage> filtered = filter(images);
    std::set<ClassId> gt_classes, all_classes;
    for (const auto& im : filtered) {
      for (const auto& d : im.ground_truth) gt_classes.insert(d.class_id), all_classes.insert(d.class_id);
      for (const auto& d : im.predictions) all_classes.insert(d.class_id);
    }

    // Per-prediction record: class, score, true positive at each IoU threshold.
    struct Rec {
      double score;
      std::array<bool, 10> tp;
    };
    std::vector<std::vector<Rec>> recs_by_class;
    std::vector<ClassId> cls_list(gt_classes.begin(), gt_classes.end());
    auto cls_index = [&](ClassId c) -> std::ptrdiff_t {
      const auto it = std::lower_bound(cls_list.begin(), cls_list.end(), c);
      return (it != cls_list.end() && *it == c) ? it - cls_list.begin() : -1;
    };
    recs_by_class.resize(cls_list.size());
    std::vector<std::size_t> n_gt(cls_list.size(), 0);

    const std::vector<ClassId> cm_classes(all_classes.begin(), all_classes.end());
    const std::size_t bg = cm_classes.size();
    rep.confusion.classes = cm_classes;
    rep.confusion.counts.assign(bg + 1, std::vector<std::size_t>(bg + 1, 0));
    auto cm_index = [&](ClassId c) {
      return static_cast<std::size_t>(std::lower_bound(cm_classes.begin(), cm_classes.end(), c) - cm_classes.begin());
    };

    std::vector<double> center_d;
    for (const auto& im : filtered) {
      const auto& gt = im.ground_truth;
      const auto& pr = im.predictions;
      for (const auto& g : gt) ++n_gt[static_cast<std::size_t>(cls_index(g.class_id))];
      std::vector<std::vector<double>> ious(pr.size(), std::vector<double>(gt.size()));
      for (std::size_t p = 0; p < pr.size(); ++p)
        for (std::size_t g = 0; g < gt.size(); ++g) ious[p][g] = iou(pr[p].box, gt[g].box);
      const auto order = detail::by_descending_score(pr);

      std::vector<std::array<bool, 10>> tp(pr.size());
      for (std::size_t t = 0; t < kIouThresholds.size(); ++t) {
        const auto m = detail::greedy_match(gt, pr, order, ious, kIouThresholds[t], true, -1.0);
        for (std::size_t p = 0; p < pr.size(); ++p) tp[p][t] = m[p] >= 0;
        if (t == 0) {
          for (std::size_t p = 0; p < pr.size(); ++p) {
            if (m[p] < 0 || pr[p].score < options_.conf_threshold) continue;
            const Box& a = pr[p].box;
            const Box& b = gt[static_cast<std::size_t>(m[p])].box;
            center_d.push_back(std::hypot(a.cx - b.cx, a.cy - b.cy));
          }
        }
      }
      for (const std::size_t p : order) {
        const auto ci = cls_index(pr[p].class_id);
        if (ci >= 0) recs_by_class[static_cast<std::size_t>(ci)].push_back({pr[p].score, tp[p]});
      }

      // Confusion matrix: class-agnostic matching above the confidence threshold.
      const auto m = detail::greedy_match(gt, pr, order, ious, options_.confusion_iou, false, options_.conf_threshold);
      std::vector<char> gt_hit(gt.size(), 0);
      for (std::size_t p = 0; p < pr.size(); ++p) {
        if (pr[p].score < options_.conf_threshold) continue;
        const std::size_t row = cm_index(pr[p].class_id);
        if (m[p] >= 0) {
          gt_hit[static_cast<std::size_t>(m[p])] = 1;
          ++rep.confusion.counts[row][cm_index(gt[static_cast<std::size_t>(m[p])].class_id)];
        } else {
          ++rep.confusion.counts[row][bg];
        }
      }
      for (std::size_t g = 0; g < gt.size(); ++g)
        if (!gt_hit[g]) ++rep.confusion.counts[bg][cm_index(gt[g].class_id)];
    }

    for (std::size_t c = 0; c < cls_list.size(); ++c)
      rep.classes.push_back(class_metrics(cls_list[c], n_gt[c], recs_by_class[c]));

    rep.all.n_gt = std::accumulate(n_gt.begin(), n_gt.end(), std::size_t{0});
    if (rep.classes.empty()) {
      rep.status = Status::empty_input;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      rep.all.precision = rep.all.recall = rep.all.ap50 = rep.all.ap50_95 = nan;
      rep.all.ap.fill(nan);
      rep.all.envelope50.fill(nan);
    } else {
      const double k = static_cast<double>(rep.classes.size());
      for (const auto& cm : rep.classes) {
        rep.all.n_pred += cm.n_pred, rep.all.tp += cm.tp;
        rep.all.precision += cm.precision / k, rep.all.recall += cm.recall / k;
        rep.all.ap50 += cm.ap50 / k, rep.all.ap50_95 += cm.ap50_95 / k;
        for (std::size_t t = 0; t < cm.ap.size(); ++t) rep.all.ap[t] += cm.ap[t] / k;
        for (std::size_t j = 0; j < kRecallPoints; ++j) rep.all.envelope50[j] += cm.envelope50[j] / k;
      }
    }

    rep.center.n = center_d.size();
    if (!center_d.empty()) {
      const double n = static_cast<double>(center_d.size());
      const double mean = std::accumulate(center_d.begin(), center_d.end(), 0.0) / n;
      double ss = 0;
      for (const double d : center_d) ss += (d - mean) * (d - mean);
      rep.center.mean_px = mean;
      rep.center.sd_px = std::sqrt(ss / n);
      if (options_.gsd_cm_per_px > 0) {
        rep.center.mean_cm = mean * options_.gsd_cm_per_px;
        rep.center.sd_cm = rep.center.sd_px * options_.gsd_cm_per_px;
      }
    }
    return rep;
  }

 private:
  template <class Rec>
  [[nodiscard]] ClassMetrics class_metrics(ClassId c, std::size_t n_gt, std::vector<Rec>& recs) const {
    ClassMetrics m;
    m.class_id = c;
    m.n_gt = n_gt;
    // Stable: records were appended in image order, then in descending score within an image.
    std::stable_sort(recs.begin(), recs.end(), [](const Rec& a, const Rec& b) { return a.score > b.score; });
    for (const auto& r : recs) {
      if (r.score < options_.conf_threshold) continue;
      ++m.n_pred;
      if (r.tp[0]) ++m.tp;
    }
    m.precision = m.n_pred > 0 ? static_cast<double>(m.tp) / static_cast<double>(m.n_pred) : 0.0;
    m.recall = n_gt > 0 ? static_cast<double>(m.tp) / static_cast<double>(n_gt) : 0.0;
    std::vector<double> rec, prec;
    for (std::size_t t = 0; t < kIouThresholds.size(); ++t) {
      rec.clear(), prec.clear();
      std::size_t ctp = 0, cfp = 0;
      for (std::size_t i = 0; i < recs.size(); ++i) {
        (recs[i].tp[t] ? ctp : cfp) += 1;
        if (options_.group_ties && i + 1 < recs.size() && recs[i + 1].score == recs[i].score) continue;
        rec.push_back(static_cast<double>(ctp) / static_cast<double>(n_gt));
        prec.push_back(static_cast<double>(ctp) / static_cast<double>(ctp + cfp));
      }
      const auto env = precision_envelope(rec, prec, options_.tail);
      m.ap[t] = envelope_area(env);
      if (t == 0) m.envelope50 = env;
    }
    m.ap50 = m.ap[0];
    m.ap50_95 = std::accumulate(m.ap.begin(), m.ap.end(), 0.0) / static_cast<double>(m.ap.size());
    return m;
  }

  [[nodiscard]] std::vector<EvalImage> filter(std::span<const EvalImage> images) const {
    std::vector<EvalImage> out(images.begin(), images.end());
    if (options_.classes.empty()) return out;
    auto keep = [&](const Detection& d) {
      return std::find(options_.classes.begin(), options_.classes.end(), d.class_id) != options_.classes.end();
    };
    for (auto& im : out) {
      std::erase_if(im.ground_truth, [&](const Detection& d) { return !keep(d); });
      std::erase_if(im.predictions, [&](const Detection& d) { return !keep(d); });
    }
    return out;
  }

  Options options_;
};

}  // namespace geotrack::metrics
