// SPDX-License-Identifier: MIT
/// @file Contract tests of geotrack's pyramidal Lucas-Kanade tracker (features::PyramidalLK)
/// against cv::calcOpticalFlowPyrLK of OpenCV 4.6: bit for bit the same points, statuses and
/// errors on the Songdo scenes as the camera-motion compensation feeds them (grey, half size,
/// its Shi-Tomasi corners, the next frame shifted and rotated) and on synthetic images (odd and
/// tiny sizes, flat images, points at and beyond the border, other options), for every SIMD path.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "geotrack/campaign/scenes.hpp"
#include "geotrack/features/lucas_kanade.hpp"
#include "simd_paths.hpp"
#include "test_support.hpp"

using geotrack::features::LkPyramid;
using geotrack::features::LucasKanadePath;
using geotrack::features::PyramidalLK;
using geotrack::features::PyramidalLKOptions;

namespace {

struct Flow {
  std::vector<cv::Point2f> pts;
  std::vector<std::uint8_t> status;
  std::vector<float> err;
};

constexpr float kSentinel = -12345.f;  ///< err where neither implementation defines it

Flow opencv_flow(const cv::Mat& prev, const cv::Mat& next, const std::vector<cv::Point2f>& p,
                 const PyramidalLKOptions& o) {
  Flow f;
  f.err.assign(p.size(), kSentinel);  // OpenCV writes into the vector's memory (same size)
  cv::calcOpticalFlowPyrLK(prev, next, p, f.pts, f.status, f.err, cv::Size(o.win_width, o.win_height), o.max_level,
                           cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, o.max_count, o.epsilon), 0,
                           o.min_eig_threshold);
  return f;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

/// Index of the first point whose position, status or error differs (the size when none).
std::size_t first_difference(const Flow& a, const Flow& b) {
  std::size_t i = 0;
  while (i < a.pts.size() && i < b.pts.size() && std::memcmp(&a.pts[i], &b.pts[i], sizeof(cv::Point2f)) == 0 &&
         a.status[i] == b.status[i] && std::memcmp(&a.err[i], &b.err[i], sizeof(float)) == 0)
    ++i;
  return i;
}

/// Every path's flow equals OpenCV's bit for bit, both through calc() and through kept
/// pyramids; returns the number of points OpenCV tracked (status 1).
std::size_t check_all_paths(const cv::Mat& prev, const cv::Mat& next, const std::vector<cv::Point2f>& pts,
                            PyramidalLKOptions o = {}) {
  const Flow expected = opencv_flow(prev, next, pts, o);
  for (const LucasKanadePath path : geotrack::test::supported_paths<LucasKanadePath>()) {
    o.path = path;
    PyramidalLK lk(o);
    Flow got;
    got.err.assign(pts.size(), kSentinel);
    lk.calc(prev, next, pts, got.pts, got.status, got.err);
    CAPTURE(to_string(path));
    CAPTURE(prev.cols);
    CAPTURE(prev.rows);
    CAPTURE(pts.size());
    CAPTURE(o.win_width);
    CAPTURE(o.win_height);
    CAPTURE(o.max_level);
    CAPTURE(first_difference(got, expected));
    CHECK(same_bits(got.pts, expected.pts));
    CHECK(same_bits(got.status, expected.status));
    CHECK(same_bits(got.err, expected.err));
    // The same through pyramids built once and tracked twice (the GMC's reuse).
    LkPyramid a, b;
    lk.build(prev, a);
    lk.build(next, b);
    for (int k = 0; k < 2; ++k) {
      Flow again;
      again.err.assign(pts.size(), kSentinel);
      lk.track(a, b, pts, again.pts, again.status, again.err);
      CHECK(same_bits(again.pts, expected.pts));
      CHECK(same_bits(again.status, expected.status));
      CHECK(same_bits(again.err, expected.err));
    }
  }
  std::size_t ok = 0;
  for (const auto s : expected.status) ok += s;
  return ok;
}

cv::Mat textured(int w, int h, std::uint32_t seed, double blur = 1.5) {
  cv::Mat img(h, w, CV_8UC1);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(u(rng));
  if (blur > 0 && w > 1 && h > 1) cv::GaussianBlur(img, img, cv::Size(0, 0), blur);
  return img;
}

cv::Mat moved(const cv::Mat& img, double dx, double dy, double angle_deg) {
  const cv::Mat m = cv::getRotationMatrix2D(
      cv::Point2f(static_cast<float>(img.cols) / 2, static_cast<float>(img.rows) / 2), angle_deg, 1.0);
  cv::Mat mm = m.clone();
  mm.at<double>(0, 2) += dx, mm.at<double>(1, 2) += dy;
  cv::Mat out;
  cv::warpAffine(img, out, mm, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  return out;
}

std::vector<cv::Point2f> corners(const cv::Mat& img, int n = 1000) {
  std::vector<cv::Point2f> c;
  cv::goodFeaturesToTrack(img, c, n, 0.01, 1, cv::noArray(), 3, false, 0.04);
  return c;
}

/// Points on a grid over and beyond the image (fractional positions, the border, outside).
std::vector<cv::Point2f> grid_points(int w, int h, std::uint32_t seed, int n = 400) {
  std::vector<cv::Point2f> p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(-30.f, static_cast<float>(w) + 30.f),
      uy(-30.f, static_cast<float>(h) + 30.f);
  for (int i = 0; i < n; ++i) p.emplace_back(ux(rng), uy(rng));
  for (const float x : {0.f, 0.5f, static_cast<float>(w) - 1, static_cast<float>(w) - 0.5f, static_cast<float>(w)})
    for (const float y : {0.f, 0.25f, static_cast<float>(h) - 1, static_cast<float>(h) - 0.75f, static_cast<float>(h)})
      p.emplace_back(x, y);
  p.emplace_back(-21.f, -21.f), p.emplace_back(-10.5f, 3.f), p.emplace_back(-22.f, 5.f);
  p.emplace_back(static_cast<float>(w) + 20.f, 4.f), p.emplace_back(3.f, static_cast<float>(h) + 21.f);
  return p;
}

}  // namespace

TEST_CASE("lucas_kanade: equal to cv::calcOpticalFlowPyrLK on the Songdo scenes as the GMC feeds them on every path") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto scenes = geotrack::campaign::load_scenes(geotrack::test::data_path("songdo-scenes"));
  REQUIRE(scenes.size() == 3);
  for (const auto& scene : scenes) {
    cv::Mat grey, small;
    cv::cvtColor(scene.image, grey, cv::COLOR_BGR2GRAY);
    cv::resize(grey, small, cv::Size(grey.cols / 2, grey.rows / 2));
    const auto pts = corners(small);
    CAPTURE(scene.name);
    REQUIRE(pts.size() == 1000);
    CHECK(check_all_paths(small, moved(small, 3.3, -2.2, 0.4), pts) > 900);
    CHECK(check_all_paths(small, moved(small, -17.6, 9.1, -1.5), pts) > 500);
    CHECK(check_all_paths(small, small, pts) == 1000);
  }
  // Two different scenes: weak matches, many points lost.
  cv::Mat g0, g1;
  cv::cvtColor(scenes[0].image, g0, cv::COLOR_BGR2GRAY);
  cv::cvtColor(scenes[1].image, g1, cv::COLOR_BGR2GRAY);
  cv::resize(g0, g0, cv::Size(g0.cols / 2, g0.rows / 2));
  cv::resize(g1, g1, cv::Size(g1.cols / 2, g1.rows / 2));
  check_all_paths(g0, g1, corners(g0));
}

