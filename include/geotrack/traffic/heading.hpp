// SPDX-License-Identifier: MIT
/// @file Velocity vector, acceleration vector and heading per dataset row, from the smoothed
/// velocity (the speed's recipe of paper Appendix B applied per axis): per vehicle, on the usable
/// (visible, non-interpolated, finite) rows, missing frames linearly filled, v = diff * fps per axis
/// smoothed by a `smoothing::Smoother`, a = diff(smoothed v) * fps. The heading is the direction of
/// the smoothed velocity, held while the vehicle stands still (docs/exports.md, "Heading").
///
/// Conventions: positions are the local CRS (Local_X easting, Local_Y northing, metres); the
/// heading is the math angle in that CRS, degrees in (-180, 180], 0 = +x (east), counter-clockwise
/// positive (90 = north). `sumo_angle_deg` converts it to SUMO's navigational angle (0 = north,
/// clockwise, [0, 360)), `positive_heading_deg` to [0, 360) (the LevelX datasets' range).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/traffic/concepts.hpp"
#include "geotrack/traffic/smoothing.hpp"

namespace geotrack::traffic {

/// Options of the motion estimate; the defaults are the speed's (KinematicsOptions, Appendix B).
struct HeadingOptions {
  double fps = 29.97002997;  ///< video frame rate (frames/s), > 0 (the sample's 30000/1001)
  std::size_t min_rows = 3;  ///< fewer usable rows -> no velocity for the vehicle (>= 2)
  /// Below this smoothed speed (m/s, >= 0; default 0.5 = 1.8 km/h) the vehicle counts as
  /// standing still and its heading is held from the last row where it moved.
  double standstill_mps = 0.5;
};
inline void validate(const HeadingOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", std::to_string(o.fps));
  if (o.min_rows < 2) throw make_error({"", 0, "min_rows"}, "must be >= 2", std::to_string(o.min_rows));
  if (!(o.standstill_mps >= 0) || !std::isfinite(o.standstill_mps))
    throw make_error({"", 0, "standstill_mps"}, "must be >= 0", std::to_string(o.standstill_mps));
}

/// The math angle (deg, (-180, 180], 0 = +x, counter-clockwise) of a direction (dx, dy).
[[nodiscard]] inline double heading_deg(double dx, double dy) noexcept { return std::atan2(dy, dx) * (180.0 / M_PI); }
/// Math angle (deg) -> SUMO's angle: 0 = north, clockwise, in [0, 360). NaN stays NaN.
[[nodiscard]] inline double sumo_angle_deg(double math_deg) noexcept {
  double a = std::fmod(90.0 - math_deg, 360.0);
  if (a < 0) a += 360.0;
  return a >= 360.0 ? 0.0 : a;
}
/// Math angle (deg) -> the same angle in [0, 360). NaN stays NaN.
[[nodiscard]] inline double positive_heading_deg(double math_deg) noexcept {
  double a = std::fmod(math_deg, 360.0);
  if (a < 0) a += 360.0;
  return a >= 360.0 ? 0.0 : a;
}

/// Per-row motion of a dataset (same order and size as the table). NaN where undefined: the
/// velocity on the first usable row of a vehicle and on rows that are not usable (not visible,
/// interpolated, no position), the acceleration also on the second usable row; everything for a
/// vehicle with fewer than `min_rows` usable rows. The heading is defined on every row of a
/// vehicle that moved at least once (held before its first and after its last moving row, and
/// across unusable rows); NaN for a vehicle that never moved.
struct DatasetMotion {
  std::vector<double> vx_mps, vy_mps;         ///< smoothed velocity, local CRS axes (m/s)
  std::vector<double> ax_mps2, ay_mps2;       ///< acceleration, local CRS axes (m/s^2)
  std::vector<double> heading_deg;            ///< math angle in the local CRS (deg, (-180, 180])
  std::size_t vehicles = 0, never_moved = 0;  ///< vehicles seen; of them, without any heading
  Status status = Status::ok;                 ///< empty_input for an empty table
  [[nodiscard]] std::size_t size() const noexcept { return heading_deg.size(); }
};

namespace detail {
/// Row indices grouped by vehicle (ascending id), each vehicle's rows by frame (stable).
[[nodiscard]] inline std::vector<std::size_t> rows_by_vehicle(std::span<const TrackId> id,
                                                              std::span<const FrameIndex> frame) {
  std::vector<std::size_t> order(id.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return id[a] != id[b] ? id[a] < id[b] : frame[a] < frame[b]; });
  return order;
}
}  // namespace detail

