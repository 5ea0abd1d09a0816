// SPDX-License-Identifier: MIT
/// @file Contract tests of geotrack's ORB (features::SimdOrb) against cv::ORB of OpenCV 4.6: the
/// same keypoints in the same order, responses, angles, sizes, octaves and descriptors, on the
/// Songdo scenes as the registrar feeds them (half size, exclusion masks) and on synthetic images
/// with other options, for every SIMD path; and its two filters against the OpenCV calls they
/// replace.
#include <doctest/doctest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <random>
#include <vector>

#include "geotrack/campaign/scenes.hpp"
#include "geotrack/features/orb.hpp"
#include "geotrack/registration/mask.hpp"
#include "simd_paths.hpp"
#include "test_support.hpp"

using geotrack::features::Features;
using geotrack::features::OrbPath;
using geotrack::features::SimdOrb;

namespace {

/// Every keypoint field and every descriptor byte equal, in the same order.
void check_equal(const Features& ours, const std::vector<cv::KeyPoint>& kp, const cv::Mat& desc) {
  REQUIRE(ours.keypoints.size() == kp.size());
  if (kp.empty()) {
    CHECK(ours.descriptors.empty());
    return;
  }
  REQUIRE(ours.descriptors.rows == desc.rows);
  REQUIRE(ours.descriptors.cols == desc.cols);
  REQUIRE(ours.descriptors.type() == CV_8U);
  std::size_t bad_kp = 0, bad_desc = 0, first = kp.size();
  for (std::size_t i = 0; i < kp.size(); ++i) {
    const cv::KeyPoint &a = ours.keypoints[i], &b = kp[i];
    const bool same = a.pt == b.pt && a.size == b.size && a.angle == b.angle && a.response == b.response &&
                      a.octave == b.octave && a.class_id == b.class_id;
    const bool same_d = std::memcmp(ours.descriptors.ptr(static_cast<int>(i)), desc.ptr(static_cast<int>(i)),
                                    static_cast<std::size_t>(desc.cols)) == 0;
    bad_kp += !same;
    bad_desc += !same_d;
    if ((!same || !same_d) && first == kp.size()) first = i;
  }
  CAPTURE(first);
  CHECK(bad_kp == 0);
  CHECK(bad_desc == 0);
}

/// A textured synthetic image: smoothed noise, discs and bars.
cv::Mat synthetic(int w, int h, std::uint32_t seed) {
  cv::Mat img(h, w, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, {5, 5}, 1.2);
  for (int i = 0; i < w * h / 2000 + 5; ++i) {
    cv::circle(img, {rng.uniform(0, w), rng.uniform(0, h)}, rng.uniform(3, 25), cv::Scalar(rng.uniform(0, 256)),
               cv::FILLED);
    cv::rectangle(img, cv::Rect(rng.uniform(0, w), rng.uniform(0, h), rng.uniform(2, 40), rng.uniform(2, 40)),
                  cv::Scalar(rng.uniform(0, 256)), cv::FILLED);
  }
  return img;
}

/// A mask with soft-edged holes (values between 0 and 255, as a resized exclusion mask has).
cv::Mat soft_mask(cv::Size size, std::uint32_t seed) {
  cv::Mat m(size, CV_8UC1, cv::Scalar(255));
  cv::RNG rng(seed);
  for (int i = 0; i < 12; ++i)
    cv::rectangle(
        m, cv::Rect(rng.uniform(0, size.width), rng.uniform(0, size.height), rng.uniform(5, 80), rng.uniform(5, 60)),
        cv::Scalar(0), cv::FILLED);
  cv::resize(m, m, {}, 0.5, 0.5, cv::INTER_LINEAR);
  cv::resize(m, m, size, 0, 0, cv::INTER_LINEAR);
  return m;
}

}  // namespace

