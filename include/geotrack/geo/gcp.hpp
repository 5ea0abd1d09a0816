// SPDX-License-Identifier: MIT
/// @file The `gcp` georeferencing tier (docs/georeferencing.md): ground control points on the
/// reference frame (pixel -> local CRS metres) fit a similarity (2 points), an affine (3) or a
/// homography (4 or more) by least squares, with residuals, leave-one-out check errors and the
/// fit's covariance as the tier's error model; known distances between pixel pairs fit a scale
/// (image frame).
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/position_model.hpp"
#include "geotrack/geo/planar.hpp"

namespace geotrack::geo {

/// A ground control point: its reference-frame pixel and its local CRS position (m).
struct ControlPoint {
  Vec2 px{0, 0};     ///< reference frame (px)
  Vec2 world{0, 0};  ///< local CRS easting, northing (m)
};

/// A known distance between two reference-frame pixels.
struct KnownDistance {
  Vec2 a_px{0, 0}, b_px{0, 0};
  double metres = 0;  ///< > 0
};

/// The model a set of control points is fitted with.
enum class GcpModel : std::uint8_t { automatic, similarity, affine, homography };

[[nodiscard]] constexpr std::string_view to_string(GcpModel m) noexcept {
  switch (m) {
    case GcpModel::automatic:
      return "auto";
    case GcpModel::similarity:
      return "similarity";
    case GcpModel::affine:
      return "affine";
    case GcpModel::homography:
      return "homography";
  }
  return "?";
}
/// @throws Error for another name.
[[nodiscard]] inline GcpModel parse_gcp_model(std::string_view s) {
  for (GcpModel m : {GcpModel::automatic, GcpModel::similarity, GcpModel::affine, GcpModel::homography})
    if (s == to_string(m)) return m;
  throw make_error({"", 0, "--gcp-model"}, "expected auto, similarity, affine or homography", s);
}

struct GcpOptions {
  /// auto: 2 points -> similarity, 3 -> affine, 4 or more -> homography.
  GcpModel model = GcpModel::automatic;
  double sigma_px = 1.0;  ///< a point's pixel position (px, per axis): clicking precision. Default 1
  double sigma_m = 0.05;  ///< a point's surveyed position (m, per axis): RTK GNSS 0.02-0.05 m. Default 0.05
  /// Prior degrees of freedom of the measurement sd: the fit's sd is (r s_hat^2 + nu0 s0^2) /
  /// (r + nu0) for redundancy r, a posteriori s_hat and prior s0 (a minimal fit keeps the prior). Default 4.
  double prior_dof = 4;
};
inline void validate(const GcpOptions& o) {
  if (!(o.sigma_px >= 0)) throw make_error({"", 0, "gcp sigma_px"}, "must be >= 0", value_text(o.sigma_px));
  if (!(o.sigma_m >= 0)) throw make_error({"", 0, "gcp sigma_m"}, "must be >= 0", value_text(o.sigma_m));
  if (!(o.prior_dof >= 0)) throw make_error({"", 0, "gcp prior_dof"}, "must be >= 0", value_text(o.prior_dof));
}

/// A fit and everything it reports.
struct GcpFit {
  Status status = Status::ok;  ///< ok; too_few_matches (< 2 points, fewer than the model needs); degenerate
  GcpModel model = GcpModel::similarity;
  Homography local_from_ref = Homography::Identity();
  std::vector<double> residuals_m;  ///< per point |fit(px) - world| (m)
  double rms_m = 0;                 ///< RMS of the residuals (m)
  std::vector<double>
      check_errors_m;          ///< leave-one-out: each point predicted by the others (m); empty when n = minimal
  std::size_t redundancy = 0;  ///< 2 n - parameters
  double sigma_m = 0;          ///< measurement sd the covariance uses (m, per axis)
  /// similarity only: the fit mirrors the image (image y down, map north up: the usual case; with 2
  /// points always, with more the handedness of the lower residual)
  bool reflected = false;
  PositionModel error;  ///< the fit's covariance as the tier's error model
};

namespace detail {

/// Parameter count of a model.
[[nodiscard]] constexpr int gcp_params(GcpModel m) noexcept {
  return m == GcpModel::similarity ? 4 : m == GcpModel::affine ? 6 : 8;
}

/// H as a function of its parameters (linear: H = sum theta_j E_j, plus h33 = 1 for homographies).
[[nodiscard]] inline Homography gcp_basis(GcpModel m, int j) {
  Homography e = Homography::Zero();
  if (m == GcpModel::similarity) {
    if (j == 0) e(0, 0) = 1, e(1, 1) = 1;
    if (j == 1) e(0, 1) = -1, e(1, 0) = 1;
    if (j == 2) e(0, 2) = 1;
    if (j == 3) e(1, 2) = 1;
    return e;
  }
  e(j / 3, j % 3) = 1;  // affine: rows 0-1; homography: the first 8 entries
  return e;
}
[[nodiscard]] inline Homography gcp_matrix(GcpModel m, const Eigen::VectorXd& th) {
  Homography h = Homography::Zero();
  for (int j = 0; j < th.size(); ++j) h += th(j) * gcp_basis(m, j);
  h(2, 2) = 1;
  return h;
}
[[nodiscard]] inline Vec2 apply_h(const Homography& h, const Vec2& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1.0);
  return q.head<2>() / q.z();
}
/// Jacobian (2 x k) of the mapped point w.r.t. the parameters at p.
[[nodiscard]] inline Eigen::MatrixXd gcp_jacobian(GcpModel m, const Homography& h, const Vec2& p) {
  const int k = gcp_params(m);
  Eigen::MatrixXd j(2, k);
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1.0);
  const Eigen::Vector2d u = q.head<2>() / q.z();
  for (int c = 0; c < k; ++c) {
    const Eigen::Vector3d dq = gcp_basis(m, c) * Eigen::Vector3d(p.x(), p.y(), 1.0);
    j.col(c) = (dq.head<2>() - u * dq.z()) / q.z();
  }
  return j;
}

