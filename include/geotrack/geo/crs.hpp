// SPDX-License-Identifier: MIT
/// @file Local projected coordinate systems as transverse Mercator definitions evaluated with
/// GeographicLib (paper §3.5.2): EPSG:5186 (Korea 2000 / Central Belt 2010) built in, its
/// sibling belts, any UTM zone (EPSG:326zz / 327zz), or a user-given ellipsoid, origin, scale and
/// false easting/northing, so users outside Korea are served.
#pragma once

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/TransverseMercator.hpp>

#include <cctype>
#include <cmath>
#include <memory>
#include <string>
#include <string_view>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::geo {

/// A transverse Mercator projection. Forward maps (lat, lon) in degrees to (easting, northing) in
/// metres: E = FE + x, N = FN + y - y(lat0), (x, y) from GeographicLib's 6th-order Krueger series
/// (accurate to 5 nm within 3900 km of the central meridian).
class TransverseMercatorCrs {
 public:
  struct Options {
    double a_m = GeographicLib::Constants::WGS84_a();  ///< ellipsoid semi-major axis (m)
    double f = 1 / 298.257222101;                      ///< flattening (GRS80 default)
    double lat0_deg = 38;                              ///< latitude of origin (deg)
    double lon0_deg = 127;                             ///< central meridian (deg)
    double k0 = 1;                                     ///< scale on the central meridian, > 0
    double false_easting_m = 200000;                   ///< (m)
    double false_northing_m = 600000;                  ///< (m)
    std::string name = "EPSG:5186";                    ///< label for messages and docs
  };
  static void validate(const Options& o) {
    if (!(o.a_m > 0)) throw make_error({"", 0, "a"}, "semi-major axis must be > 0", value_text(o.a_m));
    if (!(o.f >= 0 && o.f < 1)) throw make_error({"", 0, "f"}, "flattening must be in [0, 1)", value_text(o.f));
    if (!(o.k0 > 0)) throw make_error({"", 0, "k0"}, "scale must be > 0", value_text(o.k0));
    if (!(std::abs(o.lat0_deg) <= 90))
      throw make_error({"", 0, "lat0"}, "must be in [-90, 90]", value_text(o.lat0_deg));
    if (!std::isfinite(o.a_m) || !std::isfinite(o.k0) || !std::isfinite(o.lon0_deg) ||
        !std::isfinite(o.false_easting_m) || !std::isfinite(o.false_northing_m))
      throw make_error({"", 0, "crs"}, "the axis, scale, central meridian and false easting/northing must be finite",
                       o.name);
  }
  TransverseMercatorCrs() : TransverseMercatorCrs(Options{}) {}
  explicit TransverseMercatorCrs(Options o) : opt_(std::move(o)) {
    validate(opt_);
    tm_ = std::make_shared<GeographicLib::TransverseMercator>(opt_.a_m, opt_.f, opt_.k0);
    double x = 0;
    tm_->Forward(opt_.lon0_deg, opt_.lat0_deg, opt_.lon0_deg, x, y0_);
    // Krueger series constants (Karney 2011, eq. 35, to n^6), as GeographicLib's order 6.
    const double n = opt_.f / (2 - opt_.f), n2 = n * n;
    e_ = std::sqrt(opt_.f * (2 - opt_.f));
    b1_ = opt_.k0 * opt_.a_m / (1 + n) * (1 + n2 * (1.0 / 4 + n2 * (1.0 / 64 + n2 / 256)));
    alp_[1] =
        n * (1.0 / 2 + n * (-2.0 / 3 + n * (5.0 / 16 + n * (41.0 / 180 + n * (-127.0 / 288 + n * 7891.0 / 37800)))));
    alp_[2] = n2 * (13.0 / 48 + n * (-3.0 / 5 + n * (557.0 / 1440 + n * (281.0 / 630 + n * -1983433.0 / 1935360))));
    alp_[3] = n2 * n * (61.0 / 240 + n * (-103.0 / 140 + n * (15061.0 / 26880 + n * 167603.0 / 181440)));
    alp_[4] = n2 * n2 * (49561.0 / 161280 + n * (-179.0 / 168 + n * 6601661.0 / 7257600));
    alp_[5] = n2 * n2 * n * (34729.0 / 80640 + n * -3418889.0 / 1995840);
    alp_[6] = n2 * n2 * n2 * (212378941.0 / 319334400);
  }
  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  /// (lat, lon) degrees -> (easting, northing) metres. Evaluates the same 6th-order Krueger
  /// series as GeographicLib (Karney 2011, eqs. 7-11 and 35) in real arithmetic without the
  /// convergence and scale outputs, about 3x faster; it agrees with `forward_geographiclib` to
  /// 1e-8 m (tests/geo/crs_test.cpp). Far from the central meridian (> 30 deg) or near the poles
  /// (> 89 deg) it calls GeographicLib.
  [[nodiscard]] Vec2 forward(double lat_deg, double lon_deg) const {
    double lam_deg = lon_deg - opt_.lon0_deg;
    lam_deg -= 360.0 * std::floor((lam_deg + 180.0) / 360.0);
    if (!(std::abs(lam_deg) <= 30.0 && std::abs(lat_deg) <= 89.0)) return forward_geographiclib(lat_deg, lon_deg);
    constexpr double deg = 0.017453292519943295;
    const double lam = lam_deg * deg, phi = lat_deg * deg;
    const double tau = std::tan(phi), tau1 = std::hypot(1.0, tau);
    const double sig = std::sinh(e_ * std::atanh(e_ * tau / tau1));
    const double taup = std::hypot(1.0, sig) * tau - sig * tau1;
    const double cl = std::cos(lam), sl = std::sin(lam);
    const double xip = std::atan2(taup, cl), etap = std::asinh(sl / std::hypot(taup, cl));
    const double s2 = std::sin(2 * xip), c2 = std::cos(2 * xip);
    const double ex = std::exp(2 * etap), sh2 = 0.5 * (ex - 1 / ex), ch2 = 0.5 * (ex + 1 / ex);
    // Clenshaw on zeta' = xi' + i eta': sum alp_j sin(2 j zeta'), a = 2 cos(2 zeta').
    const double ar = 2 * c2 * ch2, ai = -2 * s2 * sh2;
    double y0r = 0, y0i = 0, y1r = 0, y1i = 0;
    for (int j = 6; j >= 1; --j) {
      const double tr = ar * y0r - ai * y0i - y1r + alp_[j], ti = ar * y0i + ai * y0r - y1i;
      y1r = y0r, y1i = y0i, y0r = tr, y0i = ti;
    }
    const double sr = s2 * ch2, si = c2 * sh2;  // sin(2 zeta')
    const double xi = xip + (sr * y0r - si * y0i), eta = etap + (sr * y0i + si * y0r);
    return {opt_.false_easting_m + b1_ * eta, opt_.false_northing_m + (b1_ * xi - y0_)};
  }
  /// forward() computed by GeographicLib::TransverseMercator::Forward.
  [[nodiscard]] Vec2 forward_geographiclib(double lat_deg, double lon_deg) const {
    double x = 0, y = 0;
    tm_->Forward(opt_.lon0_deg, lat_deg, lon_deg, x, y);
    return {opt_.false_easting_m + x, opt_.false_northing_m + (y - y0_)};
  }
  /// (easting, northing) metres -> (lat, lon) degrees.
  [[nodiscard]] Vec2 inverse(const Vec2& en) const {
    double lat = 0, lon = 0;
    tm_->Reverse(opt_.lon0_deg, en.x() - opt_.false_easting_m, en.y() - opt_.false_northing_m + y0_, lat, lon);
    return {lat, lon};
  }