TEST_CASE("orb: equal to cv::ORB on the Songdo scenes as the registrar feeds them on every path") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto scenes = geotrack::campaign::load_scenes(geotrack::test::data_path("songdo-scenes"));
  REQUIRE(scenes.size() == 3);
  for (const auto& scene : scenes) {
    // The registrar's input: grey at half size, the exclusion mask built at full size and resized.
    cv::Mat grey, small, mask, small_mask;
    cv::cvtColor(scene.image, grey, cv::COLOR_BGR2GRAY);
    cv::resize(grey, small, {}, 0.5, 0.5, cv::INTER_LINEAR);
    geotrack::registration::exclusion_mask(grey.size(), scene.boxes, 0.15, mask);
    cv::resize(mask, small_mask, {}, 0.5, 0.5, cv::INTER_LINEAR);
    for (const int k : {2000, 4000}) {
      for (const bool masked : {true, false}) {
        const cv::Mat& m = masked ? small_mask : cv::Mat();
        std::vector<cv::KeyPoint> kp;
        cv::Mat desc;
        cv::ORB::create(k)->detectAndCompute(small, m, kp, desc);
        REQUIRE(kp.size() > static_cast<std::size_t>(k * 9 / 10));
        for (const OrbPath path : geotrack::test::supported_paths<OrbPath>()) {
          if (path == OrbPath::portable && (k != 2000 || !masked)) continue;  // the slow path once per scene
          CAPTURE(scene.name);
          CAPTURE(k);
          CAPTURE(masked);
          CAPTURE(to_string(path));
          SimdOrb orb({.path = path});
          check_equal(orb.detect_and_compute(small, m, k), kp, desc);
        }
      }
    }
  }
}

TEST_CASE("orb: equal to cv::ORB on synthetic images of odd sizes with other options and soft masks") {
  struct Case {
    int w, h, k;
    float scale;
    int levels, edge, fast;
    bool masked;
  };
  const std::vector<Case> cases = {
      {640, 480, 500, 1.2f, 8, 31, 20, false}, {333, 517, 300, 1.2f, 8, 31, 20, true},
      {801, 599, 1000, 1.5f, 4, 25, 10, true}, {257, 129, 50, 1.3f, 6, 22, 30, false},
      {1000, 64, 200, 1.2f, 3, 31, 5, true},   {97, 83, 100, 1.2f, 8, 31, 20, false},
  };
  std::uint32_t seed = 11;
  for (const Case& c : cases) {
    const cv::Mat img = synthetic(c.w, c.h, seed++);
    const cv::Mat mask = c.masked ? soft_mask(img.size(), seed++) : cv::Mat();
    std::vector<cv::KeyPoint> kp;
    cv::Mat desc;
    cv::ORB::create(c.k, c.scale, c.levels, c.edge, 0, 2, cv::ORB::HARRIS_SCORE, 31, c.fast)
        ->detectAndCompute(img, mask, kp, desc);
    for (const OrbPath path : geotrack::test::supported_paths<OrbPath>()) {
      CAPTURE(c.w);
      CAPTURE(c.h);
      CAPTURE(c.levels);
      CAPTURE(to_string(path));
      SimdOrb orb({.path = path,
                   .scale_factor = c.scale,
                   .levels = c.levels,
                   .edge_threshold = c.edge,
                   .fast_threshold = c.fast});
      check_equal(orb.detect_and_compute(img, mask, c.k), kp, desc);
      // A second call on the same object (reused buffers) gives the same result.
      check_equal(orb.detect_and_compute(img, mask, c.k), kp, desc);
    }
  }
}

TEST_CASE("orb: the pyramid resize equals cv::resize(INTER_LINEAR_EXACT) on every path") {
  std::mt19937 rng(7);
  for (int t = 0; t < 60; ++t) {
    const int sw = 2 + static_cast<int>(rng() % 700), sh = 2 + static_cast<int>(rng() % 90);
    const double f = 1.0 + static_cast<double>(rng() % 1500) / 1000.0;  // downscales by 1 to 2.5 ...
    int dw = std::max(1, static_cast<int>(std::lround(sw / f))),
        dh = std::max(1, static_cast<int>(std::lround(sh / f)));
    if (t % 7 == 0) dw = sw + 3;  // ... and upscales
    cv::Mat src(sh, sw, CV_8UC1);
    cv::randu(src, 0, 256);
    if (t % 2) src = (src > 128) & 255;  // binary, as the mask levels
    cv::Mat expected;
    cv::resize(src, expected, {dw, dh}, 0, 0, cv::INTER_LINEAR_EXACT);
    for (const OrbPath path : geotrack::test::supported_paths<OrbPath>()) {
      CAPTURE(sw);
      CAPTURE(sh);
      CAPTURE(dw);
      CAPTURE(dh);
      CAPTURE(to_string(path));
      geotrack::features::detail::LinearResizer r;
      cv::Mat out(dh, dw, CV_8UC1);
      r.prepare(src.size(), out.size());
      r.run(src, out, path);
      CHECK(cv::norm(out, expected, cv::NORM_INF) == 0);
    }
  }
}

