// SPDX-License-Identifier: MIT
/// @file Detection metrics on hand-computed fixtures (AP envelope, matching, ties, duplicates,
/// empty inputs, confusion matrix, centre error) and on the Songdo scenes with perturbed copies.
#include <doctest/doctest.h>

#include <cmath>

#include "geotrack/core/rng.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/metrics/detection.hpp"
#include "geotrack/metrics/distribution.hpp"
#include "test_support.hpp"

using namespace geotrack;
using metrics::DetectionEvaluator;
using metrics::EvalImage;

namespace {

Detection gt(double cx, double cy, ClassId c = 0, double w = 10, double h = 10) { return {{cx, cy, w, h}, c, 1.0}; }
Detection pr(double cx, double cy, double s, ClassId c = 0, double w = 10, double h = 10) {
  return {{cx, cy, w, h}, c, s};
}

// The one-class fixture: 2 GT; predictions TP (IoU 1, conf .9), FP (far, .8), TP at IoU 2/3 (.7,
// shifted by 2 px: intersection 80, union 120).
std::vector<EvalImage> one_class_fixture() {
  return {{{gt(50, 50), gt(200, 50)}, {pr(50, 50, 0.9), pr(400, 400, 0.8), pr(202, 50, 0.7)}}};
}

// Hand-derived APs (see docs/detection.md, "Worked example"):
// sequence TP, FP, TP on 2 GT -> samples 1 (j < 50), 2/3 (50 <= j < 100), 0 (j = 100):
//   0.01 * (50 + 100/3 - 0.5) = 0.828333...
// sequence TP, FP, FP -> samples 1 (j < 50), 1/3 at j = 50, then linear to 0 at j = 100:
//   0.49 + 0.01 * (1 + 1/3) / 2 + (1/3) * 0.5 / 2 = 0.58
constexpr double kApTpFpTp = 0.01 * (50.0 + 100.0 / 3.0 - 0.5);
constexpr double kApTpFpFp = 0.58;

}  // namespace

TEST_CASE("Envelope area of simple PR sequences matches the hand computation") {
  using metrics::average_precision;
  using metrics::PrTail;
  const std::vector<double> r1{0.5, 0.5, 1.0}, p1{1.0, 0.5, 2.0 / 3.0};
  CHECK(average_precision(r1, p1) == doctest::Approx(kApTpFpTp).epsilon(1e-12));
  // Perfect detector: 0.995 with the ramp tail (the sample at recall 1 is 0), 1 with the step tail.
  const std::vector<double> r2{0.5, 1.0}, p2{1.0, 1.0};
  CHECK(average_precision(r2, p2) == doctest::Approx(0.995).epsilon(1e-12));
  CHECK(average_precision(r2, p2, PrTail::step_to_zero) == doctest::Approx(1.0).epsilon(1e-12));
  // Recall 0.5 at precision 1: the ramp adds the triangle 0.25; the step adds one half trapezoid.
  const std::vector<double> r3{0.5}, p3{1.0};
  CHECK(average_precision(r3, p3) == doctest::Approx(0.75).epsilon(1e-12));
  CHECK(average_precision(r3, p3, PrTail::step_to_zero) == doctest::Approx(0.505).epsilon(1e-12));
  // No prediction at all: 0, not the area under the sentinels.
  CHECK(average_precision({}, {}) == 0.0);
  // Only false positives.
  const std::vector<double> r4{0, 0}, p4{0, 0};
  CHECK(average_precision(r4, p4) == 0.0);
  // The envelope is the running maximum from the right.
  const std::vector<double> r5{0.25, 0.25, 0.5, 0.75}, p5{1.0, 0.5, 2.0 / 3.0, 0.75};
  const auto env = metrics::precision_envelope(r5, p5);
  CHECK(env[10] == doctest::Approx(1.0));   // between (0, 1) and (0.25, max(1, ...)) = 1
  CHECK(env[25] == doctest::Approx(0.75));  // the last point at recall 0.25 (NumPy interp semantics)
  CHECK(env[60] == doctest::Approx(0.75));
  CHECK(env[100] == 0.0);
}

TEST_CASE("Default options are the paper's and validate rejects bad values") {
  const DetectionEvaluator::Options o;
  CHECK(o.conf_threshold == 0.25);
  CHECK(o.confusion_iou == 0.5);
  CHECK(o.tail == metrics::PrTail::ramp_to_zero);
  CHECK_FALSE(o.group_ties);
  CHECK(o.gsd_cm_per_px == 0);
  CHECK(o.classes.empty());
  CHECK(metrics::kIouThresholds.front() == 0.5);
  CHECK(metrics::kIouThresholds.back() == 0.95);
  CHECK_THROWS_AS(DetectionEvaluator({.conf_threshold = 1.5}), Error);
  CHECK_THROWS_AS(DetectionEvaluator({.confusion_iou = 0}), Error);
  CHECK_THROWS_AS(DetectionEvaluator({.gsd_cm_per_px = -1}), Error);
}

