// SPDX-License-Identifier: MIT
/// @file The rows of a table in (vehicle, frame) order, in linear time for the usual dense IDs:
/// what every per-track stage walks (postprocess, the standstill detector, the measures).
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack::traffic {

namespace detail {
/// Row indices in (id, frame, row) order: a counting sort on dense ids (the usual 1..N), then a
/// per-track sort only where frames are not already increasing; std::sort otherwise. O(n).
[[nodiscard]] inline std::vector<std::size_t> id_frame_order(std::span<const TrackId> id,
                                                             std::span<const FrameIndex> frame) {
  const std::size_t n = id.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (n == 0) return order;
  const auto [lo, hi] = std::minmax_element(id.begin(), id.end());
  const auto by_id_frame = [&](std::size_t a, std::size_t b) {
    return id[a] != id[b] ? id[a] < id[b] : (frame[a] != frame[b] ? frame[a] < frame[b] : a < b);
  };
  const auto range = static_cast<std::uint64_t>(*hi) - static_cast<std::uint64_t>(*lo);
  if (range >= 4 * static_cast<std::uint64_t>(n) + 16) {
    std::sort(order.begin(), order.end(), by_id_frame);
    return order;
  }
  std::vector<std::size_t> start(static_cast<std::size_t>(range) + 2, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[static_cast<std::size_t>(id[i] - *lo) + 1];
  for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order[next[static_cast<std::size_t>(id[i] - *lo)]++] = i;  // stable
  for (std::size_t k = 0; k + 1 < start.size(); ++k) {
    const auto b = order.begin() + static_cast<std::ptrdiff_t>(start[k]),
               e = order.begin() + static_cast<std::ptrdiff_t>(start[k + 1]);
    if (!std::is_sorted(b, e, by_id_frame)) std::sort(b, e, by_id_frame);
  }
  return order;
}
}  // namespace detail

}  // namespace geotrack::traffic
