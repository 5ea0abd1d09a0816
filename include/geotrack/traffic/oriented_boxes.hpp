// SPDX-License-Identifier: MIT
/// @file Oriented boxes of the tracked vehicles (geo-trax 1.1's rendering modes 3 and 4): per
/// vehicle and frame the heading of the stabilised trajectory (the exports' heading,
/// traffic/heading.hpp, computed on the stabilised centres in px/frame), a rectangle of the
/// estimated length and width (the track file's pixel dimensions) centred on the stabilised
/// box and turned to the heading, its corners projected to the original frame by the inverse
/// stabilisation homography, and clipping of a box that leaves the frame to what is visible.
/// Image axes: x right, y down; the heading is atan2(dy, dx) of the direction of travel (rad).
/// docs/oriented_boxes.md.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/smoothing.hpp"

namespace geotrack::traffic {

/// A rectangle turned by `heading_rad` (image axes) about its centre; px.
struct OrientedBox {
  double cx = 0, cy = 0;   ///< centre (px)
  double length = 0;       ///< extent along the heading (px)
  double width = 0;        ///< extent across it (px)
  double heading_rad = 0;  ///< direction of travel, atan2(dy, dx) in image axes (rad)
  /// Corners: front-left, front-right, rear-right, rear-left (px).
  [[nodiscard]] std::array<Vec2, 4> corners() const noexcept {
    const Vec2 u(std::cos(heading_rad), std::sin(heading_rad)), v(-u.y(), u.x());
    const Vec2 c(cx, cy);
    const double l = length / 2, w = width / 2;
    return {c + l * u - w * v, c + l * u + w * v, c - l * u + w * v, c - l * u - w * v};
  }
};

/// Options of the oriented boxes; defaults are geo-trax 1.1's visualization keys.
struct OrientedBoxOptions {
  double heading_smoothing =
      15;  ///< Gaussian sigma of the velocity smoothing (frames), > 0 (visualization.heading_smoothing)
  double heading_min_speed =
      0.5;  ///< below this smoothed speed (px/frame) the heading is held, >= 0 (heading_min_speed)
};
inline void validate(const OrientedBoxOptions& o) {
  if (!(o.heading_smoothing > 0) || !std::isfinite(o.heading_smoothing))
    throw make_error({"", 0, "heading_smoothing"}, "must be > 0", value_text(o.heading_smoothing));
  if (!(o.heading_min_speed >= 0) || !std::isfinite(o.heading_min_speed))
    throw make_error({"", 0, "heading_min_speed"}, "must be >= 0", value_text(o.heading_min_speed));
}

/// Per row of a track table (same order): the heading and the oriented box in the stabilised
/// (reference) frame. A vehicle that never moves faster than heading_min_speed has no heading:
/// its rows get NaN headings and boxes aligned with the image axes (length along the longer
/// side of the stabilised box).
struct OrientedBoxes {
  std::vector<double> heading_rad;      ///< image axes (rad), NaN when unknown
  std::vector<OrientedBox> stabilized;  ///< in the reference frame
  std::size_t vehicles = 0, never_moved = 0;
  Status status = Status::ok;  ///< empty_input for an empty table
};

/// Headings and oriented boxes of every row. Length and width: the track's pixel dimensions
/// (length_px, width_px of the extraction's dimension estimate) when finite and positive,
/// otherwise the longer and shorter side of the stabilised box.
/// @throws Error for invalid options. O(n log n); single-threaded.
[[nodiscard]] inline OrientedBoxes oriented_boxes(const TrackTable& t, const OrientedBoxOptions& o = {}) {
  validate(o);
  OrientedBoxes out;
  const std::size_t n = t.size();
  if (n == 0) {
    out.status = Status::empty_input;
    return out;
  }
  // The exports' heading on the stabilised centres: local_x = x, local_y = -y (a y-up frame, so
  // the math angle is counter-clockwise), fps 1 (velocities in px/frame).
  DatasetTable d;
  d.vehicle_id = t.id, d.frame = t.frame, d.local_x = t.cx_s;
  d.local_y.resize(n);
  for (std::size_t i = 0; i < n; ++i) d.local_y[i] = -t.cy_s[i];
  d.interpolated.assign(t.interpolated.begin(), t.interpolated.end());
  const smoothing::Gaussian smoother({.sigma = o.heading_smoothing});
  const DatasetMotion m =
      dataset_motion(d, {.fps = 1.0, .min_rows = 3, .standstill_mps = o.heading_min_speed}, smoother);
  out.vehicles = m.vehicles, out.never_moved = m.never_moved;
  out.heading_rad.resize(n), out.stabilized.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double h =
        std::isfinite(m.heading_deg[i]) ? -m.heading_deg[i] * (M_PI / 180.0) : std::numeric_limits<double>::quiet_NaN();
    out.heading_rad[i] = h;
    const double ws = t.w_s[i], hs = t.h_s[i];
    double len = t.length_px[i], wid = t.width_px[i];
    if (!(std::isfinite(len) && len > 0 && std::isfinite(wid) && wid > 0))
      len = std::max(ws, hs), wid = std::min(ws, hs);
    double ang = h;
    if (!std::isfinite(ang)) ang = ws >= hs ? 0.0 : M_PI / 2;  // no heading: axis-aligned
    out.stabilized[i] = {t.cx_s[i], t.cy_s[i], len, wid, ang};
  }
  return out;
}

