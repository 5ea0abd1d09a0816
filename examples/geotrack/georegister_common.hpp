// SPDX-License-Identifier: MIT
/// @file Shared parts of the georegistration commands: options, JSON report, matrices.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdio>
#include <string>

#include "geotrack/core/homography.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/registration/georegistration.hpp"

namespace geotrack::cli {

inline void add_georegistration_options(CLI::App& cmd, registration::GeoregistrationOptions& o) {
  cmd.add_option("--max-features", o.max_features, "Initial RootSIFT feature budget per image (default 250000)");
  cmd.add_option("--min-features", o.min_features, "No halving-and-retry below this budget (default 10000)");
  cmd.add_option("--ratio", o.ratio, "Ratio-test ratio, strict (default 0.55)");
  cmd.add_option("--method", o.fitter.method, "OpenCV robust method code: 38 MAGSAC++, 8 RANSAC, 32 USAC_DEFAULT, ... (default 38)");
  cmd.add_option("--threshold", o.fitter.threshold_px, "Reprojection threshold (px, default 3)");
  cmd.add_option("--max-iters", o.fitter.max_iterations, "Robust-fit iterations (default 10000)");
  cmd.add_option("--confidence", o.fitter.confidence, "Robust-fit confidence (default 0.999999)");
  cmd.add_option("--min-inliers", o.min_inliers, "Fewer inliers = no consensus (default 20; 0 = accept any model as the reference)");
  cmd.add_option("--warn-inliers", o.warn_inliers, "Warn below this many inliers (default 50)");
  cmd.add_option("--tile", o.tile_px, "Detect features in tiles of this side (px) to bound memory on large images (default 0 = off)");
}

inline nlohmann::json report_json(const registration::GeoregistrationReport& r) {
  std::vector<double> h;
  for (int i = 0; i < 9; ++i) h.push_back(r.dst_from_src(i / 3, i % 3));
  return {{"H", h},
          {"status", std::string(to_string(r.status))},
          {"inliers", r.inliers},
          {"good_matches", r.good_matches},
          {"keypoints_src", r.keypoints_src},
          {"keypoints_dst", r.keypoints_dst},
          {"attempts", r.attempts},
          {"features", r.features_used},
          {"ms", r.total_ms},
          {"peak_rss_mib", r.peak_rss_mib}};
}

inline void print_matrix(const Homography& h) {
  for (int i = 0; i < 3; ++i) std::printf("%.12g %.12g %.12g\n", h(i, 0), h(i, 1), h(i, 2));
}

/// A homography from OpenCV XML/YAML (first node) or a text file of 9 numbers.
/// @throws Error naming the file.
inline Homography read_homography_any(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  if (ext == ".xml" || ext == ".yml" || ext == ".yaml") {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    cv::Mat m;
    if (fs.isOpened()) fs.getFirstTopLevelNode() >> m;
    if (m.rows != 3 || m.cols != 3) throw make_error({path}, "expected a 3x3 matrix");
    m.convertTo(m, CV_64F);
    Homography h;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) h(i, j) = m.at<double>(i, j);
    return h;
  }
  return io::read_geo_transf(path);
}

/// Mean distance of the four image corners mapped by `est` and `truth` (destination pixels).
inline double corner_error(const Homography& est, const Homography& truth, double w, double h) {
  double e = 0;
  for (const Vec2& c : {Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)}) e += (apply(est, c).point - apply(truth, c).point).norm();
  return e / 4;
}

}  // namespace geotrack::cli
