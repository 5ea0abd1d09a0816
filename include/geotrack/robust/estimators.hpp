// SPDX-License-Identifier: MIT
/// @file Estimators over point correspondences (src -> dst): homography (normalised 4-point DLT,
/// weighted DLT), affine (3 points, weighted least squares) and similarity (2 points, weighted
/// least squares); residual = squared forward transfer error in the dst image.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "geotrack/core/types.hpp"
#include "geotrack/robust/concepts.hpp"
#include "geotrack/robust/types.hpp"

namespace geotrack::robust {

namespace detail {

/// Isotropic (Hartley) normalisation: x' = s (x - c) with the mean distance to c equal to sqrt(2).
struct Normalizer {
  Vec2 c = Vec2::Zero();
  double s = 1;
  [[nodiscard]] Eigen::Matrix3d matrix() const {
    Eigen::Matrix3d t;
    t << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
    return t;
  }
  [[nodiscard]] Eigen::Matrix3d inverse() const {
    Eigen::Matrix3d t;
    t << 1 / s, 0, c.x(), 0, 1 / s, c.y(), 0, 0, 1;
    return t;
  }
};

/// Weighted normalisers of the src and dst points of `indices` (all weights 1 when empty).
template <class Get>
inline Normalizer make_normalizer(std::span<const std::size_t> indices, std::span<const double> w, Get get) {
  Normalizer n;
  double sw = 0;
  Vec2 c = Vec2::Zero();
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const double wk = w.empty() ? 1.0 : w[k];
    c += wk * get(indices[k]);
    sw += wk;
  }
  if (sw <= 0) return n;
  c /= sw;
  double d = 0;
  for (std::size_t k = 0; k < indices.size(); ++k) d += (w.empty() ? 1.0 : w[k]) * (get(indices[k]) - c).norm();
  d /= sw;
  n.c = c;
  n.s = d > 1e-300 ? std::sqrt(2.0) / d : 1.0;
  return n;
}

/// Twice the signed area of the triangle (a, b, c).
[[nodiscard]] inline double cross3(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

[[nodiscard]] inline bool all_finite(const Homography& h) { return h.allFinite(); }

/// Weighted centroids of the sources and destinations of `idx` (unit weights when `w` is empty);
/// false when the weights sum to <= 0.
inline bool weighted_centroids(std::span<const Correspondence> data, std::span<const std::size_t> idx,
                               std::span<const double> w, Vec2& cs, Vec2& cd) {
  cs = Vec2::Zero(), cd = Vec2::Zero();
  double sw = 0;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const double wk = w.empty() ? 1.0 : w[k];
    cs += wk * data[idx[k]].src;
    cd += wk * data[idx[k]].dst;
    sw += wk;
  }
  if (!(sw > 0)) return false;
  cs /= sw;
  cd /= sw;
  return true;
}

/// Squared transfer error of a model whose bottom row is (0, 0, 1) (affine, similarity).
[[nodiscard]] inline double affine_squared_residual(const Homography& h, const Correspondence& d) {
  const double u = h(0, 0) * d.src.x() + h(0, 1) * d.src.y() + h(0, 2) - d.dst.x();
  const double v = h(1, 0) * d.src.x() + h(1, 1) * d.src.y() + h(1, 2) - d.dst.y();
  return u * u + v * v;
}

}  // namespace detail

/// 8-DoF homography dst_from_src. Minimal solver: 4-point DLT with h33 = 1 (8 x 8 LU) on the
/// sample's Hartley-normalised points; weighted refit: weighted normalised DLT (smallest
/// eigenvector of the 9 x 9 normal matrix). Degenerate samples: three collinear points in either
/// image, or an orientation flip between the images (a homography of a plane seen from one side
/// keeps the sign of every triangle's orientation).
struct HomographyEstimator {
  using Model = Homography;
  using Datum = Correspondence;
  static constexpr std::size_t kMinSampleSize = 4;
  double collinear_eps = 1e-9;  ///< relative area below which three points count as collinear