TEST_CASE("One class: AP at each IoU threshold precision recall and centre error by hand") {
  const auto images = one_class_fixture();
  const auto rep = DetectionEvaluator({.gsd_cm_per_px = 2.725}).evaluate(images);
  REQUIRE(rep.status == Status::ok);
  REQUIRE(rep.classes.size() == 1);
  const auto& c = rep.classes[0];
  CHECK(c.class_id == 0);
  CHECK(c.n_gt == 2);
  CHECK(c.n_pred == 3);
  CHECK(c.tp == 2);
  CHECK(c.precision == doctest::Approx(2.0 / 3.0));
  CHECK(c.recall == doctest::Approx(1.0));
  // IoU 2/3: TP at 0.50, 0.55, 0.60, 0.65; FP from 0.70 on.
  for (std::size_t t = 0; t < 4; ++t) CHECK(c.ap[t] == doctest::Approx(kApTpFpTp).epsilon(1e-12));
  for (std::size_t t = 4; t < 10; ++t) CHECK(c.ap[t] == doctest::Approx(kApTpFpFp).epsilon(1e-12));
  CHECK(c.ap50 == doctest::Approx(kApTpFpTp).epsilon(1e-12));
  CHECK(c.ap50_95 == doctest::Approx((4 * kApTpFpTp + 6 * kApTpFpFp) / 10).epsilon(1e-12));
  CHECK(rep.all.ap50 == doctest::Approx(c.ap50));
  CHECK(rep.all.precision == doctest::Approx(c.precision));
  // Centre errors 0 and 2 px: mean 1, population sd 1; GSD 2.725 cm/px.
  CHECK(rep.center.n == 2);
  CHECK(rep.center.mean_px == doctest::Approx(1.0));
  CHECK(rep.center.sd_px == doctest::Approx(1.0));
  CHECK(rep.center.mean_cm == doctest::Approx(2.725));
  CHECK(rep.center.sd_cm == doctest::Approx(2.725));

  // A confidence threshold of 0.75 changes P, R and the centre error, not the AP.
  const auto hi = DetectionEvaluator({.conf_threshold = 0.75}).evaluate(images);
  CHECK(hi.classes[0].n_pred == 2);
  CHECK(hi.classes[0].precision == doctest::Approx(0.5));
  CHECK(hi.classes[0].recall == doctest::Approx(0.5));
  CHECK(hi.classes[0].ap50 == doctest::Approx(kApTpFpTp).epsilon(1e-12));
  CHECK(hi.center.n == 1);
  CHECK(hi.center.mean_px == 0.0);
  CHECK(std::isnan(hi.center.mean_cm));

  // The step tail changes the TP, FP, FP sequence (recall 0.5): 0.495 + 0.01 * (1/3) / 2 ... by hand:
  // samples 1 (j < 50), 1/3 (j = 50), 0 after: 0.49 + 0.01 * (1 + 1/3) / 2 + 0.01 * (1/3) / 2.
  const auto step = DetectionEvaluator({.tail = metrics::PrTail::step_to_zero}).evaluate(images);
  CHECK(step.classes[0].ap[9] == doctest::Approx(0.49 + 0.01 * (4.0 / 3.0) / 2 + 0.01 / 6).epsilon(1e-12));
  // Recall reaches 1 at IoU 0.5: the sample at recall 1 is 2/3 instead of 0.
  CHECK(step.classes[0].ap50 == doctest::Approx(kApTpFpTp + 0.01 * (2.0 / 3.0) / 2).epsilon(1e-12));
}

TEST_CASE("An IoU exactly at the threshold counts as a match") {
  // Shift 2.5 px: intersection 75, union 125, IoU 0.6 exactly.
  const std::vector<EvalImage> images{{{gt(50, 50)}, {pr(52.5, 50, 0.9)}}};
  const auto rep = DetectionEvaluator().evaluate(images);
  CHECK(rep.classes[0].ap[2] == doctest::Approx(0.995));  // IoU 0.60
  CHECK(rep.classes[0].ap[3] == 0.0);                     // IoU 0.65
}

