// SPDX-License-Identifier: MIT
/// @file Axis-aligned boxes in pixels (centre, size) with conversions, IoU, clipping, enlargement.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace geotrack {

/// Corner form (x1, y1) top-left, (x2, y2) bottom-right, pixels.
struct BoxXyxy {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;
};
/// Top-left form (x, y) top-left corner, (w, h) size, pixels (MOTChallenge).
struct BoxTlwh {
  double x = 0, y = 0, w = 0, h = 0;
};
/// YOLO normalised form: centre and size divided by the image width and height.
struct BoxYolo {
  double xc = 0, yc = 0, w = 0, h = 0;
};

/// An axis-aligned box: centre (cx, cy) and size (w, h) in pixels, float64.
/// No half-pixel convention: corners are cx -/+ w/2 (paper §3.4).
struct Box {
  double cx = 0;  ///< centre x (px)
  double cy = 0;  ///< centre y (px)
  double w = 0;   ///< width (px), >= 0 for a valid box
  double h = 0;   ///< height (px), >= 0 for a valid box

  [[nodiscard]] static constexpr Box from_xyxy(const BoxXyxy& b) noexcept {
    return {(b.x1 + b.x2) / 2, (b.y1 + b.y2) / 2, b.x2 - b.x1, b.y2 - b.y1};
  }
  [[nodiscard]] static constexpr Box from_tlwh(const BoxTlwh& b) noexcept {
    return {b.x + b.w / 2, b.y + b.h / 2, b.w, b.h};
  }
  /// @param image_w, image_h image size in pixels.
  [[nodiscard]] static constexpr Box from_yolo(const BoxYolo& b, double image_w, double image_h) noexcept {
    return {b.xc * image_w, b.yc * image_h, b.w * image_w, b.h * image_h};
  }

  [[nodiscard]] constexpr BoxXyxy xyxy() const noexcept { return {cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2}; }
  [[nodiscard]] constexpr BoxTlwh tlwh() const noexcept { return {cx - w / 2, cy - h / 2, w, h}; }
  [[nodiscard]] constexpr BoxYolo yolo(double image_w, double image_h) const noexcept {
    return {cx / image_w, cy / image_h, w / image_w, h / image_h};
  }

  [[nodiscard]] constexpr double area() const noexcept { return (w > 0 && h > 0) ? w * h : 0.0; }
  [[nodiscard]] bool is_finite() const noexcept {
    return std::isfinite(cx) && std::isfinite(cy) && std::isfinite(w) && std::isfinite(h);
  }
  /// True for a finite box with positive width and height.
  [[nodiscard]] bool is_valid() const noexcept { return is_finite() && w > 0 && h > 0; }

  /// The box grown about its centre: size * (1 + ratio) (the exclusion-mask margin, §3.4).
  [[nodiscard]] constexpr Box enlarged(double ratio) const noexcept {
    return {cx, cy, w * (1 + ratio), h * (1 + ratio)};
  }
  /// Intersection of the box with [0, image_w] x [0, image_h] (corner form); empty -> size 0.
  [[nodiscard]] Box clipped(double image_w, double image_h) const noexcept {
    const BoxXyxy b = xyxy();
    const double x1 = std::clamp(b.x1, 0.0, image_w), x2 = std::clamp(b.x2, 0.0, image_w);
    const double y1 = std::clamp(b.y1, 0.0, image_h), y2 = std::clamp(b.y2, 0.0, image_h);
    return from_xyxy({x1, y1, std::max(x1, x2), std::max(y1, y2)});
  }

  friend constexpr bool operator==(const Box&, const Box&) = default;
};

/// Area of the intersection of two boxes (0 when disjoint or invalid).
[[nodiscard]] inline double intersection_area(const Box& a, const Box& b) noexcept {
  const BoxXyxy p = a.xyxy(), q = b.xyxy();
  const double iw = std::min(p.x2, q.x2) - std::max(p.x1, q.x1);
  const double ih = std::min(p.y2, q.y2) - std::max(p.y1, q.y1);
  return (iw > 0 && ih > 0) ? iw * ih : 0.0;
}

/// Intersection over union; 0 when the union is empty or any input is not finite.
[[nodiscard]] inline double iou(const Box& a, const Box& b) noexcept {
  if (!a.is_finite() || !b.is_finite()) return 0.0;
  const double inter = intersection_area(a, b);
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

/// The four corners TL, TR, BR, BL (the order of paper §3.4 and the reference code).
[[nodiscard]] constexpr std::array<std::array<double, 2>, 4> corners(const Box& b) noexcept {
  const BoxXyxy c = b.xyxy();
  return {{{c.x1, c.y1}, {c.x2, c.y1}, {c.x2, c.y2}, {c.x1, c.y2}}};
}

}  // namespace geotrack
