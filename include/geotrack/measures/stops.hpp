// SPDX-License-Identifier: MIT
/// @file Stops: a standing-vehicle detector with hysteresis on the dataset's speed.
///
/// A vehicle is stopped from the first row whose Vehicle_Speed is below `stop_kmh` and moving
/// again from the first row above `go_kmh` (> stop_kmh: the hysteresis keeps a creeping queue one
/// stop). A stop is a transition moving -> stopped; a vehicle that is already standing at its
/// first row stands "at start" (parked, or queued when the recording began) and is not counted as
/// a stop unless asked. Rows without a speed keep the state.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include "geotrack/measures/gates.hpp"

namespace geotrack::measures {

struct StopOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0; default 29.97
  double stop_kmh = 5;            ///< below this a vehicle stops (km/h), >= 0; default 5
  double go_kmh = 10;             ///< above this it moves again (km/h), >= stop_kmh; default 10
  double min_stop_s = 1;          ///< a shorter standstill is not a stop (s), >= 0; default 1
};

inline void validate(const StopOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.stop_kmh >= 0)) throw make_error({"", 0, "stop_kmh"}, "must be >= 0", value_text(o.stop_kmh));
  if (!(o.go_kmh >= o.stop_kmh)) throw make_error({"", 0, "go_kmh"}, "must be >= stop_kmh", value_text(o.go_kmh));
  if (!(o.min_stop_s >= 0)) throw make_error({"", 0, "min_stop_s"}, "must be >= 0", value_text(o.min_stop_s));
}

/// One standstill of one vehicle.
struct VehicleStop {
  TrackId vehicle = 0;
  double start_s = 0;     ///< its first stopped row (s from frame 0)
  double end_s = 0;       ///< its first moving row again; the last row's time when it stands to the end
  Vec2 position_m{0, 0};  ///< where it stood (local CRS, its first stopped row)
  bool at_start = false;  ///< standing from the vehicle's first row (not a stop)
  bool at_end = false;    ///< still standing at its last row
  [[nodiscard]] double duration_s() const noexcept { return end_s - start_s; }
};

/// Every standstill of every vehicle, ordered by vehicle, then time.
/// @throws Error for invalid options.
[[nodiscard]] inline std::vector<VehicleStop> find_stops(const DatasetTable& d, const StopOptions& o = {}) {
  validate(o);
  std::vector<VehicleStop> out;
  const detail::VehicleRows vr = detail::vehicle_rows(d);
  for (const auto& [first, count] : vr.spans) {
    bool stopped = false, started = false;
    VehicleStop cur;
    double last_t = 0;
    const auto close = [&](double end_s, bool at_end) {
      cur.end_s = end_s, cur.at_end = at_end;
      if (cur.at_start || at_end || cur.duration_s() >= o.min_stop_s) out.push_back(cur);
    };
    for (std::size_t k = first; k < first + count; ++k) {
      const std::size_t i = vr.order[k];
      const double v = d.speed_kmh[i], t = static_cast<double>(d.frame[i]) / o.fps;
      last_t = t;
      if (!std::isfinite(v)) continue;
      if (!started) {
        started = true;
        if (v < o.stop_kmh) {
          stopped = true;
          cur = {d.vehicle_id[i], t, t, Vec2(d.local_x[i], d.local_y[i]), true, false};
        }
        continue;
      }
      if (!stopped && v < o.stop_kmh) {
        stopped = true;
        cur = {d.vehicle_id[i], t, t, Vec2(d.local_x[i], d.local_y[i]), false, false};
      } else if (stopped && v > o.go_kmh) {
        stopped = false;
        close(t, false);
      }
    }
    if (stopped) close(last_t, true);
  }
  return out;
}

}  // namespace geotrack::measures
