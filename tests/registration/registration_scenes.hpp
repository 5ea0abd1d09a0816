// SPDX-License-Identifier: MIT
/// @file Test/benchmark helpers: the Songdo scenes with their boxes, warps by known homographies,
/// the mean corner error of reference/stabilisation.md §4.
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/homography.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/io/yolo.hpp"

namespace geotrack::test {

inline const std::vector<std::string>& songdo_scene_names() {
  static const std::vector<std::string> names = {"00003", "00972", "03936"};
  return names;
}

struct Scene {
  cv::Mat image;           ///< BGR 3840 x 2160
  std::vector<Box> boxes;  ///< vehicle boxes, px
};

/// Loads `songdo-scenes/<name>.jpg` and its YOLO boxes (converted to pixels).
inline Scene load_scene(const std::filesystem::path& dir, const std::string& name) {
  Scene s;
  s.image = cv::imread((dir / (name + ".jpg")).string(), cv::IMREAD_COLOR);
  for (const auto& d : io::read_yolo_labels(dir / (name + ".txt"), s.image.cols, s.image.rows)) s.boxes.push_back(d.box);
  return s;
}

/// A warped copy of a scene: `image = warpPerspective(scene, cur_from_ref)`, boxes mapped and
/// clipped like the campaign (centre and size clipped independently to [0, W] x [0, H]).
struct Warp {
  Homography cur_from_ref = Homography::Identity();
  cv::Mat image;
  std::vector<Box> boxes;
};

/// Draws the campaign's geometric distortion (reference/stabilisation.md §4 steps 1-4, no
/// photometric steps): H = T R S P, scaled by `strength` (1 = the campaign's ranges).
inline Homography random_homography(Rng& rng, double w, double h, double strength = 1.0) {
  const double tx = rng.uniform(-w / 10, w / 10) * strength, ty = rng.uniform(-h / 10, h / 10) * strength;
  const double angle = rng.uniform(-15, 15) * strength;
  const double s = 1 + (rng.uniform(0.95, 1.05) - 1) * strength;
  const double p1 = rng.uniform(-5e-5, 5e-5) * strength, p2 = rng.uniform(-5e-5, 5e-5) * strength;
  Homography t = Homography::Identity(), r = Homography::Identity(), sc = Homography::Identity(),
             p = Homography::Identity();
  t(0, 2) = tx;
  t(1, 2) = ty;
  const cv::Mat rm = cv::getRotationMatrix2D(cv::Point2f(static_cast<float>(w / 2), static_cast<float>(h / 2)), angle, 1);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = rm.at<double>(i, j);
  sc(0, 0) = s;
  sc(1, 1) = s;
  p(2, 0) = p1;
  p(2, 1) = p2;
  return t * r * sc * p;
}

inline Warp make_warp(const Scene& s, const Homography& cur_from_ref) {
  Warp w;
  w.cur_from_ref = cur_from_ref;
  cv::Mat hm(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) hm.at<double>(i, j) = cur_from_ref(i, j);
  cv::warpPerspective(s.image, w.image, hm, s.image.size());
  const double W = s.image.cols, H = s.image.rows;
  for (const Box& b : s.boxes) {
    const MappedBox m = map_box(cur_from_ref, b);
    if (!m) continue;
    w.boxes.push_back({std::clamp(m.box.cx, 0.0, W), std::clamp(m.box.cy, 0.0, H), std::clamp(m.box.w, 0.0, W),
                       std::clamp(m.box.h, 0.0, H)});
  }
  return w;
}

/// Mean over the four image corners of || c - ref_from_cur_est(cur_from_ref(c)) || (px).
inline double mean_corner_error(const Homography& cur_from_ref, const Homography& ref_from_cur_est, double w, double h) {
  const Vec2 cs[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  double sum = 0;
  for (const Vec2& c : cs) {
    const MappedPoint a = apply(cur_from_ref, c);
    const MappedPoint b = a ? apply(ref_from_cur_est, a.point) : MappedPoint{Status::degenerate, {}};
    sum += b ? (b.point - c).norm() : 1e9;
  }
  return sum / 4;
}

}  // namespace geotrack::test