  [[nodiscard]] bool is_degenerate(std::span<const Datum> data, std::span<const std::size_t> s) const {
    static constexpr int kTri[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
    double sign = 0;
    double scale_s = 0, scale_d = 0;
    for (int i = 1; i < 4; ++i) {
      scale_s += (data[s[i]].src - data[s[0]].src).squaredNorm();
      scale_d += (data[s[i]].dst - data[s[0]].dst).squaredNorm();
    }
    for (const auto& t : kTri) {
      const double a = detail::cross3(data[s[t[0]]].src, data[s[t[1]]].src, data[s[t[2]]].src);
      const double b = detail::cross3(data[s[t[0]]].dst, data[s[t[1]]].dst, data[s[t[2]]].dst);
      if (std::abs(a) <= collinear_eps * scale_s || std::abs(b) <= collinear_eps * scale_d) return true;
      const double o = (a > 0) == (b > 0) ? 1.0 : -1.0;
      if (sign == 0)
        sign = o;
      else if (o != sign)
        return true;
    }
    return false;
  }

  /// Minimal solve of the 4 sampled correspondences `s`; appends the model (if any) to `out`.
  /// (Member templates with an unused parameter are instantiated only where they are called:
  /// docs/architecture.md, "Compile cost".)
  template <class = void>
  void fit_minimal(std::span<const Datum> data, std::span<const std::size_t> s, std::vector<Model>& out) const;
  /// Weighted normalised DLT over `idx` (weights `w`, all 1 when empty); false when degenerate.
  template <class = void>
  [[nodiscard]] bool fit_weighted(std::span<const Datum> data, std::span<const std::size_t> idx,
                                  std::span<const double> w, Model& m) const;

  [[nodiscard]] double squared_residual(const Model& h, const Datum& d) const {
    const double x = d.src.x(), y = d.src.y();
    const double z = h(2, 0) * x + h(2, 1) * y + h(2, 2);
    const double u = (h(0, 0) * x + h(0, 1) * y + h(0, 2)) / z - d.dst.x();
    const double v = (h(1, 0) * x + h(1, 1) * y + h(1, 2)) / z - d.dst.y();
    const double r = u * u + v * v;
    return std::isfinite(r) ? r : 1e300;
  }
};

template <class>
void HomographyEstimator::fit_minimal(std::span<const Datum> data, std::span<const std::size_t> s,
                                      std::vector<Model>& out) const {
  const auto ns = detail::make_normalizer(s, {}, [&](std::size_t i) { return data[i].src; });
  const auto nd = detail::make_normalizer(s, {}, [&](std::size_t i) { return data[i].dst; });
  Eigen::Matrix<double, 8, 8> a;
  Eigen::Matrix<double, 8, 1> b;
  for (int k = 0; k < 4; ++k) {
    const Vec2 p = ns.s * (data[s[k]].src - ns.c);
    const Vec2 q = nd.s * (data[s[k]].dst - nd.c);
    a.row(2 * k) << p.x(), p.y(), 1, 0, 0, 0, -q.x() * p.x(), -q.x() * p.y();
    a.row(2 * k + 1) << 0, 0, 0, p.x(), p.y(), 1, -q.y() * p.x(), -q.y() * p.y();
    b(2 * k) = q.x();
    b(2 * k + 1) = q.y();
  }
  const Eigen::PartialPivLU<Eigen::Matrix<double, 8, 8>> lu(a);
  if (!(std::abs(lu.determinant()) > 1e-12)) return;
  const Eigen::Matrix<double, 8, 1> h = lu.solve(b);
  Homography hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), 1.0;
  Homography m = nd.inverse() * hn * ns.matrix();
  if (!detail::all_finite(m) || std::abs(m(2, 2)) < 1e-300) return;
  out.push_back(m / m(2, 2));
}

