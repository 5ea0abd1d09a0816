// SPDX-License-Identifier: MIT
/// @file Test/benchmark helpers: the Songdo scenes with their boxes, warps by known homographies
/// (the campaign's geometric distortion).
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/campaign/distortion.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/metrics/registration.hpp"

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
  for (const auto& d : io::read_yolo_labels(dir / (name + ".txt"), s.image.cols, s.image.rows))
    s.boxes.push_back(d.box);
  return s;
}

/// A warped copy of a scene: `image = warpPerspective(scene, cur_from_ref)`, boxes mapped and
/// clipped like the campaign (centre and size clipped independently to [0, W] x [0, H]).
struct Warp {
  Homography cur_from_ref = Homography::Identity();
  cv::Mat image;
  std::vector<Box> boxes;
};

/// The campaign's geometric distortion (stabilo-optimize's geometric steps, no photometric
/// steps, campaign::draw_geometry), with every range scaled by `strength` (1 = the campaign's).
inline Homography random_homography(Rng& rng, double w, double h, double strength = 1.0) {
  campaign::DistortionOptions o;
  o.translation_frac *= strength;
  o.max_angle_deg *= strength;
  o.scale_min = 1 - (1 - o.scale_min) * strength;
  o.scale_max = 1 + (o.scale_max - 1) * strength;
  o.max_perspective *= strength;
  const int iw = static_cast<int>(w), ih = static_cast<int>(h);
  return campaign::true_homography(campaign::draw_geometry(rng, iw, ih, o), iw, ih);
}

/// The scene warped by `cur_from_ref`, boxes mapped and clipped like the campaign.
inline Warp make_warp(const Scene& s, const Homography& cur_from_ref) {
  Warp w;
  w.cur_from_ref = cur_from_ref;
  cv::Mat hm(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) hm.at<double>(i, j) = cur_from_ref(i, j);
  cv::warpPerspective(s.image, w.image, hm, s.image.size());
  w.boxes = campaign::warp_boxes(s.boxes, cur_from_ref, s.image.cols, s.image.rows);
  return w;
}

}  // namespace geotrack::test