 private:
  Options opt_;
  std::shared_ptr<const GeographicLib::TransverseMercator> tm_;
  double y0_ = 0;
  double e_ = 0, b1_ = 0;
  double alp_[7] = {};
};

/// GRS80 flattening (EPSG:7019).
inline constexpr double kGrs80InverseFlattening = 298.257222101;

/// Korea 2000 / Central Belt 2010 (EPSG:5186): GRS80, 38 N, 127 E, k 1, FE 200 000, FN 600 000.
[[nodiscard]] inline TransverseMercatorCrs epsg5186() {
  return TransverseMercatorCrs(TransverseMercatorCrs::Options{});
}

/// A UTM zone on WGS84 (EPSG:326zz north, 327zz south). @throws Error for a zone outside 1..60.
[[nodiscard]] inline TransverseMercatorCrs utm(int zone, bool north) {
  if (zone < 1 || zone > 60) throw make_error({"", 0, "zone"}, "UTM zone must be in 1..60", value_text(zone));
  return TransverseMercatorCrs({.a_m = GeographicLib::Constants::WGS84_a(),
                                .f = GeographicLib::Constants::WGS84_f(),
                                .lat0_deg = 0,
                                .lon0_deg = 6.0 * zone - 183.0,
                                .k0 = 0.9996,
                                .false_easting_m = 500000,
                                .false_northing_m = north ? 0.0 : 10000000.0,
                                .name = "EPSG:" + std::to_string((north ? 32600 : 32700) + zone)});
}