/// Computes the motion of every row of `d` (rows in any order; vehicles by Vehicle_ID).
/// @tparam S the smoother of the velocity components (default the paper's Gaussian, sigma 14)
/// @throws Error for invalid options. O(n log n) in the rows; single-threaded.
template <smoothing::Smoother S = smoothing::Gaussian>
[[nodiscard]] DatasetMotion dataset_motion(const DatasetTable& d, const HeadingOptions& o = {},
                                           const S& smoother = S{}) {
  validate(o);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = d.size();
  DatasetMotion m;
  m.vx_mps.assign(n, nan), m.vy_mps.assign(n, nan), m.ax_mps2.assign(n, nan), m.ay_mps2.assign(n, nan);
  m.heading_deg.assign(n, nan);
  if (n == 0) {
    m.status = Status::empty_input;
    return m;
  }
  const auto order = detail::rows_by_vehicle(d.vehicle_id, d.frame);
  std::vector<std::size_t> rows;  // usable rows of one vehicle, by frame
  std::vector<double> xx, yy, vx, vy, sx, sy;
  for (std::size_t s = 0; s < n;) {
    std::size_t e = s;
    while (e < n && d.vehicle_id[order[e]] == d.vehicle_id[order[s]]) ++e;
    ++m.vehicles;
    rows.clear();
    for (std::size_t k = s; k < e; ++k) {
      const std::size_t i = order[k];
      const bool usable = (d.visibility.empty() || d.visibility[i]) && (d.interpolated.empty() || !d.interpolated[i]) &&
                          std::isfinite(d.local_x[i]) && std::isfinite(d.local_y[i]);
      if (!usable || (!rows.empty() && d.frame[rows.back()] == d.frame[i])) continue;  // duplicate frame: first wins
      rows.push_back(i);
    }
    if (rows.size() >= o.min_rows) {
      const FrameIndex f0 = d.frame[rows.front()];
      const auto len = static_cast<std::size_t>(d.frame[rows.back()] - f0 + 1);
      xx.resize(len), yy.resize(len);
      for (std::size_t r = 0; r + 1 < rows.size(); ++r) {  // np.interp between known frames
        const auto a = static_cast<std::size_t>(d.frame[rows[r]] - f0),
                   b = static_cast<std::size_t>(d.frame[rows[r + 1]] - f0);
        const double x0 = d.local_x[rows[r]], y0 = d.local_y[rows[r]];
        const double span = static_cast<double>(b - a);
        const double gx = (d.local_x[rows[r + 1]] - x0) / span, gy = (d.local_y[rows[r + 1]] - y0) / span;
        xx[a] = x0, yy[a] = y0;
        for (std::size_t k = a + 1; k < b; ++k)
          xx[k] = gx * static_cast<double>(k - a) + x0, yy[k] = gy * static_cast<double>(k - a) + y0;
      }
      xx[len - 1] = d.local_x[rows.back()], yy[len - 1] = d.local_y[rows.back()];
      vx.resize(len - 1), vy.resize(len - 1), sx.resize(len - 1), sy.resize(len - 1);
      for (std::size_t k = 0; k + 1 < len; ++k)
        vx[k] = (xx[k + 1] - xx[k]) * o.fps, vy[k] = (yy[k + 1] - yy[k]) * o.fps;
      smoother(std::span<const double>(vx), std::span<double>(sx));
      smoother(std::span<const double>(vy), std::span<double>(sy));
      for (std::size_t r = 1; r < rows.size(); ++r) {
        const auto k = static_cast<std::size_t>(d.frame[rows[r]] - f0);  // velocity index k-1, acceleration k-2
        const std::size_t i = rows[r];
        m.vx_mps[i] = sx[k - 1], m.vy_mps[i] = sy[k - 1];
        if (k >= 2) m.ax_mps2[i] = (sx[k - 1] - sx[k - 2]) * o.fps, m.ay_mps2[i] = (sy[k - 1] - sy[k - 2]) * o.fps;
        if (std::hypot(sx[k - 1], sy[k - 1]) >= o.standstill_mps && std::hypot(sx[k - 1], sy[k - 1]) > 0)
          m.heading_deg[i] = heading_deg(sx[k - 1], sy[k - 1]);
      }
    }
    // Hold: forward over standstill and unusable rows, then backward before the first moving row.
    double held = nan;
    for (std::size_t k = s; k < e; ++k) {
      double& h = m.heading_deg[order[k]];
      if (std::isnan(h))
        h = held;
      else
        held = h;
    }
    if (std::isnan(held)) ++m.never_moved;
    held = nan;
    for (std::size_t k = e; k-- > s;) {
      double& h = m.heading_deg[order[k]];
      if (std::isnan(h))
        h = held;
      else
        held = h;
    }
    s = e;
  }
  return m;
}

}  // namespace geotrack::traffic
