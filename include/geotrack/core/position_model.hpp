// SPDX-License-Identifier: MIT
/// @file The position model shared by the georeferencing (geo/, which builds it) and the traffic
/// stage (which consumes it): a georeferenced point, the Georeferencer concept and a tier's
/// linearised error model (docs/uncertainty.md). Eigen only.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <concepts>
#include <limits>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack {

/// One reference-frame point georeferenced: orthophoto px, WGS84 degrees, local CRS metres.
struct GeoPoint {
  Vec2 ortho{0, 0};
  double lat_deg = 0, lon_deg = 0;
  Vec2 local{0, 0};  ///< easting, northing (m)
  bool ok = true;    ///< false when the homography maps the point to infinity (all NaN then)
};

/// Maps reference-frame pixels to the three coordinate systems (implemented by geo::Chain, which
/// keeps the traffic stage free of GeographicLib).
template <class T>
concept Georeferencer = requires(const T& g, const Vec2& ref_px) {
  { g.georeference(ref_px) } -> std::same_as<GeoPoint>;
};

/// The linearised error model of a georeferencing tier. The local position of reference-frame
/// pixel p is `local = A m(H p)` (m = division by the third coordinate) plus a parameter-free
/// error of covariance `c0`; the tier's uncertain parameters enter through `dh`: H(theta) = H +
/// sum_i theta_i dh[i] with independent theta_i ~ N(0, 1) (the parameters whitened, so `dh[i]`
/// is the change of H for one standard deviation of the i-th component).
struct PositionModel {
  Homography h = Homography::Identity();            ///< model output (ortho px or local m) from reference px
  Eigen::Matrix2d a = Eigen::Matrix2d::Identity();  ///< local metres per model-output unit (linear part)
  std::vector<Homography> dh;                       ///< change of H per unit-variance parameter
  Eigen::Matrix2d c0 = Eigen::Matrix2d::Zero();     ///< parameter-free covariance of the local position (m^2)

  /// d local / d reference px at p (m/px). NaN when p maps to infinity.
  [[nodiscard]] Eigen::Matrix2d jacobian(const Vec2& p) const { return a * jacobian_of(h, p); }
  /// Whether p maps to a finite point (H p off the line at infinity).
  [[nodiscard]] bool maps_finite(const Vec2& p) const {
    return std::abs((h * Eigen::Vector3d(p.x(), p.y(), 1.0)).z()) > 1e-12;
  }
  /// d local / d theta at p (m per unit-sd parameter; 2 x dh.size()): the first-order change of
  /// the local position of p for each parameter, so that a draw theta moves it by G theta.
  /// NaN when p maps to infinity.
  [[nodiscard]] Eigen::Matrix2Xd gradients(const Vec2& p) const {
    Eigen::Matrix2Xd g(2, static_cast<Eigen::Index>(dh.size()));
    if (!maps_finite(p)) return g.setConstant(std::numeric_limits<double>::quiet_NaN());
    const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1.0);
    const Eigen::Vector2d m = q.head<2>() / q.z();
    for (std::size_t i = 0; i < dh.size(); ++i) {
      const Eigen::Vector3d dq = dh[i] * Eigen::Vector3d(p.x(), p.y(), 1.0);
      g.col(static_cast<Eigen::Index>(i)) = a * ((dq.head<2>() - m * dq.z()) / q.z());
    }
    return g;
  }
  /// Covariance of the local position of p from the tier's parameters and c0 (m^2).
  [[nodiscard]] Eigen::Matrix2d covariance(const Vec2& p) const {
    if (!maps_finite(p)) return Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN());
    const Eigen::Matrix2Xd g = gradients(p);
    return c0 + g * g.transpose();
  }
  /// Relative standard deviation of the local scale sqrt|det J| at p (0.01 = 1 %): what a
  /// systematic scale error does to every speed and dimension measured near p.
  [[nodiscard]] double scale_sigma(const Vec2& p) const {
    const double s0 = std::log(std::abs(jacobian_of(h, p).determinant()));
    double v = 0;
    constexpr double eps = 1e-4;
    for (const Homography& d : dh) {
      const double s1 = std::log(std::abs(jacobian_of(h + eps * d, p).determinant()));
      const double g = 0.5 * (s1 - s0) / eps;
      v += g * g;
    }
    return std::sqrt(v);
  }
  /// Jacobian of p -> m(H p) (2 x 2).
  [[nodiscard]] static Eigen::Matrix2d jacobian_of(const Homography& hh, const Vec2& p) {
    const Eigen::Vector3d q = hh * Eigen::Vector3d(p.x(), p.y(), 1.0);
    if (!(std::abs(q.z()) > 1e-12)) return Eigen::Matrix2d::Constant(std::numeric_limits<double>::quiet_NaN());
    const Eigen::Vector2d m = q.head<2>() / q.z();
    Eigen::Matrix2d j;
    for (int c = 0; c < 2; ++c) {
      j(0, c) = (hh(0, c) - m.x() * hh(2, c)) / q.z();
      j(1, c) = (hh(1, c) - m.y() * hh(2, c)) / q.z();
    }
    return j;
  }
};

/// The names under traffic::, where they lived before core/.
namespace traffic {
using geotrack::GeoPoint;
using geotrack::Georeferencer;
using geotrack::PositionModel;
}  // namespace traffic

}  // namespace geotrack
