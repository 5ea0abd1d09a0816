// SPDX-License-Identifier: MIT
/// @file The 2x3 affine warp of the camera-motion compensation (`cur_from_prev`), shared by the
/// tracking stage and the warp files (io/mot.hpp); the least-squares affine map between two
/// coordinate pairs of a table's rows (Ortho_X/Y -> Local_X/Y, Longitude/Latitude -> Local_X/Y).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

namespace geotrack {

/// A 2x3 affine warp [R | t] mapping previous-frame pixels to current-frame pixels
/// (`cur_from_prev`), the form of the reference's camera-motion compensation.
using Affine2 = Eigen::Matrix<double, 2, 3>;

/// The identity warp.
[[nodiscard]] inline Affine2 identity_warp() noexcept {
  Affine2 a;
  a << 1, 0, 0, 0, 1, 0;
  return a;
}

/// The affine map dst = M^T (src - centre, 1) fitted by least squares, and its RMS residual.
struct AffineFit {
  Eigen::Matrix<double, 3, 2> m = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Vector2d centre{0, 0};  ///< mean of the source points (the fit is centred: well conditioned for degrees)
  double rms = 0;                ///< RMS residual (destination units)
  bool ok = false;               ///< false with fewer than 3 usable rows or a singular fit
  [[nodiscard]] Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
    return m.transpose() * Eigen::Vector3d(p.x() - centre.x(), p.y() - centre.y(), 1.0);
  }
  /// Scale of the map (destination units per source unit): sqrt |det| of the linear part.
  [[nodiscard]] double scale() const { return std::sqrt(std::abs(m.topRows<2>().determinant())); }
  /// The inverse map (ok false when this one is not invertible).
  [[nodiscard]] AffineFit inverse() const {
    AffineFit inv;
    const Eigen::Matrix2d a = m.topRows<2>().transpose();  // dst = a (src - c) + t
    const Eigen::Vector2d t = m.row(2).transpose();
    if (!ok || !(std::abs(a.determinant()) > 0)) return inv;
    const Eigen::Matrix2d ai = a.inverse();  // src = ai (dst - t) + c
    inv.centre = t;
    inv.m.topRows<2>() = ai.transpose();
    inv.m.row(2) = centre.transpose();
    inv.rms = rms / scale(), inv.ok = inv.m.allFinite();
    return inv;
  }
};

/// Fits dst = f(src) over the rows where all four columns are finite (at most 200000 rows, evenly
/// spaced).
[[nodiscard]] inline AffineFit fit_affine(const std::vector<double>& sx, const std::vector<double>& sy,
                                          const std::vector<double>& dx, const std::vector<double>& dy) {
  AffineFit fit;
  const std::size_t rows = std::min({sx.size(), sy.size(), dx.size(), dy.size()});
  const std::size_t stride = std::max<std::size_t>(1, rows / 200000);
  const auto each = [&](auto&& f) {
    for (std::size_t i = 0; i < rows; i += stride)
      if (std::isfinite(sx[i]) && std::isfinite(sy[i]) && std::isfinite(dx[i]) && std::isfinite(dy[i]))
        f(Eigen::Vector2d(sx[i], sy[i]), Eigen::Vector2d(dx[i], dy[i]));
  };
  std::size_t n = 0;
  each([&](const Eigen::Vector2d& s, const Eigen::Vector2d&) { fit.centre += s, ++n; });
  if (n < 3) return fit;
  fit.centre /= static_cast<double>(n);
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> atb = Eigen::Matrix<double, 3, 2>::Zero();
  each([&](const Eigen::Vector2d& s, const Eigen::Vector2d& d) {
    const Eigen::Vector3d a(s.x() - fit.centre.x(), s.y() - fit.centre.y(), 1.0);
    ata += a * a.transpose(), atb += a * d.transpose();
  });
  fit.m = ata.ldlt().solve(atb);
  double ss = 0;
  each([&](const Eigen::Vector2d& s, const Eigen::Vector2d& d) { ss += (fit(s) - d).squaredNorm(); });
  fit.rms = std::sqrt(ss / static_cast<double>(n));
  fit.ok = fit.m.allFinite() && std::abs(fit.m.topRows<2>().determinant()) > 0;
  return fit;
}

/// The names under tracking::, where they lived before core/.
namespace tracking {
using geotrack::Affine2;
using geotrack::identity_warp;
}  // namespace tracking

}  // namespace geotrack