TEST_CASE("Two classes: mAP is the mean over the classes of the ground truth") {
  auto images = one_class_fixture();
  // Class 1: one GT, a perfect prediction then a duplicate-free FP -> 0.995 at every IoU.
  images[0].ground_truth.push_back(gt(50, 300, 1));
  images[0].predictions.push_back(pr(50, 300, 0.5, 1));
  images[0].predictions.push_back(pr(500, 300, 0.4, 1));
  // Class 2 only in the predictions: not part of the mean, a false positive in the confusion matrix.
  images[0].predictions.push_back(pr(800, 800, 0.95, 2));
  const auto rep = DetectionEvaluator().evaluate(images);
  REQUIRE(rep.classes.size() == 2);
  CHECK(rep.classes[1].class_id == 1);
  CHECK(rep.classes[1].ap50 == doctest::Approx(0.995));
  CHECK(rep.classes[1].ap50_95 == doctest::Approx(0.995));
  CHECK(rep.classes[1].precision == doctest::Approx(0.5));
  CHECK(rep.all.ap50 == doctest::Approx((kApTpFpTp + 0.995) / 2).epsilon(1e-12));
  CHECK(rep.all.ap50_95 == doctest::Approx(((4 * kApTpFpTp + 6 * kApTpFpFp) / 10 + 0.995) / 2).epsilon(1e-12));
  CHECK(rep.all.precision == doctest::Approx((2.0 / 3.0 + 0.5) / 2));
  CHECK(rep.all.recall == doctest::Approx(1.0));
  CHECK(rep.all.n_gt == 3);
  // Confusion matrix over classes {0, 1, 2} + background: rows predicted, columns true.
  const auto& cm = rep.confusion;
  REQUIRE(cm.classes == std::vector<ClassId>{0, 1, 2});
  CHECK(cm.counts[0][0] == 2);  // both class-0 GT found
  CHECK(cm.counts[1][1] == 1);
  CHECK(cm.counts[0][3] == 1);  // class-0 FP
  CHECK(cm.counts[1][3] == 1);  // class-1 FP
  CHECK(cm.counts[2][3] == 1);  // class-2 FP
  CHECK(cm.counts[3][0] == 0);
  const auto n = cm.normalized();
  CHECK(n[0][0] == 1.0);
  CHECK(n[0][3] == doctest::Approx(1.0 / 3.0));
  CHECK(n[2][2] == 0.0);  // empty column stays 0
}

TEST_CASE("Confusion matrix records a wrong class and a missed box") {
  const std::vector<EvalImage> images{{{gt(50, 50, 0), gt(300, 300, 1)}, {pr(51, 50, 0.9, 1), pr(300, 300, 0.1, 1)}}};
  const auto rep = DetectionEvaluator().evaluate(images);
  const auto& cm = rep.confusion;
  REQUIRE(cm.classes == std::vector<ClassId>{0, 1});
  CHECK(cm.counts[1][0] == 1);  // a car predicted as a bus
  CHECK(cm.counts[2][1] == 1);  // the bus is missed: its prediction is below conf 0.25
  CHECK(rep.classes[0].ap50 == 0.0);
  // Class 1: the wrong-class FP (0.9) comes before the TP (0.1): FP, TP -> 0.4975 (see the ties
  // case); AP ignores the confidence threshold, recall at 0.25 does not.
  CHECK(rep.classes[1].ap50 == doctest::Approx(0.4975));
  CHECK(rep.classes[1].recall == 0.0);
}

TEST_CASE("No predictions give zero AP precision and recall") {
  const std::vector<EvalImage> images{{{gt(50, 50), gt(100, 100)}, {}}};
  const auto rep = DetectionEvaluator().evaluate(images);
  REQUIRE(rep.status == Status::ok);
  CHECK(rep.classes[0].ap50 == 0.0);
  CHECK(rep.classes[0].ap50_95 == 0.0);
  CHECK(rep.classes[0].precision == 0.0);
  CHECK(rep.classes[0].recall == 0.0);
  CHECK(rep.center.n == 0);
  CHECK(std::isnan(rep.center.mean_px));
  CHECK(rep.confusion.counts[1][0] == 2);
}

TEST_CASE("No ground truth gives empty_input with NaN means") {
  const std::vector<EvalImage> images{{{}, {pr(50, 50, 0.9), pr(60, 60, 0.1)}}};
  const auto rep = DetectionEvaluator().evaluate(images);
  CHECK(rep.status == Status::empty_input);
  CHECK(rep.classes.empty());
  CHECK(std::isnan(rep.all.ap50));
  CHECK(std::isnan(rep.all.precision));
  CHECK(rep.confusion.counts[0][1] == 1);  // one FP above the threshold
  CHECK(DetectionEvaluator().evaluate({}).status == Status::empty_input);
}