/// The corners of an oriented box of the reference frame in frame k: mapped by
/// cur_from_ref = inverse(ref_from_cur). Degenerate when the homography is singular or a corner
/// maps to infinity.
[[nodiscard]] inline MappedCorners to_original_frame(const OrientedBox& b, const Homography& ref_from_cur) {
  const InvertedHomography inv = invert(ref_from_cur);
  if (!inv) return {Status::degenerate, {}};
  MappedCorners out;
  const auto cs = b.corners();
  for (std::size_t i = 0; i < 4; ++i) {
    const MappedPoint p = apply(inv.matrix, cs[i]);
    if (!p) return {Status::degenerate, {}};
    out.corners[i] = p.point;
  }
  return out;
}

/// Clips a polygon by a convex polygon (Sutherland-Hodgman; both in either winding). The result
/// is empty when they do not overlap.
[[nodiscard]] inline std::vector<Vec2> clip_convex(std::span<const Vec2> poly, std::span<const Vec2> window) {
  std::vector<Vec2> out(poly.begin(), poly.end()), in;
  if (window.size() < 3) return {};
  double area2 = 0;  // orientation of the window
  for (std::size_t i = 0; i < window.size(); ++i) {
    const Vec2& a = window[i];
    const Vec2& b = window[(i + 1) % window.size()];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  const double sign = area2 >= 0 ? 1.0 : -1.0;
  for (std::size_t e = 0; e < window.size() && !out.empty(); ++e) {
    const Vec2& a = window[e];
    const Vec2& b = window[(e + 1) % window.size()];
    const auto side = [&](const Vec2& p) {
      return sign * ((b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x()));
    };
    in.swap(out);
    out.clear();
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Vec2& p = in[i];
      const Vec2& q = in[(i + 1) % in.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
  }
  return out;
}

/// The visible part of an oriented box in the original frame: a vehicle whose detection box
/// touches a frame edge (within `edge_margin_px`) is partly outside the picture, and its
/// rectangle (from the full-length dimension estimate) is cut to the detection box grown by the
/// margin; every box is cut to the frame [0, W - 1] x [0, H - 1]. (geo-trax's edge_clip_margin.)
[[nodiscard]] inline std::vector<Vec2> visible_part(const std::array<Vec2, 4>& quad, const Box& detection,
                                                    double frame_w, double frame_h, double edge_margin_px = 3) {
  const std::array<Vec2, 4> frame{Vec2(0, 0), Vec2(frame_w - 1, 0), Vec2(frame_w - 1, frame_h - 1),
                                  Vec2(0, frame_h - 1)};
  std::vector<Vec2> p = clip_convex(quad, frame);
  const BoxXyxy b = detection.xyxy();
  const double m = edge_margin_px;
  const bool touches = b.x1 <= m || b.y1 <= m || b.x2 >= frame_w - 1 - m || b.y2 >= frame_h - 1 - m;
  if (touches && detection.is_valid()) {
    const std::array<Vec2, 4> det{Vec2(b.x1 - m, b.y1 - m), Vec2(b.x2 + m, b.y1 - m), Vec2(b.x2 + m, b.y2 + m),
                                  Vec2(b.x1 - m, b.y2 + m)};
    p = clip_convex(p, det);
  }
  return p;
}

}  // namespace geotrack::traffic
