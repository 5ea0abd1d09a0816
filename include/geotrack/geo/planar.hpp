// SPDX-License-Identifier: MIT
/// @file Georeferencing without an orthophoto (docs/georeferencing.md): a plane homography from
/// reference-frame pixels to a local metric frame - the telemetry, gcp and scale tiers all end in
/// one - either the local CRS (then latitude/longitude follow through its inverse) or the image's
/// own axes (x right, y up, metres; latitude/longitude unknown). Satisfies Georeferencer.
/// Also the error models (PositionModel) of the orthophoto chain and of a scale factor.
#pragma once

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "geotrack/core/error.hpp"
#include "geotrack/core/position_model.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/crs.hpp"

namespace geotrack::geo {

/// The axes of a tier's Local_X / Local_Y.
enum class LocalFrame : std::uint8_t {
  crs,    ///< easting / northing of the local CRS (metres); latitude / longitude known
  image,  ///< the reference image's axes in metres: x to the right, y up (so x, y turn like E, N); no WGS84
};

[[nodiscard]] constexpr std::string_view to_string(LocalFrame f) noexcept {
  return f == LocalFrame::crs ? "crs" : "image";
}

/// Reference px -> local metric plane through one homography; Ortho_X/Y are never known (NaN),
/// latitude/longitude only in a CRS frame. Thread-safe for concurrent georeference() calls.
class PlanarGeoreferencer {
 public:
  /// @param local_from_ref reference px -> local metres (homogeneous; points with w <= 0 are
  ///        behind the camera or beyond the horizon and map to NaN)
  /// @param crs the local CRS when the plane is its easting/northing (LocalFrame::crs); nullopt
  ///        for the image frame
  PlanarGeoreferencer(const Homography& local_from_ref, std::optional<TransverseMercatorCrs> crs)
      : h_(local_from_ref), crs_(std::move(crs)) {}
  [[nodiscard]] const Homography& local_from_ref() const noexcept { return h_; }
  [[nodiscard]] LocalFrame frame() const noexcept { return crs_ ? LocalFrame::crs : LocalFrame::image; }
  [[nodiscard]] const std::optional<TransverseMercatorCrs>& crs() const noexcept { return crs_; }

  /// Local metres of a reference-frame point; NaN when w <= DBL_EPSILON (sky, behind the camera).
  [[nodiscard]] Vec2 to_local(const Vec2& p) const noexcept {
    const double w = h_(2, 0) * p.x() + h_(2, 1) * p.y() + h_(2, 2);
    if (!(w > std::numeric_limits<double>::epsilon())) return {std::nan(""), std::nan("")};
    return {(h_(0, 0) * p.x() + h_(0, 1) * p.y() + h_(0, 2)) / w, (h_(1, 0) * p.x() + h_(1, 1) * p.y() + h_(1, 2)) / w};
  }
  [[nodiscard]] GeoPoint georeference(const Vec2& ref_px) const {
    GeoPoint g;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    g.ortho = {nan, nan};
    g.local = to_local(ref_px);
    g.lat_deg = nan, g.lon_deg = nan;
    if (!g.local.allFinite()) {
      g.ok = false;
      return g;
    }
    if (crs_) {
      const Vec2 ll = crs_->inverse(g.local);
      g.lat_deg = ll.x(), g.lon_deg = ll.y();
    }
    return g;
  }

