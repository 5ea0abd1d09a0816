// SPDX-License-Identifier: MIT
/// @file Road section and lane lookup (as geo-trax looks them up): quadrilaterals in
/// orthophoto pixels; a point gets the first polygon, in file order, that strictly contains it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack {

/// One lane polygon of a road section (corners tl, bl, br, tr in orthophoto px).
struct LanePolygon {
  std::string section;    ///< e.g. "1_2"
  std::int64_t lane = 0;  ///< lane number within the section
  std::array<Vec2, 4> corners{};
};

/// Strict point-in-polygon (even-odd rule; a point on an edge or corner is outside).
[[nodiscard]] inline bool strictly_contains(const std::array<Vec2, 4>& poly, const Vec2& p) noexcept {
  bool inside = false;
  for (std::size_t i = 0, j = 3; i < 4; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    const double cross = (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    if (cross == 0 && p.x() >= std::min(a.x(), b.x()) && p.x() <= std::max(a.x(), b.x()) &&
        p.y() >= std::min(a.y(), b.y()) && p.y() <= std::max(a.y(), b.y()))
      return false;  // on the boundary
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

/// The lane polygons of one orthophoto cut-out.
struct RoadSegmentation {
  std::vector<LanePolygon> lanes;
  /// Index of the first polygon strictly containing p, or -1.
  [[nodiscard]] std::int64_t find(const Vec2& p) const noexcept {
    for (std::size_t i = 0; i < lanes.size(); ++i)
      if (strictly_contains(lanes[i].corners, p)) return static_cast<std::int64_t>(i);
    return -1;
  }
};

/// The names under traffic::, where they lived before core/.
namespace traffic {
using geotrack::LanePolygon;
using geotrack::RoadSegmentation;
using geotrack::strictly_contains;
}  // namespace traffic

}  // namespace geotrack