TEST_CASE("lucas_kanade: equal to OpenCV on synthetic images of odd and tiny sizes") {
  std::uint32_t seed = 1;
  for (const cv::Size sz : {cv::Size(333, 333), cv::Size(1000, 200), cv::Size(503, 283), cv::Size(64, 43),
                            cv::Size(43, 64), cv::Size(44, 44), cv::Size(22, 90), cv::Size(21, 21), cv::Size(9, 7),
                            cv::Size(5, 5), cv::Size(2, 30), cv::Size(30, 1), cv::Size(1, 1)}) {
    const cv::Mat a = textured(sz.width, sz.height, seed++);
    const cv::Mat b = moved(a, 1.7, -0.6, 2.0);
    CAPTURE(sz.width);
    CAPTURE(sz.height);
    check_all_paths(a, b, grid_points(sz.width, sz.height, seed++));
    if (sz.width >= 3 && sz.height >= 3) check_all_paths(a, b, corners(a, 300));
  }
}

TEST_CASE("lucas_kanade: equal to OpenCV on flat and nearly flat images and with other options") {
  const cv::Mat flat(120, 150, CV_8UC1, cv::Scalar(77));
  CHECK(check_all_paths(flat, flat, grid_points(150, 120, 5)) == 0);  // no gradient: every point lost
  cv::Mat ramp(120, 150, CV_8UC1);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(x + y / 3);
  check_all_paths(ramp, moved(ramp, 0.5, 0.5, 0), grid_points(150, 120, 6));  // one-directional gradient
  const cv::Mat a = textured(640, 360, 11, 2.5), b = moved(a, 6.25, 3.5, 3.0);
  const auto pts = corners(a, 500);
  check_all_paths(a, b, pts, {.win_width = 15, .win_height = 9, .max_level = 2});
  check_all_paths(a, b, pts, {.win_width = 31, .win_height = 31, .max_level = 5});
  check_all_paths(a, b, pts, {.win_width = 8, .win_height = 8, .max_level = 0});
  check_all_paths(a, b, pts, {.win_width = 3, .win_height = 5, .max_level = 1, .max_count = 5, .epsilon = 0.1});
  check_all_paths(a, b, pts, {.max_count = 200, .epsilon = 0, .min_eig_threshold = 1e-3});
  // A sub-matrix with room around it: OpenCV reads the parent's pixels as the border.
  const cv::Mat big = textured(700, 420, 12), big2 = moved(big, 2.5, -1.25, 1.0);
  const cv::Rect roi(30, 25, 600, 360);
  check_all_paths(big(roi), big2(roi), corners(big(roi), 400));
  const cv::Rect edge(5, 0, 600, 360);  // too little room: reflected border
  check_all_paths(big(edge), big2(edge), corners(big(edge), 400));
}

