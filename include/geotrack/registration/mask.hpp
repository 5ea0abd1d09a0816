// SPDX-License-Identifier: MIT
/// @file Exclusion masks from vehicle boxes (paper §3.4.1; stabilo):
/// 255 everywhere, 0 inside every enlarged box, with the reference's truncation and clamping.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "geotrack/core/box.hpp"

namespace geotrack::registration {

/// Pixel rectangle [x0, x1) x [y0, y1) zeroed for one box (may be empty: x0 >= x1 or y0 >= y1).
struct MaskRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  [[nodiscard]] bool empty() const noexcept { return x0 >= x1 || y0 >= y1; }
};

namespace detail {
/// Python's int(): truncation toward zero, saturated to the int range.
[[nodiscard]] inline long long trunc_to_int(double v) noexcept {
  constexpr double lim = 1e15;
  return static_cast<long long>(std::trunc(std::clamp(v, -lim, lim)));
}
}  // namespace detail

/// The zeroed rectangle of one box in a `width` x `height` image: the box is enlarged to
/// w * (1 + margin), h * (1 + margin) about its centre, corners are truncated toward zero
/// (`x1 = int(xc - w'/2)`, `x2 = int(xc + w'/2)`) and clamped to [0, W] / [0, H], upper bound
/// exclusive. A box with a non-finite field gives an empty rectangle.
[[nodiscard]] inline MaskRect mask_rect(const Box& b, double margin, int width, int height) noexcept {
  if (!b.is_finite() || !std::isfinite(margin)) return {};
  const double w = b.w * (1 + margin), h = b.h * (1 + margin);
  const long long x1 = detail::trunc_to_int(b.cx - w / 2), x2 = detail::trunc_to_int(b.cx + w / 2);
  const long long y1 = detail::trunc_to_int(b.cy - h / 2), y2 = detail::trunc_to_int(b.cy + h / 2);
  MaskRect r;
  r.x0 = static_cast<int>(std::max(0LL, x1));
  r.x1 = static_cast<int>(std::min<long long>(width, x2));
  r.y0 = static_cast<int>(std::max(0LL, y1));
  r.y1 = static_cast<int>(std::min<long long>(height, y2));
  if (r.x0 > width) r.x0 = width;
  if (r.y0 > height) r.y0 = height;
  if (r.x1 < 0) r.x1 = 0;
  if (r.y1 < 0) r.y1 = 0;
  return r;
}

/// Writes the exclusion mask into `mask` (reallocated to `size`, CV_8UC1): 255 = usable,
/// 0 = inside an enlarged box. Complexity O(W H + sum of box areas).
/// @param margin relative enlargement of each box (0.15 = the paper's 15 %).
inline void exclusion_mask(cv::Size size, std::span<const Box> boxes, double margin, cv::Mat& mask) {
  mask.create(size, CV_8UC1);
  mask.setTo(255);
  for (const Box& b : boxes) {
    const MaskRect r = mask_rect(b, margin, size.width, size.height);
    if (!r.empty()) mask(cv::Rect(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0)).setTo(0);
  }
}

/// The exclusion mask as a new image (see the overload above).
[[nodiscard]] inline cv::Mat exclusion_mask(cv::Size size, std::span<const Box> boxes, double margin) {
  cv::Mat m;
  exclusion_mask(size, boxes, margin, m);
  return m;
}

}  // namespace geotrack::registration