TEST_CASE("Ties in confidence follow the input order unless grouped") {
  // One GT; a FP and a TP with the same confidence.
  const std::vector<EvalImage> fp_first{{{gt(50, 50)}, {pr(300, 300, 0.5), pr(50, 50, 0.5)}}};
  const std::vector<EvalImage> tp_first{{{gt(50, 50)}, {pr(50, 50, 0.5), pr(300, 300, 0.5)}}};
  // TP then FP: 0.995. FP then TP: (0, 0) then (1, 0.5): samples 0.5 (j < 100), 0 -> 0.4975.
  CHECK(DetectionEvaluator().evaluate(tp_first).classes[0].ap50 == doctest::Approx(0.995));
  CHECK(DetectionEvaluator().evaluate(fp_first).classes[0].ap50 == doctest::Approx(0.4975));
  // Grouped: one PR point (1, 0.5) after both, whatever the order; the curve runs from (0, 1) to
  // it: samples 1 - x / 2 (j < 100), 0 at j = 100: 0.99 - 0.25 * 0.99^2 + 0.01 * 0.505 / 2 = 0.7475.
  CHECK(DetectionEvaluator({.group_ties = true}).evaluate(tp_first).classes[0].ap50 == doctest::Approx(0.7475));
  CHECK(DetectionEvaluator({.group_ties = true}).evaluate(fp_first).classes[0].ap50 == doctest::Approx(0.7475));
  // Ties across images: image order.
  const std::vector<EvalImage> two{{{gt(50, 50)}, {pr(300, 300, 0.5)}}, {{gt(50, 50)}, {pr(50, 50, 0.5)}}};
  // FP then TP on 2 GT: (0, 0), (0.5, 0.5): samples 0.5 up to j = 50, then linear to 0 at j = 100.
  CHECK(DetectionEvaluator().evaluate(two).classes[0].ap50 ==
        doctest::Approx(0.01 * (50 * 0.5) + 0.5 * 0.5 / 2).epsilon(1e-12));
}

TEST_CASE("Duplicates: the second prediction of one object is a false positive") {
  const std::vector<EvalImage> images{{{gt(50, 50)}, {pr(50, 50, 0.8), pr(50, 50, 0.9), pr(50, 50, 0.9)}}};
  const auto rep = DetectionEvaluator().evaluate(images);
  CHECK(rep.classes[0].tp == 1);
  CHECK(rep.classes[0].precision == doctest::Approx(1.0 / 3.0));
  CHECK(rep.classes[0].ap50 == doctest::Approx(0.995));  // the first one is the TP
  CHECK(rep.confusion.counts[0][1] == 2);
}

TEST_CASE("A prediction takes the unmatched ground truth with the highest IoU") {
  // The prediction at x = 54 overlaps GT A (x = 50, IoU 6/14) and B (x = 57, IoU 7/13): it takes B.
  // The second prediction (x = 50) then finds A free.
  const std::vector<EvalImage> images{{{gt(50, 50), gt(57, 50)}, {pr(54, 50, 0.9), pr(50, 50, 0.8)}}};
  const auto rep = DetectionEvaluator().evaluate(images);
  CHECK(rep.classes[0].tp == 2);
  CHECK(rep.center.mean_px == doctest::Approx(1.5));  // errors 3 and 0
  // Class filter: evaluating only class 1 leaves no ground truth.
  CHECK(DetectionEvaluator({.classes = {1}}).evaluate(images).status == Status::empty_input);
}

