// SPDX-License-Identifier: MIT
/// @file The registration's own error estimate (docs/uncertainty.md): the spread of the image
/// corners mapped by a fitted homography, from its inliers' residuals through the least-squares
/// covariance of the eight homography parameters (Hartley & Zisserman, Multiple View Geometry,
/// §5.2: Sigma_h = s^2 (J^T J)^-1, then the corners' Sigma_c = J_c Sigma_h J_c^T).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <limits>
#include <span>

#include "geotrack/core/types.hpp"
#include "geotrack/robust/types.hpp"

namespace geotrack::registration {

/// Per-axis standard deviation (px) of the reference-frame positions of the current frame's four
/// corners (0, 0), (W-1, 0), (W-1, H-1), (0, H-1) mapped by `ref_from_cur`, as the root mean square
/// over the corners; the residual variance is sum |r|^2 / (2 n - 8) over the n inliers. NaN with
/// fewer than 5 inliers, a model at infinity or a singular normal matrix.
/// A deferred template (docs/architecture.md, "Compile cost"): instantiated where it is called.
/// O(n).
template <class = void>
[[nodiscard]] double corner_sigma_px(std::span<const robust::Correspondence> corr,
                                     std::span<const std::uint8_t> inlier_mask, const Homography& ref_from_cur,
                                     double width_px, double height_px) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(std::abs(ref_from_cur(2, 2)) > 1e-12)) return nan;
  const Homography h = ref_from_cur / ref_from_cur(2, 2);
  using Row = Eigen::Matrix<double, 2, 8>;
  auto jac = [&h](const Vec2& p, Eigen::Vector2d& m) -> bool {
    const double w = h(2, 0) * p.x() + h(2, 1) * p.y() + 1.0;
    if (!(std::abs(w) > 1e-12)) return false;
    m << (h(0, 0) * p.x() + h(0, 1) * p.y() + h(0, 2)) / w, (h(1, 0) * p.x() + h(1, 1) * p.y() + h(1, 2)) / w;
    return true;
  };
  Eigen::Matrix<double, 8, 8> n = Eigen::Matrix<double, 8, 8>::Zero();
  double ss = 0;
  std::size_t count = 0;
  Eigen::Vector2d m;
  auto row_of = [&](const Vec2& p, const Eigen::Vector2d& mm) {
    const double w = h(2, 0) * p.x() + h(2, 1) * p.y() + 1.0;
    Row j;
    j << p.x() / w, p.y() / w, 1 / w, 0, 0, 0, -mm.x() * p.x() / w, -mm.x() * p.y() / w,  //
        0, 0, 0, p.x() / w, p.y() / w, 1 / w, -mm.y() * p.x() / w, -mm.y() * p.y() / w;
    return j;
  };
  for (std::size_t i = 0; i < corr.size(); ++i) {
    if (i < inlier_mask.size() && !inlier_mask[i]) continue;
    if (!jac(corr[i].src, m)) continue;
    const Row j = row_of(corr[i].src, m);
    n.noalias() += j.transpose() * j;
    ss += (corr[i].dst - Vec2(m.x(), m.y())).squaredNorm();
    ++count;
  }
  if (count < 5) return nan;
  const double s2 = ss / static_cast<double>(2 * count - 8);
  // equilibrated: the parameters' scales differ by ~1e7 at 4K
  Eigen::Matrix<double, 8, 1> d;
  for (int k = 0; k < 8; ++k) {
    if (!(n(k, k) > 0)) return nan;
    d(k) = 1 / std::sqrt(n(k, k));
  }
  const Eigen::Matrix<double, 8, 8> nd = d.asDiagonal() * n * d.asDiagonal();
  const Eigen::LDLT<Eigen::Matrix<double, 8, 8>> ldlt(nd);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return nan;
  double var = 0;
  const Vec2 corners[4] = {Vec2(0, 0), Vec2(width_px - 1, 0), Vec2(width_px - 1, height_px - 1),
                           Vec2(0, height_px - 1)};
  for (const Vec2& c : corners) {
    if (!jac(c, m)) return nan;
    const Row j = row_of(c, m) * d.asDiagonal();
    const Eigen::Matrix<double, 8, 2> x = ldlt.solve(j.transpose());
    var += (j * x).trace() / 2;
  }
  const double r = std::sqrt(s2 * var / 4);
  return std::isfinite(r) ? r : nan;
}

}  // namespace geotrack::registration
