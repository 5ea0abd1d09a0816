// SPDX-License-Identifier: MIT
/// @file Whether a homography can map a whole frame: not singular, the line at infinity outside the
/// frame (no point of it maps to infinity or behind it), no mirror. A data outcome with a status
/// (`geotrack georeference` turns it into an error naming the homography file).
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "geotrack/core/error.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack {

/// Why a homography cannot map a frame, or ok.
struct FrameHomographyCheck {
  Status status = Status::ok;  ///< ok, or degenerate
  std::string reason;          ///< what is wrong ("" when ok)
  [[nodiscard]] explicit operator bool() const noexcept { return status == Status::ok; }
};

/// Checks `dst_from_src` over the frame [0, width_px] x [0, height_px] of `src`: finite and
/// invertible (core/homography.hpp's invert), the projective scale w = h31 x + h32 y + h33 of one
/// sign and away from 0 at the four corners (w is affine in x, y, so then on the whole frame: no
/// point maps to or beyond infinity), and orientation kept (det(H) w > 0: the Jacobian's
/// determinant is det(H) / w^3, a negative one is a mirror image, which a camera looking down on
/// the ground never produces). O(1).
[[nodiscard]] inline FrameHomographyCheck check_frame_homography(const Homography& dst_from_src, double width_px,
                                                                 double height_px) {
  if (!dst_from_src.allFinite()) return {Status::degenerate, "the homography has a value that is not finite"};
  if (!invert(dst_from_src)) return {Status::degenerate, "the homography is singular (not invertible)"};
  const Homography h = dst_from_src / dst_from_src.cwiseAbs().maxCoeff();
  const std::array<Vec2, 4> corners{Vec2(0, 0), Vec2(width_px, 0), Vec2(width_px, height_px), Vec2(0, height_px)};
  double sign = 0;
  for (const Vec2& c : corners) {
    const double w = h(2, 0) * c.x() + h(2, 1) * c.y() + h(2, 2);
    const double scale = std::abs(h(2, 0) * c.x()) + std::abs(h(2, 1) * c.y()) + std::abs(h(2, 2));
    if (!(std::abs(w) > 1e-9 * scale))
      return {Status::degenerate, "a frame corner maps to infinity (the line at infinity crosses the frame)"};
    if (sign == 0) sign = w > 0 ? 1 : -1;
    if (sign * w < 0)
      return {Status::degenerate, "the line at infinity crosses the frame (part of it maps behind the horizon)"};
  }
  if (h.determinant() * sign < 0) return {Status::degenerate, "the homography flips orientation (a mirror image)"};
  return {};
}

}  // namespace geotrack