template <class>
bool HomographyEstimator::fit_weighted(std::span<const Datum> data, std::span<const std::size_t> idx,
                                       std::span<const double> w, Model& m) const {
  if (idx.size() < kMinSampleSize) return false;
  const auto ns = detail::make_normalizer(idx, w, [&](std::size_t i) { return data[i].src; });
  const auto nd = detail::make_normalizer(idx, w, [&](std::size_t i) { return data[i].dst; });
  Eigen::Matrix<double, 9, 9> ata = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> r1, r2;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const double wk = w.empty() ? 1.0 : w[k];
    if (wk <= 0) continue;
    const Vec2 p = ns.s * (data[idx[k]].src - ns.c);
    const Vec2 q = nd.s * (data[idx[k]].dst - nd.c);
    r1 << p.x(), p.y(), 1, 0, 0, 0, -q.x() * p.x(), -q.x() * p.y(), -q.x();
    r2 << 0, 0, 0, p.x(), p.y(), 1, -q.y() * p.x(), -q.y() * p.y(), -q.y();
    ata.selfadjointView<Eigen::Lower>().rankUpdate(r1, wk);
    ata.selfadjointView<Eigen::Lower>().rankUpdate(r2, wk);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(ata.selfadjointView<Eigen::Lower>());
  if (es.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 9, 1> h = es.eigenvectors().col(0);
  Homography hn;
  hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Homography r = nd.inverse() * hn * ns.matrix();
  if (!detail::all_finite(r) || std::abs(r(2, 2)) < 1e-300) return false;
  m = r / r(2, 2);
  return true;
}

/// 6-DoF affine dst = A src + t (bottom row 0 0 1). Minimal: 3 non-collinear points; weighted
/// refit: weighted least squares (two 3 x 3 normal systems, in centred coordinates).
struct AffineEstimator {
  using Model = Homography;
  using Datum = Correspondence;
  static constexpr std::size_t kMinSampleSize = 3;
  double collinear_eps = 1e-9;  ///< relative area below which three points count as collinear

  [[nodiscard]] bool is_degenerate(std::span<const Datum> data, std::span<const std::size_t> s) const {
    const double ss = (data[s[1]].src - data[s[0]].src).squaredNorm() + (data[s[2]].src - data[s[0]].src).squaredNorm();
    const double sd = (data[s[1]].dst - data[s[0]].dst).squaredNorm() + (data[s[2]].dst - data[s[0]].dst).squaredNorm();
    return std::abs(detail::cross3(data[s[0]].src, data[s[1]].src, data[s[2]].src)) <= collinear_eps * ss ||
           std::abs(detail::cross3(data[s[0]].dst, data[s[1]].dst, data[s[2]].dst)) <= collinear_eps * sd;
  }

  void fit_minimal(std::span<const Datum> data, std::span<const std::size_t> s, std::vector<Model>& out) const {
    Model m;
    if (fit_weighted(data, s, {}, m)) out.push_back(m);
  }

  [[nodiscard]] bool fit_weighted(std::span<const Datum> data, std::span<const std::size_t> idx,
                                  std::span<const double> w, Model& m) const {
    if (idx.size() < kMinSampleSize) return false;
    Vec2 cs, cd;
    if (!detail::weighted_centroids(data, idx, w, cs, cd)) return false;
    Eigen::Matrix2d sxx = Eigen::Matrix2d::Zero(), sxy = Eigen::Matrix2d::Zero();
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const double wk = w.empty() ? 1.0 : w[k];
      const Vec2 p = data[idx[k]].src - cs, q = data[idx[k]].dst - cd;
      sxx += wk * p * p.transpose();
      sxy += wk * q * p.transpose();
    }
    const double det = sxx.determinant();
    if (!(std::abs(det) > 1e-12 * sxx.squaredNorm())) return false;
    const Eigen::Matrix2d a = sxy * sxx.inverse();
    m.setIdentity();
    m.topLeftCorner<2, 2>() = a;
    m.block<2, 1>(0, 2) = cd - a * cs;
    return m.allFinite();
  }

  [[nodiscard]] double squared_residual(const Model& h, const Datum& d) const {
    return detail::affine_squared_residual(h, d);
  }
};

/// 4-DoF similarity dst = s R src + t. Minimal: 2 distinct points; weighted refit: the weighted
/// least-squares (Umeyama-type) solution, linear in (a, b) = s (cos, sin) after centring.
struct SimilarityEstimator {
  using Model = Homography;
  using Datum = Correspondence;
  static constexpr std::size_t kMinSampleSize = 2;

  [[nodiscard]] bool is_degenerate(std::span<const Datum> data, std::span<const std::size_t> s) const {
    return (data[s[0]].src - data[s[1]].src).squaredNorm() < 1e-18 ||
           (data[s[0]].dst - data[s[1]].dst).squaredNorm() < 1e-18;
  }

  void fit_minimal(std::span<const Datum> data, std::span<const std::size_t> s, std::vector<Model>& out) const {
    Model m;
    if (fit_weighted(data, s, {}, m)) out.push_back(m);
  }

  [[nodiscard]] bool fit_weighted(std::span<const Datum> data, std::span<const std::size_t> idx,
                                  std::span<const double> w, Model& m) const {
    if (idx.size() < kMinSampleSize) return false;
    Vec2 cs, cd;
    if (!detail::weighted_centroids(data, idx, w, cs, cd)) return false;
    double spp = 0, sa = 0, sb = 0;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      const double wk = w.empty() ? 1.0 : w[k];
      const Vec2 p = data[idx[k]].src - cs, q = data[idx[k]].dst - cd;
      spp += wk * p.squaredNorm();
      sa += wk * (p.x() * q.x() + p.y() * q.y());
      sb += wk * (p.x() * q.y() - p.y() * q.x());
    }
    if (!(spp > 1e-300)) return false;
    const double a = sa / spp, b = sb / spp;
    m << a, -b, 0, b, a, 0, 0, 0, 1;
    m.block<2, 1>(0, 2) = cd - m.topLeftCorner<2, 2>() * cs;
    return m.allFinite();
  }

  [[nodiscard]] double squared_residual(const Model& h, const Datum& d) const {
    return detail::affine_squared_residual(h, d);
  }
};

}  // namespace geotrack::robust
