// SPDX-License-Identifier: MIT
/// @file Small planar polygon helpers for exact IoU: shoelace area and Sutherland-Hodgman clipping
/// of a polygon by a convex polygon.
#pragma once

#include <cmath>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack::metrics::detail {

using Polygon = std::vector<Vec2>;

/// Signed area (shoelace): positive for counter-clockwise vertices in a y-up frame.
[[nodiscard]] inline double signed_area(const Polygon& p) noexcept {
  double a = 0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % n];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return a / 2;
}
[[nodiscard]] inline double area(const Polygon& p) noexcept { return std::abs(signed_area(p)); }

/// Intersection of `subject` (any simple polygon) with the convex polygon `clip` (either
/// orientation) by Sutherland-Hodgman. The result may contain zero-length edges; its area is exact.
[[nodiscard]] inline Polygon clip_by_convex(Polygon subject, const Polygon& clip) {
  if (clip.size() < 3 || subject.size() < 3) return {};
  const double orient = signed_area(clip) >= 0 ? 1.0 : -1.0;
  auto side = [orient](const Vec2& a, const Vec2& b, const Vec2& p) {
    return orient * ((b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x()));
  };
  for (std::size_t e = 0, m = clip.size(); e < m && !subject.empty(); ++e) {
    const Vec2& a = clip[e];
    const Vec2& b = clip[(e + 1) % m];
    Polygon out;
    out.reserve(subject.size() + 2);
    for (std::size_t i = 0, n = subject.size(); i < n; ++i) {
      const Vec2& p = subject[i];
      const Vec2& q = subject[(i + 1) % n];
      const double sp = side(a, b, p), sq = side(a, b, q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) {
        const double t = sp / (sp - sq);
        out.push_back(p + t * (q - p));
      }
    }
    subject = std::move(out);
  }
  return subject.size() >= 3 ? subject : Polygon{};
}

/// IoU of two polygons, the second convex; 0 when the union is empty.
[[nodiscard]] inline double polygon_iou(const Polygon& a, const Polygon& convex_b) {
  const double inter = area(clip_by_convex(a, convex_b));
  const double uni = area(a) + area(convex_b) - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace geotrack::metrics::detail