 private:
  Homography h_;
  std::optional<TransverseMercatorCrs> crs_;
};

/// The `scale` tier: a metres-per-pixel factor s on the reference frame, image frame with its
/// origin at the frame centre: local = s (x - W/2, H/2 - y).
/// @param rel_sigma relative sd of s (0.02 = 2 %), for the error model
/// @throws Error for s <= 0, a frame size <= 0 or rel_sigma < 0.
struct ScaleTier {
  PlanarGeoreferencer georeferencer;
  PositionModel error;
};
[[nodiscard]] inline ScaleTier scale_tier(double m_per_px, double frame_w_px, double frame_h_px,
                                          double rel_sigma = 0.02) {
  if (!(m_per_px > 0) || !std::isfinite(m_per_px))
    throw make_error({"", 0, "--scale"}, "metres per pixel must be > 0", value_text(m_per_px));
  if (!(frame_w_px > 0 && frame_h_px > 0))
    throw make_error({"", 0, "frame size"}, "must be > 0", value_text(frame_w_px));
  if (!(rel_sigma >= 0)) throw make_error({"", 0, "--scale-sigma"}, "must be >= 0", value_text(rel_sigma));
  Homography h;
  h << m_per_px, 0, -m_per_px * frame_w_px / 2, 0, -m_per_px, m_per_px * frame_h_px / 2, 0, 0, 1;
  ScaleTier t{PlanarGeoreferencer(h, std::nullopt), {}};
  t.error.h = h;
  Homography d = h * rel_sigma;
  d(2, 2) = 0;
  t.error.dh.push_back(d);
  return t;
}

/// The homography mapping four points exactly onto four others (8 x 8 linear solve);
/// status degenerate when three of them are collinear.
struct FourPointHomography {
  Status status = Status::ok;
  Homography h = Homography::Identity();
};
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
[[nodiscard]] FourPointHomography homography_from_4(const std::array<Vec2, 4>& src, const std::array<Vec2, 4>& dst) {
  Eigen::Matrix<double, 8, 8> a;
  Eigen::Matrix<double, 8, 1> b;
  for (int i = 0; i < 4; ++i) {
    const double x = src[static_cast<std::size_t>(i)].x(), y = src[static_cast<std::size_t>(i)].y();
    const double u = dst[static_cast<std::size_t>(i)].x(), v = dst[static_cast<std::size_t>(i)].y();
    a.row(2 * i) << x, y, 1, 0, 0, 0, -u * x, -u * y;
    a.row(2 * i + 1) << 0, 0, 0, x, y, 1, -v * x, -v * y;
    b(2 * i) = u, b(2 * i + 1) = v;
  }
  const Eigen::FullPivLU<Eigen::Matrix<double, 8, 8>> lu(a);
  FourPointHomography r;
  if (!lu.isInvertible() || lu.rcond() < 1e-14) {
    r.status = Status::degenerate;
    return r;
  }
  const Eigen::Matrix<double, 8, 1> x = lu.solve(b);
  r.h << x(0), x(1), x(2), x(3), x(4), x(5), x(6), x(7), 1;
  return r;
}

/// Error model of the orthophoto chain (`ortho` tier): each of the reference frame's four corners
/// is placed in the orthophoto with an independent error of `sigma_ortho_px` per axis (the
/// georegistration's reprojection error: the paper's Table 5 gives a mean of 1.30 px at the 8000 px
/// cut-outs, i.e. 1.04 px per axis); `sigma_abs_m` is the orthophoto's own absolute error (m,
/// per axis, 0 = exact). The local metres per orthophoto px are the chain's Jacobian at the frame
/// centre (constant over a frame to < 1e-4).
[[nodiscard]] inline PositionModel ortho_error_model(const Chain& chain, double frame_w_px, double frame_h_px,
                                                     double sigma_ortho_px = 1.04, double sigma_abs_m = 0.0) {
  PositionModel m;
  m.h = chain.ortho_from_ref();
  const std::array<Vec2, 4> corners = {Vec2(0, 0), Vec2(frame_w_px - 1, 0), Vec2(frame_w_px - 1, frame_h_px - 1),
                                       Vec2(0, frame_h_px - 1)};
  std::array<Vec2, 4> oc;
  for (std::size_t i = 0; i < 4; ++i) oc[i] = chain.to_ortho(corners[i]);
  // d local / d ortho at the centre's orthophoto point
  const Vec2 o = chain.to_ortho(Vec2(frame_w_px / 2, frame_h_px / 2));
  const auto local_of = [&](const Vec2& q) {
    const Vec2 ll = chain.affine().lat_lon(q);
    return chain.crs().forward(ll.x(), ll.y());
  };
  constexpr double e = 1.0;
  m.a.col(0) = (local_of(o + Vec2(e, 0)) - local_of(o - Vec2(e, 0))) / (2 * e);
  m.a.col(1) = (local_of(o + Vec2(0, e)) - local_of(o - Vec2(0, e))) / (2 * e);
  if (sigma_ortho_px > 0)
    for (std::size_t c = 0; c < 4; ++c)
      for (int axis = 0; axis < 2; ++axis) {
        std::array<Vec2, 4> plus = oc, minus = oc;
        plus[c][axis] += 1e-3, minus[c][axis] -= 1e-3;
        const auto hp = homography_from_4(corners, plus), hm = homography_from_4(corners, minus);
        if (hp.status != Status::ok || hm.status != Status::ok) continue;
        m.dh.push_back((hp.h - hm.h) / 2e-3 * sigma_ortho_px * m.h(2, 2));
      }
  m.c0 = Eigen::Matrix2d::Identity() * sigma_abs_m * sigma_abs_m;
  return m;
}

}  // namespace geotrack::geo