TEST_CASE("lucas_kanade: options are validated and empty input gives empty output") {
  CHECK_THROWS_AS(PyramidalLK({.win_width = 2}), geotrack::Error);
  CHECK_THROWS_AS(PyramidalLK({.win_height = 1}), geotrack::Error);
  CHECK_THROWS_AS(PyramidalLK({.max_level = -1}), geotrack::Error);
  const PyramidalLKOptions d;
  CHECK(d.win_width == 21);
  CHECK(d.win_height == 21);
  CHECK(d.max_level == 3);
  CHECK(d.max_count == 30);
  CHECK(d.epsilon == 0.01);
  CHECK(d.min_eig_threshold == 1e-4);
  PyramidalLK lk;
  std::vector<cv::Point2f> out{{1, 2}};
  std::vector<std::uint8_t> st{1};
  std::vector<float> err{1};
  const cv::Mat img = textured(50, 50, 3);
  lk.calc(img, img, {}, out, st, err);
  CHECK(out.empty());
  CHECK(st.empty());
  CHECK_THROWS_AS(lk.calc(img, textured(40, 50, 3), {{5.f, 5.f}}, out, st, err), geotrack::Error);
  CHECK_THROWS_AS(lk.calc(cv::Mat(10, 10, CV_8UC3), img, {{5.f, 5.f}}, out, st, err), geotrack::Error);
}
