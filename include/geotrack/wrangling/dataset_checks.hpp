// SPDX-License-Identifier: MIT
/// @file Dataset checks after extraction (paper Appendix C): speed and acceleration outliers per
/// class, tracks that jump (implied speed between consecutive rows), duplicate rows of a vehicle,
/// and the trace from an aggregated vehicle ID back to its source clip and original ID.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/csv_table.hpp"
#include "geotrack/wrangling/findings.hpp"

namespace geotrack::wrangling {

/// Per-class plausibility limits. Classes: 0 car, 1 bus, 2 truck, 3 motorcycle (Songdo).
struct DatasetCheckOptions {
  std::array<double, 4> max_speed_kmh = {130.0, 100.0, 110.0, 140.0};  ///< per class (km/h)
  std::array<double, 4> max_abs_accel = {8.0, 4.0, 5.0, 9.0};          ///< per class (m/s^2)
  double max_implied_speed_kmh = 200.0;  ///< consecutive-row displacement / time above this = a jump (km/h)
  double fps = 30000.0 / 1001.0;         ///< frames/s, for rows timed by Frame_Number
};

/// The columns the checks read (spans into caller-owned storage; NaN = empty).
struct DatasetColumns {
  std::span<const std::int64_t> vehicle_id;
  std::span<const double> time_s;  ///< seconds (Frame_Number / fps, or Local_Time)
  std::span<const std::int64_t> vehicle_class;
  std::span<const double> speed_kmh;   ///< may be empty: speed checks skipped
  std::span<const double> accel_mps2;  ///< may be empty
  std::span<const double> x_m, y_m;    ///< local coordinates (m)
};

[[nodiscard]] inline Findings check_dataset(const DatasetColumns& d, const DatasetCheckOptions& opt = {}) {
  Findings out;
  const std::size_t n = d.vehicle_id.size();
  auto cls_index = [&](std::size_t i) { return std::clamp<std::int64_t>(d.vehicle_class[i], 0, 3); };
  auto fmt = [](const char* f, double a, double b) {
    char buf[160];
    std::snprintf(buf, sizeof buf, f, a, b);
    return std::string(buf);
  };
  // Rows of each vehicle in time order.
  std::map<std::int64_t, std::vector<std::size_t>> rows;
  for (std::size_t i = 0; i < n; ++i) rows[d.vehicle_id[i]].push_back(i);
  for (auto& [id, r] : rows) {
    std::stable_sort(r.begin(), r.end(), [&](std::size_t a, std::size_t b) { return d.time_s[a] < d.time_s[b]; });
    double worst_v = 0, worst_a = 0, worst_jump = 0;
    std::size_t dup = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const std::size_t i = r[k];
      const auto c = static_cast<std::size_t>(cls_index(i));
      if (!d.speed_kmh.empty() && std::isfinite(d.speed_kmh[i]) && d.speed_kmh[i] > opt.max_speed_kmh[c])
        worst_v = std::max(worst_v, d.speed_kmh[i]);
      if (!d.accel_mps2.empty() && std::isfinite(d.accel_mps2[i]) && std::abs(d.accel_mps2[i]) > opt.max_abs_accel[c])
        worst_a = std::max(worst_a, std::abs(d.accel_mps2[i]));
      if (k == 0) continue;
      const std::size_t p = r[k - 1];
      const double dt = d.time_s[i] - d.time_s[p];
      if (dt <= 0) {
        ++dup;
        continue;
      }
      const double v = std::hypot(d.x_m[i] - d.x_m[p], d.y_m[i] - d.y_m[p]) / dt * 3.6;
      if (std::isfinite(v) && v > opt.max_implied_speed_kmh) worst_jump = std::max(worst_jump, v);
    }
    const auto c = static_cast<std::size_t>(cls_index(r.front()));
    if (worst_v > 0)
      out.push_back({"speed_outlier", Severity::warning, -1, -1, id,
                     fmt("speed up to %.1f km/h (limit %.0f km/h for its class)", worst_v, opt.max_speed_kmh[c])});
    if (worst_a > 0)
      out.push_back({"acceleration_outlier", Severity::warning, -1, -1, id,
                     fmt("|acceleration| up to %.2f m/s^2 (limit %.1f)", worst_a, opt.max_abs_accel[c])});
    if (worst_jump > 0)
      out.push_back({"track_jump", Severity::error, -1, -1, id,
                     fmt("implied speed %.0f km/h between consecutive rows (limit %.0f)", worst_jump,
                         opt.max_implied_speed_kmh)});
    if (dup > 0)
      out.push_back({"duplicate_rows", Severity::error, -1, -1, id,
                     std::to_string(dup) + " rows repeat an earlier time of the same vehicle"});
  }
  return out;
}

/// Where an aggregated vehicle came from.
struct VehicleOrigin {
  std::int64_t aggregated_id = 0;
  std::string source;            ///< source clip (dataset CSV) name
  std::int64_t original_id = 0;  ///< the ID in that clip
};

/// Looks up an aggregated vehicle in an ID map (`Vehicle_ID,Source,Original_ID` CSV written by
/// `geotrack aggregate`). @throws Error when the map lacks the columns.
[[nodiscard]] inline std::optional<VehicleOrigin> trace_vehicle(const io::CsvTable& id_map,
                                                                std::int64_t aggregated_id) {
  const auto ids = id_map.integers("Vehicle_ID");
  const auto orig = id_map.integers("Original_ID");
  const std::size_t src = id_map.require("Source");
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (ids[i] == aggregated_id) return VehicleOrigin{aggregated_id, id_map.text(i, src), orig[i]};
  return std::nullopt;
}

}  // namespace geotrack::wrangling