/// Least squares of one model (Gauss-Newton from the linear or DLT start for homographies),
/// points normalised to their centroid and mean distance for conditioning.
struct RawFit {
  Status status = Status::ok;
  Homography h = Homography::Identity();
  Eigen::MatrixXd normal;  ///< J^T J at the solution (in the un-normalised parameters)
};
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
[[nodiscard]] RawFit gcp_solve(GcpModel m, std::span<const ControlPoint> pts) {
  RawFit out;
  const int k = gcp_params(m);
  const auto n = static_cast<int>(pts.size());
  // normalisation T_px, T_w (similarities) so that the linear systems are well conditioned
  auto norm_of = [&](auto get) {
    Vec2 c(0, 0);
    for (const auto& p : pts) c += get(p);
    c /= n;
    double d = 0;
    for (const auto& p : pts) d += (get(p) - c).norm();
    d = d > 0 ? d / n : 1;
    Homography t = Homography::Identity();
    t(0, 0) = t(1, 1) = 1 / d, t(0, 2) = -c.x() / d, t(1, 2) = -c.y() / d;
    return t;
  };
  const Homography tp = norm_of([](const ControlPoint& p) { return p.px; });
  const Homography tw = norm_of([](const ControlPoint& p) { return p.world; });
  std::vector<Vec2> x(pts.size()), y(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) x[i] = apply_h(tp, pts[i].px), y[i] = apply_h(tw, pts[i].world);
  Eigen::VectorXd th(k);
  if (m == GcpModel::homography) {  // DLT on the normalised points: smallest right singular vector
    Eigen::MatrixXd a(2 * n, 9);
    for (int i = 0; i < n; ++i) {
      const double u = x[static_cast<std::size_t>(i)].x(), v = x[static_cast<std::size_t>(i)].y();
      const double X = y[static_cast<std::size_t>(i)].x(), Y = y[static_cast<std::size_t>(i)].y();
      a.row(2 * i) << u, v, 1, 0, 0, 0, -X * u, -X * v, -X;
      a.row(2 * i + 1) << 0, 0, 0, u, v, 1, -Y * u, -Y * v, -Y;
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
    const Eigen::VectorXd hv = svd.matrixV().col(8);
    if (!(std::abs(hv(8)) > 1e-12) ||
        svd.singularValues()(std::min(7, static_cast<int>(svd.singularValues().size()) - 1)) < 1e-9) {
      out.status = Status::degenerate;
      return out;
    }
    for (int j = 0; j < 8; ++j) th(j) = hv(j) / hv(8);
  } else {
    Eigen::MatrixXd a(2 * n, k);
    Eigen::VectorXd b(2 * n);
    for (int i = 0; i < n; ++i) {
      const Vec2& u = x[static_cast<std::size_t>(i)];
      const Vec2& w = y[static_cast<std::size_t>(i)];
      if (m == GcpModel::similarity) {
        a.row(2 * i) << u.x(), -u.y(), 1, 0;
        a.row(2 * i + 1) << u.y(), u.x(), 0, 1;
      } else {
        a.row(2 * i) << u.x(), u.y(), 1, 0, 0, 0;
        a.row(2 * i + 1) << 0, 0, 0, u.x(), u.y(), 1;
      }
      b(2 * i) = w.x(), b(2 * i + 1) = w.y();
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    if (qr.rank() < k) {
      out.status = Status::degenerate;
      return out;
    }
    th = qr.solve(b);
  }
  // back to pixels -> metres, then Gauss-Newton on the metric residuals (homography only)
  Homography h = tw.inverse() * gcp_matrix(m, th) * tp;
  h /= h(2, 2);
  auto params_of = [&](const Homography& hh) {
    Eigen::VectorXd p(k);
    if (m == GcpModel::similarity)
      p << hh(0, 0), hh(1, 0), hh(0, 2), hh(1, 2);
    else
      for (int j = 0; j < k; ++j) p(j) = hh(j / 3, j % 3);
    return p;
  };
  Eigen::VectorXd p = params_of(h);
  Eigen::MatrixXd jtj(k, k);
  for (int it = 0; it < (m == GcpModel::homography ? 10 : 1); ++it) {
    jtj.setZero();
    Eigen::VectorXd jtr = Eigen::VectorXd::Zero(k);
    const Homography hh = gcp_matrix(m, p);
    for (const auto& q : pts) {
      const Eigen::MatrixXd j = gcp_jacobian(m, hh, q.px);
      const Eigen::Vector2d r = q.world - apply_h(hh, q.px);
      jtj += j.transpose() * j, jtr += j.transpose() * r;
    }
    if (m != GcpModel::homography) break;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(jtj);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::VectorXd step = ldlt.solve(jtr);
    if (!step.allFinite()) break;
    p += step;
    if (step.norm() < 1e-12 * (1 + p.norm())) break;
  }
  out.h = gcp_matrix(m, p);
  if (!out.h.allFinite()) {
    out.status = Status::degenerate;
    return out;
  }
  out.normal = jtj;
  // conditioning of J^T J with its parameters scaled to unit diagonal (Jacobi scaling): invariant to
  // the units of the parameters (a homography's perspective terms are ~1e9 times its translation's
  // in CRS metres per pixel)
  const Eigen::VectorXd dg = jtj.diagonal();
  if (!(dg.minCoeff() > 0)) {
    out.status = Status::degenerate;
    return out;
  }
  const Eigen::VectorXd is = dg.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = is.asDiagonal() * jtj * is.asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> s(scaled);
  const auto& sv = s.singularValues();
  if (!(sv(sv.size() - 1) > 1e-12 * sv(0))) out.status = Status::degenerate;
  return out;
}

}  // namespace detail

/// Fits the control points.
/// @throws Error for invalid options.
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
[[nodiscard]] GcpFit fit_gcp(std::span<const ControlPoint> pts, const GcpOptions& o = {}) {
  validate(o);
  GcpFit f;
  const std::size_t n = pts.size();
  f.model = o.model != GcpModel::automatic ? o.model
            : n >= 4                       ? GcpModel::homography
            : n == 3                       ? GcpModel::affine
                                           : GcpModel::similarity;
  const int k = detail::gcp_params(f.model);
  if (n < 2 || 2 * static_cast<int>(n) < k) {
    f.status = Status::too_few_matches;
    return f;
  }
  // A similarity keeps or mirrors the handedness: an image (x right, y down) seen from above maps
  // to (east, north) mirrored, so the mirrored similarity is fitted on (x, -y) and composed with the
  // flip F. Two points fit either exactly: the mirrored one (the camera looks down); more points pick
  // the handedness with the smaller residual.
  Homography flip = Homography::Identity();
  flip(1, 1) = -1;
  auto flipped = [&](std::span<const ControlPoint> in) {
    std::vector<ControlPoint> out(in.begin(), in.end());
    for (auto& p : out) p.px.y() = -p.px.y();
    return out;
  };
  auto solve = [&](std::span<const ControlPoint> in, bool mirror) {
    if (!mirror) return detail::gcp_solve(f.model, in);
    const auto fl = flipped(in);
    detail::RawFit r = detail::gcp_solve(f.model, fl);
    r.h = r.h * flip;
    return r;
  };
  auto sum_sq = [&](const detail::RawFit& r) {
    double ss2 = 0;
    for (const auto& p : pts) ss2 += (detail::apply_h(r.h, p.px) - p.world).squaredNorm();
    return ss2;
  };
  bool mirror = false;
  detail::RawFit raw;
  if (f.model == GcpModel::similarity) {
    const detail::RawFit rm = solve(pts, true);
    mirror = true, raw = rm;
    if (n > 2) {
      const detail::RawFit rp = solve(pts, false);
      if (rp.status == Status::ok && (rm.status != Status::ok || sum_sq(rp) < sum_sq(rm))) mirror = false, raw = rp;
    }
  } else {
    raw = solve(pts, false);
  }
  f.reflected = mirror;
  if (raw.status != Status::ok) {
    f.status = raw.status;
    return f;
  }
  f.local_from_ref = raw.h;
  double ss = 0;
  for (const auto& p : pts) {
    const double r = (detail::apply_h(raw.h, p.px) - p.world).norm();
    f.residuals_m.push_back(r), ss += r * r;
  }
  f.rms_m = std::sqrt(ss / static_cast<double>(n));
  f.redundancy = 2 * n - static_cast<std::size_t>(k);
  if (f.redundancy > 0)
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<ControlPoint> rest;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) rest.push_back(pts[j]);
      if (2 * static_cast<int>(rest.size()) < k) break;
      const auto r = solve(rest, mirror);
      f.check_errors_m.push_back(r.status == Status::ok ? (detail::apply_h(r.h, pts[i].px) - pts[i].world).norm()
                                                        : std::numeric_limits<double>::quiet_NaN());
    }
  // covariance: measurement sd from the prior (px error through the local scale, and the survey) and the residuals
  Vec2 centre(0, 0);
  for (const auto& p : pts) centre += p.px;
  centre /= static_cast<double>(n);
  const double gsd = std::sqrt(std::abs(PositionModel::jacobian_of(raw.h, centre).determinant()));
  const double s0 = o.sigma_m * o.sigma_m + gsd * o.sigma_px * gsd * o.sigma_px;
  const double r = static_cast<double>(f.redundancy);
  const double post = r > 0 ? ss / r : 0.0;
  const double s2 = r + o.prior_dof > 0 ? (r * post + o.prior_dof * s0) / (r + o.prior_dof) : s0;
  f.sigma_m = std::sqrt(s2);
  f.error.h = raw.h;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(raw.normal);
  for (int c = 0; c < k; ++c) {
    const double ev = es.eigenvalues()(c);
    if (!(ev > 0)) continue;
    const Eigen::VectorXd dir = es.eigenvectors().col(c) * std::sqrt(s2 / ev);
    Homography d = Homography::Zero();
    for (int j = 0; j < k; ++j) d += dir(j) * detail::gcp_basis(f.model, j);
    f.error.dh.push_back(mirror ? Homography(d * flip) : d);
  }
  return f;
}

