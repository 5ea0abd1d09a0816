// SPDX-License-Identifier: MIT
/// @file Shared parts of the georegistration commands: options, JSON report, matrices.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/homography.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/registration/georegistration.hpp"

namespace geotrack::cli {

inline void add_georegistration_options(CLI::App& cmd, registration::GeoregistrationOptions& o) {
  cmd.add_option("--max-features", o.max_features, "Initial RootSIFT feature budget per image (default 250000)");
  cmd.add_option("--min-features", o.min_features, "No halving-and-retry below this budget (default 10000)");
  cmd.add_option("--ratio", o.ratio, "Ratio-test ratio, strict (default 0.55)");
  cmd.add_option("--method", o.fitter.method,
                 "OpenCV robust method code: 38 MAGSAC++, 8 RANSAC, 32 USAC_DEFAULT, ... (default 38)");
  cmd.add_option("--threshold", o.fitter.threshold_px, "Reprojection threshold (px, default 3)");
  cmd.add_option("--max-iters", o.fitter.max_iterations, "Robust-fit iterations (default 10000)");
  cmd.add_option("--confidence", o.fitter.confidence, "Robust-fit confidence (default 0.999999)");
  cmd.add_option("--min-inliers", o.min_inliers,
                 "Fewer inliers = no consensus (default 20; 0 = accept any model as the reference)");
  cmd.add_option("--warn-inliers", o.warn_inliers, "Warn below this many inliers (default 50)");
  cmd.add_option("--tile", o.tile_px,
                 "Detect features in tiles of this side (px) to bound memory on large images (default 0 = off)");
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

namespace detail {
/// A 3x3 homography from the rows, cols and data of an OpenCV matrix node. @throws Error naming the file.
inline Homography opencv_matrix_3x3(const std::string& path, const std::string& rows, const std::string& cols,
                                    const std::vector<std::string_view>& data) {
  if (io::trim(rows) != "3" || io::trim(cols) != "3")
    throw make_error({path}, "expected a 3x3 matrix", rows + "x" + cols);
  if (data.size() != 9) throw make_error({path, 0, "data"}, "expected 9 values, found " + std::to_string(data.size()));
  Homography h;
  for (int i = 0; i < 9; ++i) {
    h(i / 3, i % 3) = io::parse_double(data[static_cast<std::size_t>(i)], {path, 0, "data"});
    if (!std::isfinite(h(i / 3, i % 3)))
      throw make_error({path, 0, "data"}, "value is not finite", data[static_cast<std::size_t>(i)]);
  }
  return h;
}
}  // namespace detail

/// A homography from an OpenCV FileStorage file (the first top-level node: `<opencv_storage><H
/// type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>...</data></H>` in XML,
/// `H: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [...]}` in YAML) or a text file of 9
/// numbers. The OpenCV formats are read with pugixml and yaml-cpp, not cv::FileStorage, whose
/// parser crashes on some malformed files (a SEGV found by tests/fuzz/homography_any_fuzz.cpp).
/// @throws Error naming the file.
inline Homography read_homography_any(const std::string& path) {
  const auto ext = std::filesystem::path(path).extension().string();
  if (ext == ".xml") {
    const std::string text = io::read_file(path);
    pugi::xml_document doc;
    if (!doc.load_buffer(text.data(), text.size()))
      throw make_error({path}, "not an OpenCV XML matrix file (malformed XML)");
    const pugi::xml_node root = doc.child("opencv_storage");
    const pugi::xml_node m =
        root ? root.find_child([](const pugi::xml_node& n) { return n.type() == pugi::node_element; })
             : pugi::xml_node();
    if (!m) throw make_error({path}, "not an OpenCV XML matrix file (no <opencv_storage> with a matrix)");
    std::vector<std::string_view> values;
    std::string data = m.child("data").child_value();
    for (char& c : data)
      if (c == '\n' || c == '\r') c = ' ';
    for (auto v : io::split_fields(data)) values.push_back(v);
    return detail::opencv_matrix_3x3(path, m.child("rows").child_value(), m.child("cols").child_value(), values);
  }
  if (ext == ".yml" || ext == ".yaml") {
    std::string text = io::read_file(path);
    if (text.rfind("%YAML", 0) == 0)
      text.erase(0, text.find('\n'));  // OpenCV's "%YAML:1.0" is not a YAML 1.2 directive
    try {
      const YAML::Node root = YAML::Load(text);
      if (!root.IsMap() || root.size() == 0)
        throw make_error({path}, "not an OpenCV YAML matrix file (no top-level mapping)");
      const YAML::Node m = root.begin()->second;
      if (!m.IsMap() || !m["rows"] || !m["cols"] || !m["data"] || !m["data"].IsSequence() || !m["rows"].IsScalar() ||
          !m["cols"].IsScalar())
        throw make_error({path}, "not an OpenCV YAML matrix file (the first node has no rows, cols and data)");
      std::vector<std::string> keep;
      for (const auto& x : m["data"]) {
        if (!x.IsScalar()) throw make_error({path, 0, "data"}, "expected numbers");
        keep.push_back(x.Scalar());
      }
      std::vector<std::string_view> values(keep.begin(), keep.end());
      return detail::opencv_matrix_3x3(path, m["rows"].Scalar(), m["cols"].Scalar(), values);
    } catch (const YAML::Exception& e) {
      throw make_error({path, e.mark.line + 1}, "not an OpenCV YAML matrix file: " + e.msg);
    }
  }
  return io::read_geo_transf(path);
}

/// Mean distance of the four image corners mapped by `est` and `truth` (destination pixels).
inline double corner_error(const Homography& est, const Homography& truth, double w, double h) {
  double e = 0;
  for (const Vec2& c : {Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)})
    e += (apply(est, c).point - apply(truth, c).point).norm();
  return e / 4;
}

}  // namespace geotrack::cli
