// SPDX-License-Identifier: MIT
/// @file Automatic hover segmentation from a flight log (beyond the paper, which cut by hand
/// because DJI logs lack yaw): stable hovering segments = the drone holds its position and altitude
/// and the camera keeps its focal length for at least a minimum duration.
///
/// Method: positions become east/north metres; a centred window of `window_s` gives horizontal and
/// vertical speeds robust to the log's coordinate quantisation (5 decimals ~ 1.1 m); frames below
/// both speed limits with the focal length of their neighbours are "still"; runs of still frames
/// shorter than `min_gap_s` of motion between them are joined; each run is then trimmed to its
/// stable core (every position within `radius_m` of the run's median, altitude within
/// `max_alt_range_m`), and runs of at least `min_duration_s` are kept.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/local_frame.hpp"

namespace geotrack::wrangling {

struct HoverOptions {
  double fps = 30000.0 / 1001.0;  ///< video frame rate (frames/s)
  double window_s = 3.0;          ///< speed estimation window (s), centred
  double max_speed_mps = 1.0;     ///< horizontal speed limit of a hover (m/s)
  double max_vspeed_mps = 0.5;    ///< vertical speed limit of a hover (m/s)
  double radius_m = 10.0;         ///< all hover positions within this distance of its median (m)
  double max_alt_range_m = 3.0;   ///< altitude spread (max - min) allowed in a hover (m)
  double min_duration_s = 10.0;   ///< shortest hover kept (s)
  double min_gap_s = 0.5;         ///< motion shorter than this does not split a hover (s)
};

inline void validate(const HoverOptions& o) {
  auto bad = [](const char* field, double v) { return make_error({"", 0, field}, "must be positive", value_text(v)); };
  if (!(o.fps > 0)) throw bad("fps", o.fps);
  if (!(o.window_s > 0)) throw bad("window_s", o.window_s);
  if (!(o.max_speed_mps > 0)) throw bad("max_speed_mps", o.max_speed_mps);
  if (!(o.max_vspeed_mps > 0)) throw bad("max_vspeed_mps", o.max_vspeed_mps);
  if (!(o.radius_m > 0)) throw bad("radius_m", o.radius_m);
  if (!(o.max_alt_range_m > 0)) throw bad("max_alt_range_m", o.max_alt_range_m);
  if (!(o.min_duration_s > 0)) throw bad("min_duration_s", o.min_duration_s);
}

/// A proposed hover, frames 0-based inclusive, with its stability figures.
struct HoverSegment {
  FrameIndex first_frame = 0;
  FrameIndex last_frame = 0;
  double duration_s = 0;
  double max_offset_m = 0;                     ///< largest distance from the segment's median position (m)
  double alt_range_m = 0;                      ///< altitude max - min (m)
  double lat_deg = 0, lon_deg = 0, alt_m = 0;  ///< median position
};

namespace detail {
inline double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace detail

/// Proposes stable hovering segments. Records without a position are treated as motion.
/// @throws Error for invalid options.
[[nodiscard]] inline std::vector<HoverSegment> find_hover_segments(const io::FlightLog& log,
                                                                   const HoverOptions& opt = {}) {
  validate(opt);
  std::vector<HoverSegment> out;
  const std::size_t n = log.size();
  if (n == 0) return out;
  std::optional<LocalFrame> frame;
  for (const auto& r : log)
    if (r.latitude && r.longitude) {
      frame.emplace(*r.latitude, *r.longitude);
      break;
    }
  if (!frame) return out;
  std::vector<Vec2> pos(n, Vec2::Zero());
  std::vector<double> alt(n, 0.0);
  std::vector<char> valid(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = log[i];
    if (!r.latitude || !r.longitude) continue;
    pos[i] = frame->to_local(*r.latitude, *r.longitude);
    alt[i] = r.rel_alt ? *r.rel_alt : (r.abs_alt ? *r.abs_alt : 0.0);
    valid[i] = 1;
  }
  // Still frames: centred-window speeds, constant focal length around the frame.
  const auto half = static_cast<std::ptrdiff_t>(std::max(1.0, std::round(opt.window_s * opt.fps / 2)));
  std::vector<char> still(n, 0);
  const auto sn = static_cast<std::ptrdiff_t>(n);
  for (std::ptrdiff_t i = 0; i < sn; ++i) {
    const std::ptrdiff_t a = std::max<std::ptrdiff_t>(0, i - half), b = std::min(sn - 1, i + half);
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b), ui = static_cast<std::size_t>(i);
    if (!valid[ui] || !valid[ua] || !valid[ub] || b == a) continue;
    const double dt = static_cast<double>(log[ub].frame - log[ua].frame) / opt.fps;
    if (dt <= 0) continue;
    const double v = (pos[ub] - pos[ua]).norm() / dt, vz = std::abs(alt[ub] - alt[ua]) / dt;
    const bool focal_ok = log[ua].focal_len == log[ub].focal_len;
    still[ui] = v <= opt.max_speed_mps && vz <= opt.max_vspeed_mps && focal_ok;
  }
  // Runs of still frames, joining short interruptions; a focal change always splits.
  const auto min_gap = static_cast<std::size_t>(std::round(opt.min_gap_s * opt.fps));
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < n;) {
    if (!still[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n && still[j + 1]) ++j;
    if (!runs.empty() && i - runs.back().second - 1 <= min_gap && log[runs.back().second].focal_len == log[i].focal_len)
      runs.back().second = j;
    else
      runs.emplace_back(i, j);
    i = j + 1;
  }
  for (auto [a, b] : runs) {
    // Trim to the stable core: drop ends farther than radius from the median, or off in altitude.
    for (int pass = 0; pass < 3 && a <= b; ++pass) {
      std::vector<double> xs, ys, zs;
      for (std::size_t i = a; i <= b; ++i) xs.push_back(pos[i].x()), ys.push_back(pos[i].y()), zs.push_back(alt[i]);
      const Vec2 med(detail::median_of(xs), detail::median_of(ys));
      const double zmed = detail::median_of(zs);
      auto ok = [&](std::size_t i) {
        return (pos[i] - med).norm() <= opt.radius_m && std::abs(alt[i] - zmed) <= opt.max_alt_range_m / 2;
      };
      while (a <= b && !ok(a)) ++a;
      while (b > a && !ok(b)) --b;
    }
    if (a > b) continue;
    const double dur = static_cast<double>(log[b].frame - log[a].frame + 1) / opt.fps;
    if (dur < opt.min_duration_s) continue;
    HoverSegment s;
    s.first_frame = log[a].frame;
    s.last_frame = log[b].frame;
    s.duration_s = dur;
    std::vector<double> xs, ys, zs, lats, lons;
    for (std::size_t i = a; i <= b; ++i) {
      xs.push_back(pos[i].x()), ys.push_back(pos[i].y()), zs.push_back(alt[i]);
      lats.push_back(*log[i].latitude), lons.push_back(*log[i].longitude);
    }
    const Vec2 med(detail::median_of(xs), detail::median_of(ys));
    double zmin = zs.front(), zmax = zs.front();
    for (std::size_t k = 0; k < xs.size(); ++k) {
      s.max_offset_m = std::max(s.max_offset_m, (Vec2(xs[k], ys[k]) - med).norm());
      zmin = std::min(zmin, zs[k]), zmax = std::max(zmax, zs[k]);
    }
    s.alt_range_m = zmax - zmin;
    s.lat_deg = detail::median_of(lats), s.lon_deg = detail::median_of(lons), s.alt_m = detail::median_of(zs);
    out.push_back(s);
  }
  return out;
}

}  // namespace geotrack::wrangling
