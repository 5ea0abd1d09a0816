// SPDX-License-Identifier: MIT
/// @file The georeferencing chain (paper §3.5.2, eq. ortho_transformation): reference-frame px
/// -> orthophoto px (H_ref->ortho = H_master->ortho * H_ref->master) -> WGS84 (6-parameter affine)
/// -> local CRS (transverse Mercator). Satisfies Georeferencer.
#pragma once

#include <cmath>
#include <limits>

#include "geotrack/core/homography.hpp"
#include "geotrack/core/position_model.hpp"
#include "geotrack/geo/crs.hpp"
#include "geotrack/geo/ortho.hpp"

namespace geotrack::geo {

/// H_ref->ortho from the per-video and per-location homographies (eq. ortho_transformation).
[[nodiscard]] inline Homography ortho_from_ref(const Homography& ortho_from_master, const Homography& master_from_ref) {
  return compose(ortho_from_master, master_from_ref);
}

class Chain {
 public:
  Chain(const Homography& ortho_from_ref, const OrthoAffine& affine, TransverseMercatorCrs crs = epsg5186())
      : h_(ortho_from_ref), affine_(affine), crs_(std::move(crs)) {}
  [[nodiscard]] const Homography& ortho_from_ref() const noexcept { return h_; }
  [[nodiscard]] const OrthoAffine& affine() const noexcept { return affine_; }
  [[nodiscard]] const TransverseMercatorCrs& crs() const noexcept { return crs_; }

  /// Reference px -> orthophoto px the way cv::perspectiveTransform computes it (multiply by
  /// 1 / w); NaN when |w| <= DBL_EPSILON.
  [[nodiscard]] Vec2 to_ortho(const Vec2& p) const noexcept {
    const double x = p.x(), y = p.y();
    double w = x * h_(2, 0) + y * h_(2, 1) + h_(2, 2);
    if (!(std::abs(w) > std::numeric_limits<double>::epsilon())) return {std::nan(""), std::nan("")};
    w = 1.0 / w;
    return {(x * h_(0, 0) + y * h_(0, 1) + h_(0, 2)) * w, (x * h_(1, 0) + y * h_(1, 1) + h_(1, 2)) * w};
  }
  [[nodiscard]] GeoPoint georeference(const Vec2& ref_px) const {
    GeoPoint g;
    g.ortho = to_ortho(ref_px);
    const Vec2 ll = affine_.lat_lon(g.ortho);
    g.lat_deg = ll.x(), g.lon_deg = ll.y();
    if (!g.ortho.allFinite()) {
      g.ok = false;
      g.local = {std::nan(""), std::nan("")};
      return g;
    }
    g.local = crs_.forward(g.lat_deg, g.lon_deg);
    return g;
  }

 private:
  Homography h_;
  OrthoAffine affine_;
  TransverseMercatorCrs crs_;
};

}  // namespace geotrack::geo
