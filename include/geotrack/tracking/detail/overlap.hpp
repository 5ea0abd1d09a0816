// SPDX-License-Identifier: MIT
/// @file Float32 IoU exactly as the reference computes it, and a sweep over x that visits only the
/// overlapping pairs of two box sets (so 10 000 boxes do not build a 10^8-entry matrix).
#pragma once

#include <algorithm>
#include <array>
#include <numeric>
#include <span>
#include <vector>

namespace geotrack::tracking::detail {

using BoxF = std::array<float, 4>;  ///< x1, y1, x2, y2 in float32 (the reference's tlbr)

/// IoU in float32 with the reference's operation order and eps 1e-7; `a` is the track box.
[[nodiscard]] inline float iou_f32(const BoxF& a, const BoxF& b) noexcept {
  const float iw = std::max(std::min(a[2], b[2]) - std::max(a[0], b[0]), 0.0f);
  const float ih = std::max(std::min(a[3], b[3]) - std::max(a[1], b[1]), 0.0f);
  const float inter = iw * ih;
  const float area_b = (b[2] - b[0]) * (b[3] - b[1]);
  const float area_a = (a[2] - a[0]) * (a[3] - a[1]);
  return inter / ((area_b + area_a - inter) + 1e-7f);
}

/// Calls f(i, j, iou) for every pair (a[i], b[j]) whose x-ranges overlap with positive width and
/// whose y-ranges overlap with positive height, i.e. every pair of positive intersection.
/// Pairs come row by row (i ascending), columns in order of b's x1. `order` is a reused buffer.
template <class F>
void for_each_overlap(std::span<const BoxF> a, std::span<const BoxF> b, std::vector<int>& order, F&& f) {
  if (a.empty() || b.empty()) return;
  order.resize(b.size());
  std::iota(order.begin(), order.end(), 0);
  float max_w = 0;
  for (const BoxF& q : b) max_w = std::max(max_w, q[2] - q[0]);
  std::sort(order.begin(), order.end(), [&](int u, int v) {
    const float xu = b[static_cast<std::size_t>(u)][0], xv = b[static_cast<std::size_t>(v)][0];
    return xu != xv ? xu < xv : u < v;
  });
  for (std::size_t i = 0; i < a.size(); ++i) {
    const BoxF& p = a[i];
    if (!(p[2] > p[0]) || !(p[3] > p[1])) continue;   // empty or NaN track box: no overlap
    const float lo = p[0] - (max_w * 1.001f + 1.0f);  // margin for float rounding
    auto it = std::lower_bound(order.begin(), order.end(), lo,
                               [&](int v, float x) { return b[static_cast<std::size_t>(v)][0] < x; });
    for (; it != order.end(); ++it) {
      const BoxF& q = b[static_cast<std::size_t>(*it)];
      if (!(q[0] < p[2])) break;
      if (q[2] > p[0] && q[1] < p[3] && q[3] > p[1]) f(static_cast<int>(i), *it, iou_f32(p, q));
    }
  }
}

}  // namespace geotrack::tracking::detail