TEST_CASE("Songdo scenes: AP falls as the perturbation of the true boxes grows") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.txt");
  std::vector<Detections> truth;
  for (const char* s : {"00003", "00972", "03936"})
    truth.push_back(io::read_yolo_labels(test::data_path(std::string("songdo-scenes/") + s + ".txt"), 3840, 2160));
  REQUIRE(truth[0].size() == 69);
  REQUIRE(truth[1].size() == 84);
  REQUIRE(truth[2].size() == 46);
  double last_ap50_95 = 2, last_ap50 = 2;
  for (const double sigma_px : {0.0, 1.0, 2.0, 4.0, 8.0}) {
    Rng rng(42);
    std::vector<EvalImage> images;
    for (const auto& t : truth) {
      EvalImage im{t, {}};
      for (const auto& d : t) {
        Detection p = d;
        p.box.cx += sigma_px * rng.standard_normal();
        p.box.cy += sigma_px * rng.standard_normal();
        p.box.w *= 1 + 0.02 * sigma_px * rng.standard_normal();
        p.box.h *= 1 + 0.02 * sigma_px * rng.standard_normal();
        p.score = rng.uniform(0.3, 1.0);
        im.predictions.push_back(p);
      }
      images.push_back(std::move(im));
    }
    const auto rep = DetectionEvaluator().evaluate(images);
    MESSAGE("sigma_px = " << sigma_px << " seed 42: mAP50 " << rep.all.ap50 << " mAP50-95 " << rep.all.ap50_95
                          << " centre error " << rep.center.mean_px << " px");
    REQUIRE(rep.status == Status::ok);
    if (sigma_px == 0) {
      CHECK(rep.all.ap50 == doctest::Approx(0.995));
      CHECK(rep.all.ap50_95 == doctest::Approx(0.995));
      CHECK(rep.center.mean_px == 0.0);
    }
    CHECK(rep.all.ap50_95 < last_ap50_95 + (sigma_px == 0 ? 0.0 : -1e-3));
    CHECK(rep.all.ap50 <= last_ap50);
    last_ap50_95 = rep.all.ap50_95;
    last_ap50 = rep.all.ap50;
  }
  CHECK(last_ap50_95 < 0.5);  // 8 px on cars of ~40 x 90 px
}

TEST_CASE("KL divergence of histograms on shared bins") {
  const std::vector<double> a{1, 2, 2, 3, 3, 3}, b{1, 1, 2, 3, 3, 3};
  const auto bins = metrics::shared_bins(a, b, 3);
  CHECK(bins.lo == 1);
  CHECK(bins.hi == 3);
  const auto ha = metrics::histogram(a, bins), hb = metrics::histogram(b, bins);
  CHECK(ha == std::vector<double>{1, 2, 3});
  CHECK(hb == std::vector<double>{2, 1, 3});
  // (1/6) ln(1/2) + (2/6) ln 2 = (1/6) ln 2
  CHECK(metrics::kl_divergence(ha, hb, 0) == doctest::Approx(std::log(2.0) / 6).epsilon(1e-12));
  CHECK(metrics::kl_divergence(ha, ha) == doctest::Approx(0.0));
  CHECK(metrics::kl_divergence(ha, std::vector<double>{0, 0, 6}) > 1);  // eps keeps it finite
  CHECK(std::isfinite(metrics::kl_divergence(ha, std::vector<double>{0, 0, 6})));
  CHECK(std::isnan(metrics::kl_divergence(ha, std::vector<double>{0, 0, 0})));
}

TEST_CASE("A random fixture with ties matches the independent NumPy computation") {
  // tests/metrics/data/det_reference.py: 6 images, 3 classes, perturbed and missed boxes, wrong
  // classes, false positives, confidences rounded to 2 decimals (7 tied values).
  const auto dir = test::source_dir() / "tests/metrics/data";
  io::LineReader fix(dir / "det_reference_fixture.txt");
  std::vector<EvalImage> images;
  std::string_view line;
  while (fix.next(line)) {
    const auto f = io::split_fields(line);
    const auto k = static_cast<std::size_t>(io::parse_int(f[1], fix.where()));
    if (images.size() <= k) images.resize(k + 1);
    double v[5];
    for (std::size_t i = 0; i < 4; ++i) v[i] = io::parse_double(f[3 + i], fix.where());
    v[4] = f[0] == "p" ? io::parse_double(f[7], fix.where()) : 1.0;
    const Detection d{{v[0], v[1], v[2], v[3]}, static_cast<ClassId>(io::parse_int(f[2], fix.where())), v[4]};
    (f[0] == "p" ? images[k].predictions : images[k].ground_truth).push_back(d);
  }
  const auto rep = DetectionEvaluator().evaluate(images);
  io::LineReader exp(dir / "det_reference_expected.txt");
  std::size_t n = 0;
  while (exp.next(line)) {
    const auto f = io::split_fields(line);
    const auto& m = f[0] == "all" ? rep.all : rep.classes.at(n++);
    INFO("row " << f[0]);
    CHECK(m.precision == doctest::Approx(io::parse_double(f[1], {})).epsilon(1e-12));
    CHECK(m.recall == doctest::Approx(io::parse_double(f[2], {})).epsilon(1e-12));
    CHECK(m.ap50 == doctest::Approx(io::parse_double(f[3], {})).epsilon(1e-12));
    CHECK(m.ap50_95 == doctest::Approx(io::parse_double(f[4], {})).epsilon(1e-12));
  }
  CHECK(n == 3);
}
