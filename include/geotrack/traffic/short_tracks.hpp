// SPDX-License-Identifier: MIT
/// @file Short-track filters: the extraction stage's `min_track_length` (rows) and the output
/// filter `min_traj_length` (non-interpolated rows), as geo-trax applies them.
#pragma once

#include <unordered_map>

#include "geotrack/core/tables.hpp"

namespace geotrack::traffic {

/// Which rows count and where the boundary lies.
struct ShortTrackOptions {
  std::int64_t min_rows = 3;       ///< a track with fewer counted rows is dropped (>= 0)
  bool count_interpolated = true;  ///< false: rows flagged as interpolated do not count
  /// true: also drop tracks with exactly `min_rows` rows (the paper's "15 or fewer"); the
  /// reference code keeps them. The geo-trax sample cannot tell the two apart (it drops tracks of
  /// 7, 9 and 14 rows, its shortest kept track has 19).
  bool inclusive = false;
};

/// Per row: true when its track is long enough to keep.
[[nodiscard]] inline std::vector<std::uint8_t> long_track_rows(std::span<const TrackId> id,
                                                               std::span<const std::uint8_t> interpolated,
                                                               const ShortTrackOptions& o) {
  std::unordered_map<TrackId, std::int64_t> count;
  for (std::size_t i = 0; i < id.size(); ++i)
    if (o.count_interpolated || interpolated.empty() || !interpolated[i]) ++count[id[i]];
  std::vector<std::uint8_t> keep(id.size());
  for (std::size_t i = 0; i < id.size(); ++i) {
    const std::int64_t n = count[id[i]];
    keep[i] = o.inclusive ? n > o.min_rows : n >= o.min_rows;
  }
  return keep;
}

/// Drops the rows of short tracks in place, keeping the order of the others.
inline void drop_short_tracks(TrackTable& t, const ShortTrackOptions& o) {
  const auto keep = long_track_rows(t.id, t.interpolated, o);
  t.filter([&](std::size_t i) { return keep[i] != 0; });
}

}  // namespace geotrack::traffic
