// SPDX-License-Identifier: MIT
/// @file Exclusion masks: margin, truncation, clamping and exclusive bounds (stabilisation.md §1
/// step 2), and no keypoint inside an enlarged box on a real scene.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "geotrack/registration.hpp"
#include "registration_scenes.hpp"
#include "test_support.hpp"

using namespace geotrack;
using registration::exclusion_mask;
using registration::mask_rect;

TEST_CASE("mask rectangle enlarges by the margin and truncates toward zero") {
  // w' = 10 * 1.15 = 11.5 about cx = 20: x1 = int(14.25) = 14, x2 = int(25.75) = 25.
  const auto r = mask_rect({20, 30, 10, 4}, 0.15, 100, 100);
  CHECK(r.x0 == 14);
  CHECK(r.x1 == 25);
  // h' = 4.6 about 30: y1 = int(27.7) = 27, y2 = int(32.3) = 32.
  CHECK(r.y0 == 27);
  CHECK(r.y1 == 32);
  const cv::Mat m = exclusion_mask({100, 100}, std::vector<Box>{{20, 30, 10, 4}}, 0.15);
  CHECK(m.type() == CV_8UC1);
  CHECK(m.at<std::uint8_t>(30, 13) == 255);
  CHECK(m.at<std::uint8_t>(30, 14) == 0);
  CHECK(m.at<std::uint8_t>(30, 24) == 0);
  CHECK(m.at<std::uint8_t>(30, 25) == 255);  // upper bound exclusive
  CHECK(m.at<std::uint8_t>(26, 20) == 255);
  CHECK(m.at<std::uint8_t>(27, 20) == 0);
  CHECK(m.at<std::uint8_t>(31, 20) == 0);
  CHECK(m.at<std::uint8_t>(32, 20) == 255);
  CHECK(cv::countNonZero(m == 0) == 11 * 5);
}

TEST_CASE("mask rectangles are clamped at the image borders") {
  const int W = 64, H = 48;
  // Left/top: x1 = int(1 - 2.5) = int(-1.5) = -1 -> 0; x2 = int(3.5) = 3.
  auto r = mask_rect({1, 1, 5, 5}, 0.0, W, H);
  CHECK(r.x0 == 0);
  CHECK(r.x1 == 3);
  CHECK(r.y0 == 0);
  CHECK(r.y1 == 3);
  // Right/bottom: x2 = int(63 + 5) = 68 -> W; y2 -> H.
  r = mask_rect({63, 47, 10, 10}, 0.0, W, H);
  CHECK(r.x0 == 58);
  CHECK(r.x1 == W);
  CHECK(r.y0 == 42);
  CHECK(r.y1 == H);
  cv::Mat m = exclusion_mask({W, H}, std::vector<Box>{{63, 47, 10, 10}}, 0.0);
  CHECK(m.at<std::uint8_t>(H - 1, W - 1) == 0);
  CHECK(m.at<std::uint8_t>(H - 1, 57) == 255);
  // Entirely outside: empty, the mask stays 255.
  for (const Box& b : {Box{-20, 10, 8, 8}, Box{10, -20, 8, 8}, Box{W + 20.0, 10, 8, 8}, Box{10, H + 20.0, 8, 8}}) {
    CHECK(mask_rect(b, 0.15, W, H).empty());
    m = exclusion_mask({W, H}, std::vector<Box>{b}, 0.15);
    CHECK(cv::countNonZero(m) == W * H);
  }
  // A box larger than the image masks everything.
  m = exclusion_mask({W, H}, std::vector<Box>{{32, 24, 1000, 1000}}, 0.15);
  CHECK(cv::countNonZero(m) == 0);
  // Non-finite boxes and zero-size boxes mask nothing.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m = exclusion_mask({W, H}, std::vector<Box>{{nan, 10, 5, 5}, {10, 10, 0, 0}, {10, 10, -5, 5}}, 0.15);
  CHECK(cv::countNonZero(m) == W * H);
  // Truncation is toward zero, not floor: 10.7 - 1.5 = 9.2 -> 9, 10.7 + 1.5 = 12.2 -> 12.
  r = mask_rect({10.7, 10.7, 3, 3}, 0.0, W, H);
  CHECK(r.x0 == 9);
  CHECK(r.x1 == 12);
}

namespace {
/// How deep (px) a point lies inside the rectangle, <= 0 when outside.
double depth_inside(const registration::MaskRect& r, double x, double y) {
  return std::min({x - r.x0, r.x1 - x, y - r.y0, r.y1 - y});
}
}  // namespace

TEST_CASE("no keypoint lies inside an enlarged box on a real scene") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  const test::Scene s = test::load_scene(test::data_path("songdo-scenes"), "00972");
  REQUIRE(!s.boxes.empty());
  std::vector<registration::MaskRect> rects;
  for (const Box& b : s.boxes) rects.push_back(mask_rect(b, 0.15, s.image.cols, s.image.rows));
  for (double downsample : {1.0, 0.5}) {
    registration::RegistrarOptions o;
    o.downsample = downsample;
    registration::PaperRegistrar reg(o);
    REQUIRE(reg.set_reference(s.image, s.boxes).ok());
    double worst = -1e9;
    std::size_t inside = 0;
    for (const auto& kp : reg.reference()->features.keypoints)
      for (const auto& r : rects) {
        const double d = depth_inside(r, kp.pt.x, kp.pt.y);
        worst = std::max(worst, d);
        // At full resolution no keypoint is inside. Downscaled, the bilinear mask lets its
        // boundary pixels through (non-zero = allowed at ORB's level 0), and a keypoint's position
        // is scaled back by 1/downsample: allow that one small-image pixel at the edge, no more.
        inside += d > (downsample == 1.0 ? 0.0 : 1.0 / downsample);
      }
    std::printf("masks, downsample %.1f: deepest keypoint %.2f px inside an enlarged box (<= 0: outside)\n", downsample,
                worst);
    CHECK(inside == 0);
    // And without masks, keypoints do fall inside the boxes (the test can fail).
    o.use_masks = false;
    registration::PaperRegistrar unmasked(o);
    REQUIRE(unmasked.set_reference(s.image, s.boxes).ok());
    std::size_t inside_unmasked = 0;
    for (const auto& kp : unmasked.reference()->features.keypoints)
      for (const auto& r : rects) inside_unmasked += depth_inside(r, kp.pt.x, kp.pt.y) > 2.0 / downsample;
    CHECK(inside_unmasked > 0);
  }
}
