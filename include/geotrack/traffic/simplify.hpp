// SPDX-License-Identifier: MIT
/// @file Trajectory simplification for display (the interactive report): Douglas-Peucker with the
/// synchronised Euclidean distance, so that a kept subset reproduces every position at its time,
/// not only the path's shape; and the same for a scalar series over time (speed, acceleration).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace geotrack::traffic {

namespace detail {

/// Douglas-Peucker over [0, n) given err(a, b, i) = the error of point i when a..b is one segment;
/// points where `pinned(i)` is true are always kept and split the runs. Returns the kept indices,
/// ascending. Iterative (explicit stack), O(n log n) typical, O(n^2) worst case.
template <class TErr, class TPinned>
[[nodiscard]] std::vector<std::size_t> douglas_peucker(std::size_t n, double tolerance, TErr err, TPinned pinned) {
  std::vector<char> keep(n, 0);
  std::vector<std::pair<std::size_t, std::size_t>> stack;
  std::size_t run = 0;
  for (std::size_t i = 0; i <= n; ++i) {
    if (i < n && !pinned(i)) continue;
    // run [run, i) of ordinary points, bounded by pinned points (or the ends)
    if (i > run) {
      keep[run] = keep[i - 1] = 1;
      if (i - 1 > run + 1) stack.emplace_back(run, i - 1);
    }
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      double worst = -1;
      std::size_t at = a;
      for (std::size_t k = a + 1; k < b; ++k) {
        const double e = err(a, b, k);
        if (!(e <= worst)) worst = e, at = k;  // NaN errors count as the worst
      }
      if (!(worst <= tolerance)) {
        keep[at] = 1;
        if (at - a > 1) stack.emplace_back(a, at);
        if (b - at > 1) stack.emplace_back(at, b);
      }
    }
    if (i < n) keep[i] = 1;
    run = i + 1;
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(i);
  return out;
}

}  // namespace detail

/// Indices of the points of a trajectory kept by Douglas-Peucker with the synchronised Euclidean
/// distance (SED, the "time-ratio" variant of Meratnia & de By 2004): a dropped point i lies within
/// `tolerance` of the position interpolated linearly in time between its kept neighbours at t_i.
/// So the kept points, interpolated in time, give every position (the report's time slider) and
/// the path (its map) to within `tolerance`. Points with a non-finite coordinate are always kept
/// (and split the trajectory); the first and last point are kept.
/// @param t times, non-decreasing (any unit); @param x, y positions (any unit, e.g. orthophoto px)
/// @param tolerance maximum SED of a dropped point (same unit as x, y), >= 0
/// @pre t, x, y have the same size. Complexity: O(n log n) typical, O(n^2) worst case.
[[nodiscard]] inline std::vector<std::size_t> simplify_trajectory(std::span<const double> t, std::span<const double> x,
                                                                  std::span<const double> y, double tolerance) {
  const auto err = [&](std::size_t a, std::size_t b, std::size_t i) {
    const double dt = t[b] - t[a];
    const double u = dt > 0 ? (t[i] - t[a]) / dt : 0.0;
    return std::hypot(x[i] - (x[a] + u * (x[b] - x[a])), y[i] - (y[a] + u * (y[b] - y[a])));
  };
  const auto pinned = [&](std::size_t i) {
    return !std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(t[i]);
  };
  return detail::douglas_peucker(t.size(), tolerance, err, pinned);
}

/// Indices kept of a scalar series over time (speed, acceleration): a dropped point differs by at
/// most `tolerance` from the value interpolated linearly in time between its kept neighbours.
/// Non-finite values (empty CSV cells) are always kept, so gaps stay gaps.
/// @param t times, non-decreasing; @param v values; @param tolerance in the unit of v, >= 0
[[nodiscard]] inline std::vector<std::size_t> simplify_series(std::span<const double> t, std::span<const double> v,
                                                              double tolerance) {
  const auto err = [&](std::size_t a, std::size_t b, std::size_t i) {
    const double dt = t[b] - t[a];
    const double u = dt > 0 ? (t[i] - t[a]) / dt : 0.0;
    return std::abs(v[i] - (v[a] + u * (v[b] - v[a])));
  };
  const auto pinned = [&](std::size_t i) { return !std::isfinite(v[i]) || !std::isfinite(t[i]); };
  return detail::douglas_peucker(t.size(), tolerance, err, pinned);
}

/// The sorted union of index sets (each ascending), e.g. of a trajectory's and its speed's.
[[nodiscard]] inline std::vector<std::size_t> union_indices(std::span<const std::vector<std::size_t>> sets) {
  std::vector<std::size_t> out;
  for (const auto& s : sets) out.insert(out.end(), s.begin(), s.end());
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace geotrack::traffic
