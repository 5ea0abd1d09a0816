// SPDX-License-Identifier: MIT
/// @file A local east/north metre frame around a WGS84 origin (equirectangular on the WGS84
/// ellipsoid's local radii), accurate to < 1 cm over the few hundred metres of a hover check; the
/// georeferencing chain proper uses GeographicLib (geo/).
#pragma once

#include <cmath>

#include "geotrack/core/types.hpp"

namespace geotrack::wrangling {

class LocalFrame {
 public:
  LocalFrame(double lat0_deg, double lon0_deg) : lat0_(lat0_deg), lon0_(lon0_deg) {
    constexpr double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
    const double phi = lat0_deg * kDeg, s = std::sin(phi);
    const double w = std::sqrt(1 - e2 * s * s);
    north_m_per_deg_ = a * (1 - e2) / (w * w * w) * kDeg;  // meridional radius
    east_m_per_deg_ = a / w * std::cos(phi) * kDeg;        // prime-vertical radius x cos(lat)
  }
  /// (east, north) in metres of a WGS84 position.
  [[nodiscard]] Vec2 to_local(double lat_deg, double lon_deg) const {
    return {(lon_deg - lon0_) * east_m_per_deg_, (lat_deg - lat0_) * north_m_per_deg_};
  }
  [[nodiscard]] double lat0() const noexcept { return lat0_; }
  [[nodiscard]] double lon0() const noexcept { return lon0_; }

 private:
  static constexpr double kDeg = 3.14159265358979323846 / 180.0;
  double lat0_, lon0_, north_m_per_deg_ = 0, east_m_per_deg_ = 0;
};

}  // namespace geotrack::wrangling
