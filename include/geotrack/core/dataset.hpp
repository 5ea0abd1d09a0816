// SPDX-License-Identifier: MIT
/// @file The dataset table (the geo-trax / Songdo Traffic CSV), column-oriented, values
/// unrounded (the writer in io/dataset_csv.hpp rounds). Optional column groups have a flag.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack {

inline constexpr std::int64_t kNoLane = std::numeric_limits<std::int64_t>::min();

/// One row per (frame, vehicle), in the order of the track file. NaN = empty field.
struct DatasetTable {
  std::vector<TrackId> vehicle_id;
  std::vector<std::string> timestamp;  ///< only when has_timestamp
  std::vector<FrameIndex> frame;
  std::vector<double> ortho_x, ortho_y;     ///< orthophoto px
  std::vector<double> local_x, local_y;     ///< local CRS easting / northing (m)
  std::vector<double> latitude, longitude;  ///< WGS84 (deg)
  std::vector<double> length_m, width_m;    ///< per vehicle (m)
  std::vector<ClassId> vehicle_class;
  std::vector<double> speed_kmh;           ///< smoothed speed (km/h)
  std::vector<double> accel_mps2;          ///< acceleration (m/s^2)
  std::vector<std::string> road_section;   ///< only when has_road ("" = none)
  std::vector<std::int64_t> lane;          ///< only when has_road (kNoLane = none)
  std::vector<std::uint8_t> visibility;    ///< 1 fully visible, 0 not
  std::vector<std::uint8_t> interpolated;  ///< only when has_interpolated
  /// Uncertainty (traffic/uncertainty.hpp), only when has_uncertainty: per-axis sd of the position
  /// (m), sd of the speed (km/h), of the vehicle's length and width (m).
  std::vector<double> position_sigma_m, speed_sigma_kmh, length_sigma_m, width_sigma_m;
  bool has_timestamp = false, has_road = false, has_interpolated = false, has_uncertainty = false;

  [[nodiscard]] std::size_t size() const noexcept { return vehicle_id.size(); }
  [[nodiscard]] bool empty() const noexcept { return vehicle_id.empty(); }
  /// Calls f on every column vector (present or not).
  template <class F>
  void for_each_column(F&& f) {
    f(vehicle_id), f(timestamp), f(frame), f(ortho_x), f(ortho_y), f(local_x), f(local_y), f(latitude), f(longitude);
    f(length_m), f(width_m), f(vehicle_class), f(speed_kmh), f(accel_mps2), f(road_section), f(lane), f(visibility);
    f(interpolated), f(position_sigma_m), f(speed_sigma_kmh), f(length_sigma_m), f(width_sigma_m);
  }
  void resize(std::size_t n) {
    for_each_column([n](auto& c) { c.resize(n); });
  }
};

/// Realisations of a dataset table's errors (traffic::draw_errors makes them), row-aligned with
/// the table: the error of row i in draw r is at [r * rows + i]. A drawn dataset is the table plus
/// a draw (Local_X + dx_m, Local_Y + dy_m, Vehicle_Speed + dspeed_kmh); NaN where the row has no
/// error model (no position) or no speed. float: the errors are small (12 bytes per row and draw).
struct ErrorDraws {
  std::size_t draws = 0, rows = 0;
  std::vector<float> dx_m, dy_m;  ///< position error (m)
  std::vector<float> dspeed_kmh;  ///< the speed recomputed from the drawn positions minus the row's speed (km/h)
  [[nodiscard]] std::size_t at(std::size_t draw, std::size_t row) const noexcept { return draw * rows + row; }
};

/// The names under traffic::, where they lived before core/.
namespace traffic {
using geotrack::DatasetTable;
using geotrack::ErrorDraws;
using geotrack::kNoLane;
}  // namespace traffic

}  // namespace geotrack