/// Fits a metres-per-pixel factor to known distances (least squares: s = sum d_i l_i / sum l_i^2
/// for pixel lengths l_i), as the `scale` tier around the frame centre (image frame).
struct DistanceFit {
  Status status = Status::ok;  ///< ok; too_few_matches without a usable distance
  double m_per_px = 0;
  std::vector<double> residuals_m;  ///< per distance d_i - s l_i (m)
  double rms_m = 0;
  double rel_sigma = 0;  ///< relative sd of s
};
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
[[nodiscard]] DistanceFit fit_distances(std::span<const KnownDistance> ds, const GcpOptions& o = {}) {
  validate(o);
  DistanceFit f;
  double num = 0, den = 0;
  for (const auto& d : ds) {
    const double l = (d.b_px - d.a_px).norm();
    if (!(l > 0) || !(d.metres > 0)) continue;
    num += d.metres * l, den += l * l;
  }
  if (!(den > 0)) {
    f.status = Status::too_few_matches;
    return f;
  }
  f.m_per_px = num / den;
  double ss = 0, sum_rel = 0;
  std::size_t n = 0;
  for (const auto& d : ds) {
    const double l = (d.b_px - d.a_px).norm();
    if (!(l > 0) || !(d.metres > 0)) continue;
    const double r = d.metres - f.m_per_px * l;
    f.residuals_m.push_back(r), ss += r * r, ++n;
    sum_rel += l * l;
  }
  f.rms_m = std::sqrt(ss / static_cast<double>(n));
  // each distance's error: two ends clicked (sigma_px each, sqrt 2 along the line) and the tape's sigma_m
  const double s0 = 2 * (o.sigma_px * f.m_per_px) * (o.sigma_px * f.m_per_px) + o.sigma_m * o.sigma_m;
  const double r = static_cast<double>(n) - 1;
  const double s2 = r + o.prior_dof > 0 ? (r * (r > 0 ? ss / r : 0.0) + o.prior_dof * s0) / (r + o.prior_dof) : s0;
  f.rel_sigma = std::sqrt(s2 / sum_rel) / f.m_per_px;
  return f;
}

}  // namespace geotrack::geo
