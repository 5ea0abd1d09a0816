// SPDX-License-Identifier: MIT
/// @file What the campaign benchmarks share: a 4K Songdo scene decoded once (OpenCV on one
/// thread, as each of the campaign's workers) and the campaign's first 20 draws of seed 0.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geotrack/campaign/distortion.hpp"

namespace geotrack::bench {

/// `songdo-scenes/<name>` of the data folder (empty when it is missing).
inline const cv::Mat& songdo_scene(const std::string& name) {
  static std::map<std::string, cv::Mat> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    cv::setNumThreads(1);
    it = cache
             .emplace(name, cv::imread((std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes" / name).string(),
                                       cv::IMREAD_COLOR))
             .first;
  }
  return it->second;
}

/// The campaign's draws for a 4K scene: seed 0, 20 trials (blur k = 1 / 3 / 5 as drawn).
inline const std::vector<campaign::DistortionDraw>& campaign_draws() {
  static const std::vector<campaign::DistortionDraw> d = [] {
    Rng rng(0);
    std::vector<campaign::DistortionDraw> v;
    for (int i = 0; i < 20; ++i) v.push_back(campaign::draw_distortion(rng, 3840, 2160));
    return v;
  }();
  return d;
}

}  // namespace geotrack::bench
