// SPDX-License-Identifier: MIT
/// @file Drawing a road segmentation (lane quadrilaterals, io/segmentation.hpp) on its orthophoto
/// for checking it (geo-trax 1.1's segmentation-overlay tool): each lane filled translucently in
/// its section's colour, outlined, and labelled `section/lane` near its centroid (staggered along the lane so that
/// neighbours' labels do not overlap). Coordinates are orthophoto pixels, as in the segmentation CSV (no half-pixel
/// shift).
#pragma once

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/lanes.hpp"

namespace geotrack::io {

struct SegmentationOverlayOptions {
  double alpha = 0.35;      ///< opacity of the lane fill, [0, 1]; default 0.35
  int line_px = 3;          ///< outline width (px of the output image), >= 1; default 3
  double font_scale = 1.0;  ///< label size (OpenCV Hershey scale), > 0; default 1
  bool labels = true;       ///< write `section/lane` at each lane's centroid; default on
  int max_side_px = 0;      ///< downscale so that the long side is at most this (px); 0 = full size (default)
  void validate() const {
    if (!(alpha >= 0 && alpha <= 1)) throw make_error({"", 0, "--alpha"}, "must be in [0, 1]", value_text(alpha));
    if (line_px < 1) throw make_error({"", 0, "--line-width"}, "must be >= 1", value_text(line_px));
    if (!(font_scale > 0)) throw make_error({"", 0, "--font-scale"}, "must be > 0", value_text(font_scale));
    if (max_side_px < 0) throw make_error({"", 0, "--max-side"}, "must be >= 0", value_text(max_side_px));
  }
};

struct SegmentationOverlay {
  Status status = Status::ok;  ///< empty_input when the segmentation has no lane
  cv::Mat image;               ///< BGR, the orthophoto (downscaled by `scale`) with the lanes
  double scale = 1;            ///< output px per orthophoto px
  std::size_t drawn = 0;       ///< lanes with at least one corner on the image
  std::size_t outside = 0;     ///< lanes entirely outside the image (not visible; check the segmentation's pixel frame)
};

/// A distinct colour (BGR) for a section name, stable across runs.
[[nodiscard]] inline cv::Scalar section_color(const std::string& section) {
  static const std::array<cv::Scalar, 10> palette = {
      cv::Scalar(180, 119, 31),  cv::Scalar(40, 39, 214), cv::Scalar(14, 127, 255),  cv::Scalar(44, 160, 44),
      cv::Scalar(189, 103, 148), cv::Scalar(75, 86, 140), cv::Scalar(194, 119, 227), cv::Scalar(34, 189, 188),
      cv::Scalar(207, 190, 23),  cv::Scalar(255, 0, 255)};  // no grey: roads are grey
  std::uint32_t h = 2166136261u;                            // FNV-1a
  for (const unsigned char c : section) h = (h ^ c) * 16777619u;
  return palette[h % palette.size()];
}

/// Draws `seg` on `ortho` (BGR or grey). @throws Error for invalid options or an empty image.
[[nodiscard]] inline SegmentationOverlay draw_segmentation(const cv::Mat& ortho, const traffic::RoadSegmentation& seg,
                                                           const SegmentationOverlayOptions& o = {}) {
  o.validate();
  if (ortho.empty()) throw make_error({"", 0, "orthophoto"}, "empty image");
  SegmentationOverlay out;
  const int long_side = std::max(ortho.cols, ortho.rows);
  out.scale = o.max_side_px > 0 && long_side > o.max_side_px ? static_cast<double>(o.max_side_px) / long_side : 1.0;
  if (out.scale < 1)
    cv::resize(ortho, out.image, cv::Size(), out.scale, out.scale, cv::INTER_AREA);
  else
    out.image = ortho.clone();
  if (out.image.channels() == 1)
    cv::cvtColor(out.image, out.image, cv::COLOR_GRAY2BGR);
  else if (out.image.channels() == 4)
    cv::cvtColor(out.image, out.image, cv::COLOR_BGRA2BGR);
  if (seg.lanes.empty()) {
    out.status = Status::empty_input;
    return out;
  }
  const cv::Rect frame(0, 0, out.image.cols, out.image.rows);
  std::vector<std::vector<cv::Point>> polys;
  for (const auto& l : seg.lanes) {
    std::vector<cv::Point> p;
    bool on = false;
    for (const auto& c : l.corners) {
      p.emplace_back(static_cast<int>(std::lround(c.x() * out.scale)),
                     static_cast<int>(std::lround(c.y() * out.scale)));
      on = on || frame.contains(p.back());
    }
    if (on)
      ++out.drawn;
    else
      ++out.outside;
    polys.push_back(std::move(p));
  }
  cv::Mat fill = out.image.clone();
  for (std::size_t i = 0; i < polys.size(); ++i)
    cv::fillPoly(fill, std::vector<std::vector<cv::Point>>{polys[i]}, section_color(seg.lanes[i].section), cv::LINE_AA);
  cv::addWeighted(fill, o.alpha, out.image, 1 - o.alpha, 0, out.image);
  for (std::size_t i = 0; i < polys.size(); ++i)
    cv::polylines(out.image, std::vector<std::vector<cv::Point>>{polys[i]}, true, section_color(seg.lanes[i].section),
                  o.line_px, cv::LINE_AA);
  if (o.labels)
    for (std::size_t i = 0; i < polys.size(); ++i) {
      cv::Point2d c(0, 0);
      for (const auto& q : polys[i]) c += cv::Point2d(q.x, q.y) / 4.0;
      // Neighbouring parallel lanes would print their labels on top of each other: stagger them
      // along the lane's long axis (-0.3, 0, +0.3 of its length).
      const cv::Point2d a1(polys[i][3] - polys[i][0]), a2(polys[i][1] - polys[i][0]);
      const cv::Point2d axis = std::hypot(a1.x, a1.y) >= std::hypot(a2.x, a2.y) ? a1 : a2;
      c += (static_cast<double>(i % 3) - 1.0) * 0.3 * axis;
      const std::string text = seg.lanes[i].section + "/" + std::to_string(seg.lanes[i].lane);
      int base = 0;
      const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, o.font_scale, 2, &base);
      const cv::Point at(static_cast<int>(c.x) - ts.width / 2, static_cast<int>(c.y) + ts.height / 2);
      cv::putText(out.image, text, at, cv::FONT_HERSHEY_SIMPLEX, o.font_scale, cv::Scalar(0, 0, 0), 5, cv::LINE_AA);
      cv::putText(out.image, text, at, cv::FONT_HERSHEY_SIMPLEX, o.font_scale, cv::Scalar(255, 255, 255), 2,
                  cv::LINE_AA);
    }
  return out;
}

}  // namespace geotrack::io
