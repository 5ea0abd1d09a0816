// SPDX-License-Identifier: MIT
/// @file Registration accuracy metrics of the paper's campaign (§3.4.3): mean corner error,
/// homography estimation accuracy HEA (eq. 6, strict <), homography error norm, MIoU with the
/// paper's axis-aligned round trip (eq. 7, `miou_aabb`) and an exact polygon variant
/// (`miou_polygon`), and timing statistics. Eigen and the standard library only.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/metrics/detail/polygon.hpp"

namespace geotrack::metrics {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Mean over the four image corners (0,0), (W,0), (W,H), (0,H) of || c - est(truth(c)) || (px).
/// @param distorted_from_original the true homography H applied to the image.
/// @param original_from_distorted the estimate H_est (the registration's ref_from_cur).
/// @param image_w, image_h image size (px).
/// @return +inf when a corner maps to infinity (a failed estimate never counts as accurate).
[[nodiscard]] inline double mean_corner_error(const Homography& distorted_from_original,
                                              const Homography& original_from_distorted, double image_w,
                                              double image_h) noexcept {
  const std::array<Vec2, 4> cs = {Vec2(0, 0), Vec2(image_w, 0), Vec2(image_w, image_h), Vec2(0, image_h)};
  double sum = 0;
  for (const Vec2& c : cs) {
    const MappedPoint d = apply(distorted_from_original, c);
    if (!d) return kInf;
    const MappedPoint r = apply(original_from_distorted, d.point);
    if (!r) return kInf;
    sum += (c - r.point).norm();
  }
  return sum / 4;
}

/// Homography estimation accuracy (paper eq. 6): the fraction of trials whose mean corner error is
/// strictly below `epsilon_px`. NaN for no trials. NaN errors count as failures.
[[nodiscard]] inline double hea(std::span<const double> mean_corner_errors, double epsilon_px = 1.0) noexcept {
  if (mean_corner_errors.empty()) return kNaN;
  const auto n = std::count_if(mean_corner_errors.begin(), mean_corner_errors.end(),
                               [epsilon_px](double e) { return e < epsilon_px; });
  return static_cast<double>(n) / static_cast<double>(mean_corner_errors.size());
}

/// Frobenius norm || inv(H) - H_est || (unnormalised, as the reference); +inf when H is singular.
[[nodiscard]] inline double homography_error_norm(const Homography& distorted_from_original,
                                                  const Homography& original_from_distorted) {
  const InvertedHomography inv = invert(distorted_from_original);
  if (!inv) return kInf;
  return (inv.matrix - original_from_distorted).norm();
}

/// The paper's MIoU (eq. 7): mean IoU between each original box and the axis-aligned box of its
/// distorted box mapped back by the estimate. `distorted[i]` is the distorted image's box of
/// `original[i]` (axis-aligned and clipped, as the campaign builds it). The axis-aligned round trip
/// inflates rotated boxes, so even the exact inverse scores < 1 under rotation.
/// @return NaN for no boxes; a box that maps to infinity scores 0.
[[nodiscard]] inline double miou_aabb(std::span<const Box> original, std::span<const Box> distorted,
                                      const Homography& original_from_distorted) {
  GEOTRACK_ASSERT(original.size() == distorted.size(), "one distorted box per original box");
  if (original.empty()) return kNaN;
  double sum = 0;
  for (std::size_t i = 0; i < original.size(); ++i) {
    const MappedBox m = map_box(original_from_distorted, distorted[i]);
    sum += m ? iou(original[i], m.box) : 0.0;
  }
  return sum / static_cast<double>(original.size());
}

/// Exact IoU between the box and the polygon of its four corners mapped by `round_trip`
/// (0 when a corner maps to infinity or the box is empty).
[[nodiscard]] inline double polygon_round_trip_iou(const Box& box, const Homography& round_trip) {
  if (!box.is_valid()) return 0.0;
  const MappedCorners mc = map_corners(round_trip, box);
  if (!mc) return 0.0;
  const auto cs = corners(box);
  detail::Polygon rect, quad;
  for (std::size_t k = 0; k < 4; ++k) {
    rect.emplace_back(cs[k][0], cs[k][1]);
    quad.push_back(mc.corners[k]);
  }
  return detail::polygon_iou(quad, rect);
}

/// Exact MIoU variant: mean over boxes of the IoU between the original box and the polygon of its
/// four corners taken through the truth and back through the estimate (est * truth); 1.0 for a
/// perfect estimate whatever the rotation. NaN for no boxes.
[[nodiscard]] inline double miou_polygon(std::span<const Box> original, const Homography& distorted_from_original,
                                         const Homography& original_from_distorted) {
  if (original.empty()) return kNaN;
  const Homography round_trip = original_from_distorted * distorted_from_original;
  double sum = 0;
  for (const Box& b : original) sum += polygon_round_trip_iou(b, round_trip);
  return sum / static_cast<double>(original.size());
}

/// NumPy-style median (mean of the two middle values); NaN for an empty input.
[[nodiscard]] inline double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  const std::size_t n = v.size(), h = n / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double hi = v[h];
  if (n % 2) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h));
  return (lo + hi) / 2;
}

/// Mean (NaN for an empty input).
[[nodiscard]] inline double mean(std::span<const double> v) noexcept {
  if (v.empty()) return kNaN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// Wall times of registrations (seconds).
struct TimingStats {
  std::size_t count = 0;
  double mean_s = kNaN, median_s = kNaN, min_s = kNaN, max_s = kNaN;
};

[[nodiscard]] inline TimingStats timing_stats(std::span<const double> seconds) {
  TimingStats t;
  t.count = seconds.size();
  if (seconds.empty()) return t;
  t.mean_s = mean(seconds);
  t.median_s = median({seconds.begin(), seconds.end()});
  const auto [lo, hi] = std::minmax_element(seconds.begin(), seconds.end());
  t.min_s = *lo;
  t.max_s = *hi;
  return t;
}

}  // namespace geotrack::metrics
