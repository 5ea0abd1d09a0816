// SPDX-License-Identifier: MIT
/// @file The synthetic georeferencing of a flight: an orthophoto affine (`lng0 lat0 dlng dlat
/// skew_x skew_y`, geo-trax's text form) placing the scene near Songdo,
/// and the WGS84 -> EPSG:5186 projection for the true Local_X / Local_Y.
/// SYNTHETIC: the location is plausible, not surveyed; every output says so.
#pragma once

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/TransverseMercator.hpp>

#include <cmath>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::sim {

/// The 6-parameter orthophoto affine: lon = lng0 + dlng x + skew_x y, lat = lat0 + dlat y + skew_y x.
struct OrthoAffine {
  double lng0 = 0, lat0 = 0, dlng = 0, dlat = 0, skew_x = 0, skew_y = 0;
  [[nodiscard]] Vec2 lonlat(const Vec2& px) const noexcept {
    return {lng0 + dlng * px.x() + skew_x * px.y(), lat0 + dlat * px.y() + skew_y * px.x()};
  }
  /// Inverse of `lonlat` (2 x 2 solve).
  [[nodiscard]] Vec2 pixel(const Vec2& lonlat_deg) const noexcept {
    const double a = dlng, b = skew_x, c = skew_y, d = dlat;
    const double u = lonlat_deg.x() - lng0, v = lonlat_deg.y() - lat0, det = a * d - b * c;
    return {(d * u - b * v) / det, (a * v - c * u) / det};
  }
};

/// EPSG:5186 (Korea 2000 / Central Belt 2010): TM on GRS80, origin 38 N 127 E, k0 = 1,
/// false easting 200 000 m, false northing 600 000 m.
class LocalProjection {
 public:
  LocalProjection() : tm_(GeographicLib::Constants::WGS84_a(), 1 / 298.257222101, 1.0) {
    double x, y;
    tm_.Forward(kLon0, kLat0, kLon0, x, y);
    y0_ = y;
  }
  /// (easting, northing) in metres of (lon, lat) in degrees.
  [[nodiscard]] Vec2 forward(const Vec2& lonlat_deg) const {
    double x, y;
    tm_.Forward(kLon0, lonlat_deg.y(), lonlat_deg.x(), x, y);
    return {x + 200000.0, y - y0_ + 600000.0};
  }
  /// (lon, lat) in degrees of (easting, northing) in metres.
  [[nodiscard]] Vec2 inverse(const Vec2& en) const {
    double lat, lon;
    tm_.Reverse(kLon0, en.x() - 200000.0, en.y() - 600000.0 + y0_, lat, lon);
    return {lon, lat};
  }
  /// Point scale factor k at (lon, lat).
  [[nodiscard]] double scale(const Vec2& lonlat_deg) const {
    double x, y, gamma, k;
    tm_.Forward(kLon0, lonlat_deg.y(), lonlat_deg.x(), x, y, gamma, k);
    return k;
  }

 private:
  static constexpr double kLat0 = 38.0, kLon0 = 127.0;
  GeographicLib::TransverseMercator tm_;
  double y0_ = 0;
};

/// Where the synthetic scene is placed.
struct GeoOptions {
  double centre_lat_deg = 37.3900;   ///< latitude of the scene centre (degrees), default 37.39 (Songdo)
  double centre_lon_deg = 126.6400;  ///< longitude of the scene centre (degrees), default 126.64
};

/// An axis-aligned orthophoto affine with `gsd_m_per_px` local-grid metres per pixel at the scene
/// centre (dlat < 0: image y points south), including the TM point scale there.
[[nodiscard]] inline OrthoAffine synthetic_affine(const GeoOptions& g, double scene_w, double scene_h,
                                                  double gsd_m_per_px) {
  if (!(gsd_m_per_px > 0)) throw make_error({"", 0, "gsd_m_per_px"}, "must be positive", value_text(gsd_m_per_px));
  const double a = GeographicLib::Constants::WGS84_a(), f = 1 / 298.257222101, e2 = f * (2 - f);
  const double phi = g.centre_lat_deg * M_PI / 180, sp = std::sin(phi);
  const double w = std::sqrt(1 - e2 * sp * sp);
  const double n_radius = a / w, m_radius = a * (1 - e2) / (w * w * w);
  const LocalProjection proj;
  const double k = proj.scale({g.centre_lon_deg, g.centre_lat_deg});
  OrthoAffine o;
  o.dlng = gsd_m_per_px / (k * n_radius * std::cos(phi)) * 180 / M_PI;
  o.dlat = -gsd_m_per_px / (k * m_radius) * 180 / M_PI;
  o.lng0 = g.centre_lon_deg - o.dlng * scene_w / 2;
  o.lat0 = g.centre_lat_deg - o.dlat * scene_h / 2;
  return o;
}

}  // namespace geotrack::sim