TEST_CASE("orb: the smoothing equals cv::GaussianBlur(7 x 7 sigma 2) of a sub-matrix on every path") {
  std::mt19937 rng(9);
  for (int t = 0; t < 20; ++t) {
    const int w = 10 + static_cast<int>(rng() % 300), h = 10 + static_cast<int>(rng() % 120);
    const cv::Mat img = t % 2 ? synthetic(w, h, static_cast<std::uint32_t>(t)) : cv::Mat(h, w, CV_8UC1);
    if (t % 2 == 0) cv::randu(img, 0, 256);
    cv::Mat expected(h, w, CV_8UC1, cv::Scalar(0));
    const cv::Rect inner(1, 1, w - 2, h - 2);
    cv::Mat dst = expected(inner);
    cv::GaussianBlur(img(inner), dst, {7, 7}, 2, 2, cv::BORDER_REFLECT_101);
    for (const OrbPath path : geotrack::test::supported_paths<OrbPath>()) {
      CAPTURE(w);
      CAPTURE(h);
      CAPTURE(to_string(path));
      geotrack::features::detail::Gaussian7 g;
      cv::Mat out(h, w, CV_8UC1, cv::Scalar(0));
      g.run({img.ptr(), static_cast<std::ptrdiff_t>(img.step[0]), w, h}, out.ptr(),
            static_cast<std::ptrdiff_t>(out.step[0]), 3, w - 3, 3, h - 3, path);
      const cv::Rect core(3, 3, w - 6, h - 6);
      CHECK(cv::norm(out(core), expected(core), cv::NORM_INF) == 0);
    }
  }
}

TEST_CASE("orb: empty small and flat images and the options") {
  SimdOrb orb;
  CHECK(orb.path() != OrbPath::automatic);
  CHECK(orb.detect_and_compute(cv::Mat(), cv::Mat(), 100).empty());
  for (const cv::Size size : {cv::Size(40, 40), cv::Size(63, 200), cv::Size(300, 200)}) {
    const cv::Mat flat(size, CV_8UC1, cv::Scalar(128));
    const Features f = orb.detect_and_compute(flat, cv::Mat(), 100);
    std::vector<cv::KeyPoint> kp;
    cv::Mat desc;
    cv::ORB::create(100)->detectAndCompute(flat, cv::noArray(), kp, desc);
    check_equal(f, kp, desc);
    CHECK(f.empty());
  }
  const cv::Mat small = synthetic(70, 70, 3);  // one level just holds keypoints (70 > 2 x 31)
  std::vector<cv::KeyPoint> kp;
  cv::Mat desc;
  cv::ORB::create(50)->detectAndCompute(small, cv::noArray(), kp, desc);
  check_equal(orb.detect_and_compute(small, cv::Mat(), 50), kp, desc);
  // A fully masked image gives nothing.
  CHECK(orb.detect_and_compute(synthetic(200, 200, 4), cv::Mat(200, 200, CV_8UC1, cv::Scalar(0)), 100).empty());

  const SimdOrb::Options o;
  CHECK(o.path == OrbPath::automatic);
  CHECK(o.scale_factor == 1.2f);
  CHECK(o.levels == 8);
  CHECK(o.edge_threshold == 31);
  CHECK(o.fast_threshold == 20);
  CHECK_THROWS_AS(SimdOrb({.scale_factor = 1.0f}), geotrack::Error);
  CHECK_THROWS_AS(SimdOrb({.levels = 0}), geotrack::Error);
  CHECK_THROWS_AS(SimdOrb({.edge_threshold = 21}), geotrack::Error);
  CHECK_THROWS_AS(SimdOrb({.fast_threshold = 255}), geotrack::Error);
  // Timings of the last call are filled per level.
  // (after the fully masked call above: a call without a mask uses none, whatever masks the
  // levels kept from an earlier call of another size)
  const cv::Mat after_mask = synthetic(400, 300, 5);
  cv::ORB::create(300)->detectAndCompute(after_mask, cv::noArray(), kp, desc);
  check_equal(orb.detect_and_compute(after_mask, cv::Mat(), 300), kp, desc);
  CHECK(orb.timings().level_fast_ms.size() == 8);
  CHECK(orb.timings().level_keypoints[0] > 0);
  CHECK(orb.timings().total_ms > 0);
}
