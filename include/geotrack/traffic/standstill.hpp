// SPDX-License-Identifier: MIT
/// @file Standing vehicles read 0 km/h: a standstill detector on the positions, with hysteresis.
///
/// The dataset's speed is the smoothed |diff(position)| * fps (kinematics.hpp), the magnitude of a
/// noisy vector: for a vehicle that stands it is the magnitude of the position noise, a positive
/// bias of a few km/h (docs/accuracy.md). The detector looks at the displacement instead: at each
/// usable row, the mean position of the rows in the half window after it minus that of the half
/// window before it (both including the row), over the difference of their mean times. Averaging
/// cancels the noise that |diff| rectifies: the window speed of a standing vehicle is a fraction of
/// a km/h. A vehicle stands from the first row whose window speed is below `stop_kmh` and moves
/// again from the first row above `go_kmh`; its standing rows get speed 0 and acceleration 0.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/traffic/row_order.hpp"

namespace geotrack::traffic {

/// The detector's options (the frame rate is the dataset's, an argument of the functions).
struct StandstillOptions {
  double window_s = 1;  ///< span of the two half windows together (s), > 0; default 1
  double stop_kmh = 1;  ///< window speed below which the vehicle stands (km/h), > 0; default 1
  double go_kmh = 2;    ///< window speed above which it moves again (km/h), >= stop_kmh; default 2
};

inline void validate(const StandstillOptions& o) {
  if (!(o.window_s > 0) || !std::isfinite(o.window_s))
    throw make_error({"", 0, "window_s"}, "must be > 0", value_text(o.window_s));
  if (!(o.stop_kmh > 0) || !std::isfinite(o.stop_kmh))
    throw make_error({"", 0, "stop_kmh"}, "must be > 0", value_text(o.stop_kmh));
  if (!(o.go_kmh >= o.stop_kmh) || !std::isfinite(o.go_kmh))
    throw make_error({"", 0, "go_kmh"}, "must be >= stop_kmh", value_text(o.go_kmh));
}

/// The standing rows of one track (1 = standing), from its usable rows: strictly increasing
/// frames, finite positions (m). A row whose half windows leave less than a quarter of the window
/// between their mean times (a track of a few rows, a gap) keeps the state before it; the state
/// starts as "moving". `fps` > 0 (the caller checks it). O(n).
[[nodiscard]] inline std::vector<std::uint8_t> standing_rows(std::span<const FrameIndex> frame,
                                                             std::span<const double> x, std::span<const double> y,
                                                             double fps, const StandstillOptions& o = {}) {
  const std::size_t n = frame.size();
  std::vector<std::uint8_t> out(n, 0);
  if (n < 2) return out;
  // prefix sums of frame, x, y relative to the first row (exact enough: positions in metres)
  std::vector<double> sf(n + 1, 0), sx(n + 1, 0), sy(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    sf[i + 1] = sf[i] + static_cast<double>(frame[i] - frame[0]);
    sx[i + 1] = sx[i] + (x[i] - x[0]), sy[i + 1] = sy[i] + (y[i] - y[0]);
  }
  const double half = o.window_s * fps / 2;  // frames
  const double stop = o.stop_kmh / 3.6, go = o.go_kmh / 3.6;
  bool standing = false;
  std::size_t lo = 0, hi = 0;  // rows [lo, i] are within half before, [i, hi) within half after
  for (std::size_t i = 0; i < n; ++i) {
    const auto f = static_cast<double>(frame[i]);
    while (static_cast<double>(frame[lo]) < f - half) ++lo;
    if (hi < i + 1) hi = i + 1;
    while (hi < n && static_cast<double>(frame[hi]) <= f + half) ++hi;
    const auto nb = static_cast<double>(i + 1 - lo), na = static_cast<double>(hi - i);
    const double dt = ((sf[hi] - sf[i]) / na - (sf[i + 1] - sf[lo]) / nb) / fps;  // s
    if (dt >= o.window_s / 4) {
      const double dx = (sx[hi] - sx[i]) / na - (sx[i + 1] - sx[lo]) / nb;
      const double dy = (sy[hi] - sy[i]) / na - (sy[i + 1] - sy[lo]) / nb;
      const double v = std::hypot(dx, dy) / dt;  // m/s
      if (!standing && v < stop)
        standing = true;
      else if (standing && v > go)
        standing = false;
    }
    out[i] = standing ? 1 : 0;
  }
  return out;
}

/// Sets Vehicle_Speed and Vehicle_Acceleration to 0 on the standing rows of every vehicle
/// (standing_rows on its usable rows: visible, not interpolated, finite position, first row of a
/// duplicated frame); the other rows keep theirs. Idempotent: the detector reads positions only.
/// @return the rows set to 0. @throws Error for invalid options. O(n) in the rows (dense IDs).
inline std::size_t zero_standing_speeds(DatasetTable& d, double fps, const StandstillOptions& o = {}) {
  validate(o);
  if (!(fps > 0) || !std::isfinite(fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(fps));
  const std::size_t n = d.size();
  const std::vector<std::size_t> order = detail::id_frame_order(d.vehicle_id, d.frame);
  std::vector<FrameIndex> fr;
  std::vector<double> xs, ys;
  std::vector<std::size_t> rows;
  std::size_t zeroed = 0;
  for (std::size_t s = 0; s < n;) {
    std::size_t e = s;
    while (e < n && d.vehicle_id[order[e]] == d.vehicle_id[order[s]]) ++e;
    fr.clear(), xs.clear(), ys.clear(), rows.clear();
    for (std::size_t k = s; k < e; ++k) {
      const std::size_t i = order[k];
      if (!d.visibility[i] || (d.has_interpolated && d.interpolated[i])) continue;
      if (!std::isfinite(d.local_x[i]) || !std::isfinite(d.local_y[i])) continue;
      if (!fr.empty() && fr.back() == d.frame[i]) continue;
      fr.push_back(d.frame[i]), xs.push_back(d.local_x[i]), ys.push_back(d.local_y[i]), rows.push_back(i);
    }
    const auto standing = standing_rows(fr, xs, ys, fps, o);
    for (std::size_t k = 0; k < rows.size(); ++k)
      if (standing[k] && std::isfinite(d.speed_kmh[rows[k]])) {
        d.speed_kmh[rows[k]] = 0, ++zeroed;
        if (std::isfinite(d.accel_mps2[rows[k]])) d.accel_mps2[rows[k]] = 0;
      }
    s = e;
  }
  return zeroed;
}

}  // namespace geotrack::traffic
