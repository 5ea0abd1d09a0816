// SPDX-License-Identifier: MIT
/// @file Rows the georeferencing could not place (a point mapped to infinity by a degenerate
/// homography): found and removed from the dataset table, with a status, so that the CSV never
/// carries an empty (NaN) position. Dimensions, speed and acceleration stay NaN where the
/// estimators leave them (the format's empty fields: not visible, too few rows, interpolated).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"

namespace geotrack::traffic {

/// What drop_unlocated_rows removed.
struct UnlocatedRows {
  Status status = Status::ok;   ///< ok, or degenerate when rows were removed
  std::size_t dropped = 0;      ///< rows removed
  FrameIndex first_frame = -1;  ///< frame of the first removed row (-1 when none)
  TrackId first_vehicle = -1;   ///< vehicle of the first removed row (-1 when none)
};

/// True when row `i` has a finite position (orthophoto, local, WGS84).
[[nodiscard]] inline bool is_located(const DatasetTable& t, std::size_t i) noexcept {
  return std::isfinite(t.ortho_x[i]) && std::isfinite(t.ortho_y[i]) && std::isfinite(t.local_x[i]) &&
         std::isfinite(t.local_y[i]) && std::isfinite(t.latitude[i]) && std::isfinite(t.longitude[i]);
}

/// Removes the rows that are not located (is_located), keeping the others in order. O(rows).
[[nodiscard]] inline UnlocatedRows drop_unlocated_rows(DatasetTable& t) {
  UnlocatedRows r;
  std::vector<char> keep(t.size(), 1);
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (is_located(t, i)) continue;
    keep[i] = 0;
    if (r.dropped++ == 0) r.first_frame = t.frame[i], r.first_vehicle = t.vehicle_id[i];
  }
  if (r.dropped == 0) return r;
  r.status = Status::degenerate;
  t.for_each_column([&](auto& col) {
    if (col.size() != keep.size()) return;  // absent optional columns stay empty
    std::size_t o = 0;
    for (std::size_t i = 0; i < col.size(); ++i)
      if (keep[i]) col[o++] = std::move(col[i]);
    col.resize(o);
  });
  return r;
}

}  // namespace geotrack::traffic
