// SPDX-License-Identifier: MIT
/// @file Model scorers: MSAC (truncated quadratic loss) and MAGSAC++ (Barath, Noskova, Ivashechkin,
/// Matas, CVPR 2020: the loss and IRLS weight obtained by marginalising the residual's chi
/// density over a uniform noise scale sigma in [0, sigma_max]).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/robust/concepts.hpp"

namespace geotrack::robust {

/// MSAC: loss min(r^2, tau^2) / tau^2; weight 1 inside the threshold (LO-MSAC = least squares
/// over the inliers).
class MsacScorer {
 public:
  /// @param threshold inlier threshold tau (data units), > 0
  explicit MsacScorer(double threshold) : t2_(threshold * threshold), inv_t2_(1.0 / t2_) {
    if (!(threshold > 0)) throw make_error({"", 0, "threshold"}, "must be > 0", value_text(threshold));
  }
  [[nodiscard]] double loss(double r2) const noexcept { return std::min(r2, t2_) * inv_t2_; }
  [[nodiscard]] double weight(double r2) const noexcept { return r2 < t2_ ? 1.0 : 0.0; }
  [[nodiscard]] double squared_threshold() const noexcept { return t2_; }

 private:
  double t2_, inv_t2_;
};

namespace detail {
/// Lower incomplete gamma gamma(m/2, x) for odd m >= 1 (closed form by recursion from
/// gamma(1/2, x) = sqrt(pi) erf(sqrt(x))).
[[nodiscard]] inline double lower_gamma_half(int m, double x) {
  const double sx = std::sqrt(x), ex = std::exp(-x);
  double a = 0.5, g = std::sqrt(std::numbers::pi) * std::erf(sx);
  double xa = sx;  // x^a
  for (int k = 1; k < m; k += 2) {
    g = a * g - xa * ex;
    a += 1;
    xa *= x;
  }
  return g;
}
/// Complete gamma Gamma(m/2) for odd m >= 1.
[[nodiscard]] inline double gamma_half(int m) { return std::tgamma(0.5 * m); }
/// Lower incomplete gamma gamma(m/2, x) for even m >= 2 (closed form).
[[nodiscard]] inline double lower_gamma_int(int m, double x) {
  const int n = m / 2;  // gamma(n, x) = (n-1)! (1 - e^-x sum_{k<n} x^k / k!)
  double term = 1, sum = 1;
  for (int k = 1; k < n; ++k) {
    term *= x / k;
    sum += term;
  }
  return std::tgamma(n) * (1.0 - std::exp(-x) * sum);
}
[[nodiscard]] inline double lower_gamma(int twice_a, double x) {
  return (twice_a % 2) ? lower_gamma_half(twice_a, x) : lower_gamma_int(twice_a, x);
}
}  // namespace detail

/// MAGSAC++ scoring. With n the residual's degrees of freedom, k the 0.99 quantile of the chi
/// distribution with n DoF, sigma_max = threshold / k and x = r^2 / (2 sigma_max^2):
///   weight(r) = Gamma((n-1)/2, x) - Gamma((n-1)/2, k^2/2)                       (r < threshold)
///   loss(r)   = sigma_max^2 gamma((n+1)/2, x) + r^2/2 (Gamma((n-1)/2, x) - Gamma((n-1)/2, k^2/2))
/// (loss' = r weight, so the IRLS step of sigma-consensus++ minimises this loss), constant beyond
/// the threshold; loss and weight are normalised to [0, 1]. Both depend on r only through
/// u = r^2 / threshold^2, so they are tabulated once per DoF (4097 points, linear interpolation,
/// relative error < 1e-6). Default n = 4 as in the authors' code and OpenCV for homographies
/// (a correspondence is a point of R^4).
class MagsacScorer {
 public:
  static constexpr int kTable = 4096;
  struct Table {
    double loss[kTable + 2];
    double weight[kTable + 2];
  };

