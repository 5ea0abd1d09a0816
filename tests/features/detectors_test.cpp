// SPDX-License-Identifier: MIT
/// @file One contract suite for every features::FeatureDetector policy, plus RootSIFT, the
/// threshold models and SIFT's precise-upscale availability.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "geotrack/features.hpp"

using namespace geotrack;
using namespace geotrack::features;

namespace {
cv::Mat texture(int w, int h) {
  cv::Mat img(h, w, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, {5, 5}, 1.5);
  for (int i = 0; i < 40; ++i)
    cv::circle(img, {rng.uniform(0, w), rng.uniform(0, h)}, rng.uniform(4, 20), cv::Scalar(rng.uniform(0, 256)),
               cv::FILLED);
  return img;
}

template <class T>
T make_detector() {
  if constexpr (std::is_same_v<typename T::Options, ThresholdOptions>) {
    // Small test image: fixed thresholds low enough to find keypoints.
    ThresholdOptions o;
    o.threshold = std::is_same_v<T, Brisk> ? 30.0 : 0.0005;
    return T(o);
  } else {
    return T();
  }
}
}  // namespace

TEST_CASE_TEMPLATE("feature detector contract", T, Orb, SimdOrb, Sift, RootSift, Brisk, Kaze, Akaze) {
  static_assert(FeatureDetector<T>);
  const cv::Mat img = texture(320, 240);
  T det = make_detector<T>();
  const Features f = det.detect_and_compute(img, cv::Mat(), 300);
  REQUIRE(f.size() > 20);
  CHECK(f.descriptors.rows == static_cast<int>(f.size()));
  CHECK(f.kind == det.kind());
  if (f.kind == DescriptorKind::binary) {
    CHECK(f.descriptors.type() == CV_8U);
    CHECK(std::is_same_v<typename T::Descriptor, std::uint8_t>);
  } else {
    CHECK(f.descriptors.type() == CV_32F);
    CHECK(std::is_same_v<typename T::Descriptor, float>);
  }
  for (const auto& kp : f.keypoints) {
    CHECK(kp.pt.x >= 0);
    CHECK(kp.pt.y >= 0);
    CHECK(kp.pt.x < img.cols);
    CHECK(kp.pt.y < img.rows);
  }
  // Deterministic.
  const Features g = det.detect_and_compute(img, cv::Mat(), 300);
  CHECK(g.size() == f.size());
  CHECK(cv::norm(f.descriptors, g.descriptors, cv::NORM_L1) == 0);
  // A mask that zeroes the left half keeps every keypoint in the right half.
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 160, 240)).setTo(0);
  const Features m = det.detect_and_compute(img, mask, 300);
  CHECK(m.size() > 0);
  for (const auto& kp : m.keypoints) CHECK(kp.pt.x >= 159.0f);
  // Empty and blank images give no features, not errors.
  CHECK(det.detect_and_compute(cv::Mat(), cv::Mat(), 300).empty());
  const Features blank = det.detect_and_compute(cv::Mat(img.size(), CV_8UC1, cv::Scalar(0)), cv::Mat(), 300);
  CHECK(blank.empty());
  CHECK(blank.descriptors.empty());
  // Everything masked: no features.
  CHECK(det.detect_and_compute(img, cv::Mat(img.size(), CV_8UC1, cv::Scalar(0)), 300).empty());
}

TEST_CASE("ORB and SIFT honour the feature count") {
  const cv::Mat img = texture(640, 480);
  CHECK(Orb().detect_and_compute(img, {}, 100).size() <= 100);
  CHECK(Orb().detect_and_compute(img, {}, 100).size() >= 90);
  CHECK(Sift().detect_and_compute(img, {}, 50).size() <= 52);  // SIFT keeps ties at the cut
}

TEST_CASE("RootSIFT is the square root of the L1-normalised SIFT descriptor") {
  const cv::Mat img = texture(320, 240);
  const Features s = Sift().detect_and_compute(img, {}, 100);
  const Features r = RootSift().detect_and_compute(img, {}, 100);
  REQUIRE(s.size() == r.size());
  REQUIRE(s.size() > 10);
  for (int i = 0; i < s.descriptors.rows; ++i) {
    double l1 = 0, sq = 0;
    for (int j = 0; j < s.descriptors.cols; ++j) l1 += s.descriptors.at<float>(i, j);
    for (int j = 0; j < r.descriptors.cols; ++j) {
      const float v = r.descriptors.at<float>(i, j);
      sq += double(v) * v;
      CHECK(v == doctest::Approx(std::sqrt(s.descriptors.at<float>(i, j) / (l1 + 1e-8))).epsilon(1e-5));
    }
    CHECK(sq == doctest::Approx(1.0).epsilon(1e-4));  // no L2 renormalisation needed: already ~1
  }
}

TEST_CASE("threshold models follow the reference table") {
  CHECK(threshold_model(ThresholdDetector::brisk, true, false).b == 1.261693929838898498e+02);
  CHECK(threshold_model(ThresholdDetector::akaze, false, true).m == -1.433874243028384286e-06);
  CHECK(threshold_model(ThresholdDetector::kaze, true, true).b == 1.509247010983386615e-02);
  // BRISK, masks on, CLAHE off, K = 2000: round(126.169... - 10.052...) = 116.
  CHECK(Brisk().threshold_for(2000) == 116);
  CHECK(Brisk(ThresholdOptions{.masked = false}).threshold_for(4000) ==
        static_cast<int>(std::nearbyint(1.362927870041904157e+02 - 5.697760528375401222e-03 * 4000)));
  CHECK(Kaze().threshold_for(2000) == doctest::Approx(1.147348454716152349e-02 - 9.680610223378339583e-07 * 2000));
  CHECK(Akaze(ThresholdOptions{.clahe = true}).threshold_for(1000) ==
        doctest::Approx(1.574875889009140148e-02 - 1.420484216983836093e-06 * 1000));
  CHECK(Akaze(ThresholdOptions{.threshold = 0.002}).threshold_for(1000) == 0.002);
  CHECK(Brisk(ThresholdOptions{.use_model = false}).threshold_for(1000) == 130);
  CHECK(Kaze(ThresholdOptions{.use_model = false}).threshold_for(1000) == kKazeDefaultThreshold);
  CHECK_THROWS_AS(Kaze(ThresholdOptions{.threshold = -1.0}), Error);
}

TEST_CASE("SIFT precise upscale reports its OpenCV requirement") {
  if (kHasSiftPreciseUpscale) {
    CHECK_NOTHROW(Sift(Sift::Options{.enable_precise_upscale = true}));
  } else {
    CHECK_THROWS_WITH_AS(Sift(Sift::Options{.enable_precise_upscale = true}), doctest::Contains("needs OpenCV >= 4.8"),
                         Error);
    CHECK_THROWS_WITH_AS(RootSift(Sift::Options{.enable_precise_upscale = true}),
                         doctest::Contains("needs OpenCV >= 4.8"), Error);
  }
  CHECK_NOTHROW(Sift());
}