/// A CRS by name: `epsg:5185` .. `epsg:5188` (Korea 2000 belts 2010), `epsg:326zz` / `epsg:327zz`
/// (UTM), or `tmerc:<a>,<inv_f>,<lat0>,<lon0>,<k0>,<FE>,<FN>` (inv_f 0 = sphere). Case-insensitive.
/// @throws Error naming the value for anything else.
[[nodiscard]] inline TransverseMercatorCrs crs_from_name(std::string_view name) {
  std::string s(name);
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s.rfind("epsg:", 0) == 0) {
    int code = 0;
    try {
      code = std::stoi(s.substr(5));
    } catch (...) {
      throw make_error({"", 0, "target_crs"}, "not an EPSG code", name);
    }
    if (code >= 5185 && code <= 5188) {
      const double lon0[] = {125, 127, 129, 131};
      return TransverseMercatorCrs({.lon0_deg = lon0[code - 5185], .name = "EPSG:" + std::to_string(code)});
    }
    if (code >= 32601 && code <= 32660) return utm(code - 32600, true);
    if (code >= 32701 && code <= 32760) return utm(code - 32700, false);
    throw make_error({"", 0, "target_crs"}, "unsupported EPSG code (5185-5188, 32601-32660, 32701-32760, or tmerc:...)",
                     name);
  }
  if (s.rfind("tmerc:", 0) == 0) {
    double v[7];
    std::size_t pos = 6;
    for (int i = 0; i < 7; ++i) {
      const std::size_t comma = s.find(',', pos);
      const std::string part = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
      try {
        std::size_t used = 0;
        v[i] = std::stod(part, &used);
        if (used != part.size()) throw std::invalid_argument(part);
      } catch (...) {
        throw make_error({"", 0, "target_crs"}, "tmerc needs 7 numbers a,inv_f,lat0,lon0,k0,FE,FN", name);
      }
      if (i < 6 && comma == std::string::npos)
        throw make_error({"", 0, "target_crs"}, "tmerc needs 7 numbers a,inv_f,lat0,lon0,k0,FE,FN", name);
      pos = comma + 1;
    }
    return TransverseMercatorCrs({.a_m = v[0],
                                  .f = v[1] == 0 ? 0.0 : 1 / v[1],
                                  .lat0_deg = v[2],
                                  .lon0_deg = v[3],
                                  .k0 = v[4],
                                  .false_easting_m = v[5],
                                  .false_northing_m = v[6],
                                  .name = std::string(name)});
  }
  throw make_error({"", 0, "target_crs"}, "unknown CRS (epsg:NNNN or tmerc:...)", name);
}

}  // namespace geotrack::geo
