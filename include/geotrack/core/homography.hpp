// SPDX-License-Identifier: MIT
/// @file Homography utilities on Eigen::Matrix3d: mapping points and boxes, composition, inversion.
/// Naming: a matrix that maps frame `src` coordinates into frame `dst` is `dst_from_src`
/// (e.g. `ref_from_cur`), so that `a_from_c = a_from_b * b_from_c` reads correctly.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack {

/// |z| at or below this after projection means the point maps to (or near) infinity.
inline constexpr double kHomographyMinAbsZ = 1e-12;

/// A mapped point or the status of why it could not be mapped.
struct MappedPoint {
  Status status = Status::ok;  ///< ok, or degenerate when z ~ 0 or the input is not finite
  Vec2 point{0, 0};
  [[nodiscard]] explicit operator bool() const noexcept { return status == Status::ok; }
};

/// Applies `dst_from_src` to a point and divides by z (cv::perspectiveTransform semantics).
/// Spelled out in scalars, in the order Eigen's 3x3 product sums (h_i0 x + h_i1 y) + h_i2, so the
/// result is bit for bit the same without instantiating the product in every translation unit.
[[nodiscard]] inline MappedPoint apply(const Homography& dst_from_src, const Vec2& p) noexcept {
  const Homography& h = dst_from_src;
  const double x = p.x(), y = p.y();
  const double qx = h(0, 0) * x + h(0, 1) * y + h(0, 2);
  const double qy = h(1, 0) * x + h(1, 1) * y + h(1, 2);
  const double qz = h(2, 0) * x + h(2, 1) * y + h(2, 2);
  if (!std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz) || std::abs(qz) <= kHomographyMinAbsZ)
    return {Status::degenerate, {0, 0}};
  const double rx = qx / qz, ry = qy / qz;
  if (!std::isfinite(rx) || !std::isfinite(ry)) return {Status::degenerate, {0, 0}};
  return {Status::ok, Vec2(rx, ry)};
}

/// The four corners of a box (TL, TR, BR, BL) mapped by `dst_from_src`.
struct MappedCorners {
  Status status = Status::ok;
  std::array<Vec2, 4> corners{};
  [[nodiscard]] explicit operator bool() const noexcept { return status == Status::ok; }
};

[[nodiscard]] inline MappedCorners map_corners(const Homography& dst_from_src, const Box& b) noexcept {
  MappedCorners out;
  const auto cs = corners(b);
  for (std::size_t i = 0; i < 4; ++i) {
    const MappedPoint m = apply(dst_from_src, Vec2(cs[i][0], cs[i][1]));
    if (!m) return {Status::degenerate, {}};
    out.corners[i] = m.point;
  }
  return out;
}

/// A mapped box or the status of why it could not be mapped.
struct MappedBox {
  Status status = Status::ok;
  Box box{};
  [[nodiscard]] explicit operator bool() const noexcept { return status == Status::ok; }
};

/// The axis-aligned box of the four mapped corners: centre = (min + max) / 2, size = max - min
/// (paper §3.4, the stabilised box). Degenerate when a corner maps to infinity or the box's size
/// overflows (corners near +-DBL_MAX).
[[nodiscard]] inline MappedBox map_box(const Homography& dst_from_src, const Box& b) noexcept {
  const MappedCorners mc = map_corners(dst_from_src, b);
  if (!mc) return {mc.status, {}};
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Vec2& c : mc.corners) {
    x0 = std::min(x0, c.x());
    x1 = std::max(x1, c.x());
    y0 = std::min(y0, c.y());
    y1 = std::max(y1, c.y());
  }
  const Box out{x0 / 2 + x1 / 2, y0 / 2 + y1 / 2, x1 - x0, y1 - y0};
  if (!std::isfinite(out.w) || !std::isfinite(out.h)) return {Status::degenerate, {}};
  return {Status::ok, out};
}

/// `a_from_c = a_from_b * b_from_c`, spelled out.
[[nodiscard]] inline Homography compose(const Homography& a_from_b, const Homography& b_from_c) {
  return a_from_b * b_from_c;
}

/// The inverse `src_from_dst` or a degenerate status when the matrix is (near) singular.
struct InvertedHomography {
  Status status = Status::ok;
  Homography matrix = Homography::Identity();
  [[nodiscard]] explicit operator bool() const noexcept { return status == Status::ok; }
};

[[nodiscard]] inline InvertedHomography invert(const Homography& dst_from_src) {
  if (!dst_from_src.allFinite()) return {Status::degenerate, Homography::Identity()};
  const double scale = dst_from_src.cwiseAbs().maxCoeff();
  if (scale == 0) return {Status::degenerate, Homography::Identity()};
  const double det = (dst_from_src / scale).determinant();
  if (!std::isfinite(det) || std::abs(det) < 1e-14) return {Status::degenerate, Homography::Identity()};
  return {Status::ok, dst_from_src.inverse()};
}

/// H / H(2,2) when H(2,2) is not ~0 (OpenCV's findHomography convention), else H unchanged.
[[nodiscard]] inline Homography normalized(const Homography& h) noexcept {
  return std::abs(h(2, 2)) > kHomographyMinAbsZ ? Homography(h / h(2, 2)) : h;
}

}  // namespace geotrack