  /// @param threshold maximum threshold (data units) = k * sigma_max, > 0: the support of the
  ///        loss and of the weights
  /// @param dof residual degrees of freedom n, 2..6
  /// @param inlier_threshold threshold for counting inliers (mask, adaptive stopping); <= 0: `threshold`
  explicit MagsacScorer(double threshold, int dof = 4, double inlier_threshold = 0) : dof_(dof) {
    if (!(threshold > 0)) throw make_error({"", 0, "threshold"}, "must be > 0", value_text(threshold));
    if (dof < 2 || dof > 6) throw make_error({"", 0, "dof"}, "must be in [2, 6]", value_text(dof));
    t2_ = threshold * threshold;
    inlier_t2_ = inlier_threshold > 0 ? inlier_threshold * inlier_threshold : t2_;
    scale_ = kTable / t2_;
    table_ = &table(dof);
  }
  [[nodiscard]] double loss(double r2) const noexcept { return r2 < t2_ ? lookup(table_->loss, r2) : 1.0; }
  /// IRLS weight in [0, 1] (1 at zero residual, 0 at and beyond the threshold).
  [[nodiscard]] double weight(double r2) const noexcept { return r2 < t2_ ? lookup(table_->weight, r2) : 0.0; }
  /// Squared inlier threshold (mask and adaptive stopping).
  [[nodiscard]] double squared_threshold() const noexcept { return inlier_t2_; }
  /// Squared maximum threshold (support of loss and weights).
  [[nodiscard]] double squared_max_threshold() const noexcept { return t2_; }
  [[nodiscard]] int dof() const noexcept { return dof_; }

  /// 0.99 quantile of the chi distribution with `dof` degrees of freedom.
  [[nodiscard]] static double chi_quantile(int dof) {
    static constexpr double kChi99[] = {0, 0, 3.034854, 3.368214, 3.643721, 3.884596, 4.101616};
    return kChi99[dof];
  }
  /// Exact (untabulated) normalised loss at u = r^2 / threshold^2 in [0, 1].
  [[nodiscard]] static double exact_loss(int dof, double u) { return raw_loss(dof, u) / raw_loss(dof, 1.0); }
  /// Exact normalised weight at u = r^2 / threshold^2 in [0, 1].
  [[nodiscard]] static double exact_weight(int dof, double u) {
    const double k = chi_quantile(dof), gk = upper(dof, 0.5 * k * k);
    return (upper(dof, 0.5 * k * k * u) - gk) / (std::tgamma(0.5 * (dof - 1)) - gk);
  }

 private:
  [[nodiscard]] double lookup(const double* t, double r2) const noexcept {
    const double f = r2 * scale_;
    const auto i = static_cast<int>(f);
    const double a = f - i;
    return t[i] + a * (t[i + 1] - t[i]);
  }
  static double upper(int dof, double x) { return std::tgamma(0.5 * (dof - 1)) - detail::lower_gamma(dof - 1, x); }
  /// Unnormalised loss with sigma_max = 1 (threshold = k), at u = r^2 / threshold^2.
  static double raw_loss(int dof, double u) {
    const double k = chi_quantile(dof), r2 = u * k * k, x = 0.5 * r2;
    return detail::lower_gamma(dof + 1, x) + 0.5 * r2 * (upper(dof, x) - upper(dof, 0.5 * k * k));
  }
  static const Table& table(int dof) {
    static const auto tables = [] {
      std::vector<Table> t(7);
      for (int d = 2; d <= 6; ++d)
        for (int i = 0; i <= kTable + 1; ++i) {
          const double u = std::min(1.0, static_cast<double>(i) / kTable);
          t[d].loss[i] = exact_loss(d, u);
          t[d].weight[i] = exact_weight(d, u);
        }
      return t;
    }();
    return tables[dof];
  }
  int dof_;
  double t2_ = 0, inlier_t2_ = 0, scale_ = 0;
  const Table* table_ = nullptr;
};

}  // namespace geotrack::robust
