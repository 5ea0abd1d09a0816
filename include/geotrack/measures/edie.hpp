// SPDX-License-Identifier: MIT
/// @file Edie's generalised flow, density and space-mean speed (Edie 1963) over space-time
/// regions: a stretch [s0, s1] of a lane's centre line (local CRS, m) times an interval.
///
/// For a region of length L and duration T, with d_i the distance vehicle i travels along the
/// lane inside it and t_i the time it spends inside it: flow q = sum d_i / (L T), density
/// k = sum t_i / (L T), space-mean speed v = sum d_i / sum t_i. A vehicle is on a lane while its
/// position lies within the lane's half width of the centre line and it drives along it (heading
/// within `heading_tolerance_deg`, any direction below `slow_kmh`; the nearest such lane when two
/// hold it); each step between two consecutive rows on the lane is split
/// exactly (linear in time) at the region's ends and at the interval boundaries. Per section, the
/// lanes' sums divide by the section's length (the longest lane's region), not by each lane's.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "geotrack/core/affine.hpp"
#include "geotrack/measures/gates.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::measures {

/// One lane stretch: its centre line in the direction of travel (local m) and its extent.
struct EdieRegion {
  std::string name;     ///< e.g. "W_in:1"
  std::string section;  ///< regions of one section are summed per section
  std::vector<Vec2> centre_m;
  double half_width_m = 1.6;
  double s0_m = 0, s1_m = 0;  ///< the stretch along the centre line (m), s1 > s0
};

struct EdieOptions {
  double fps = 30000.0 / 1001.0;      ///< frame rate of the dataset (frames/s), > 0; default 29.97
  double bin_s = 60;                  ///< interval (s), > 0; default 60
  double heading_tolerance_deg = 45;  ///< a step more than this off the lane's direction is not on it (deg)
  /// Below this Vehicle_Speed (km/h) a step counts on the lane whatever its direction (a queue's
  /// position noise goes every way); default 10.
  double slow_kmh = 10;
};

inline void validate(const EdieOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.bin_s > 0) || !std::isfinite(o.bin_s)) throw make_error({"", 0, "bin_s"}, "must be > 0", value_text(o.bin_s));
  if (!(o.heading_tolerance_deg > 0 && o.heading_tolerance_deg < 90))
    throw make_error({"", 0, "heading_tolerance_deg"}, "must be in (0, 90)", value_text(o.heading_tolerance_deg));
}

/// Edie's measures of one region (or section) and interval.
struct EdieCell {
  std::string name;          ///< the region's (or the section's) name
  std::size_t interval = 0;  ///< [k bin, (k+1) bin) from frame 0
  double length_m = 0, duration_s = 0;
  double distance_m = 0;  ///< sum d_i
  double time_s = 0;      ///< sum t_i
  std::size_t vehicles = 0;
  [[nodiscard]] double area() const noexcept { return length_m * duration_s; }
  [[nodiscard]] double flow_veh_h() const noexcept { return distance_m / area() * 3600; }
  [[nodiscard]] double density_veh_km() const noexcept { return time_s / area() * 1000; }
  [[nodiscard]] double speed_kmh() const noexcept {
    return time_s > 0 ? distance_m / time_s * 3.6 : std::numeric_limits<double>::quiet_NaN();
  }
};

/// Edie's measures per region and interval (region-major: region r's interval k at r x intervals
/// + k), for every interval from frame 0 to the dataset's last frame; regions with no vehicle in an
/// interval give zeros.
/// @throws Error for invalid options or a region shorter than 0.
[[nodiscard]] inline std::vector<EdieCell> edie(const DatasetTable& d, const std::vector<EdieRegion>& regions,
                                                const EdieOptions& o = {}) {
  validate(o);
  for (const EdieRegion& r : regions)
    if (!(r.s1_m > r.s0_m) || r.centre_m.size() < 2)
      throw make_error({"", 0, "region"}, "needs a centre line and s1 > s0", r.name);
  double last_frame = 0;
  for (FrameIndex f : d.frame) last_frame = std::max(last_frame, static_cast<double>(f));
  const auto bins = static_cast<std::size_t>(std::floor(last_frame / o.fps / o.bin_s)) + 1;
  std::vector<std::array<double, 4>> box;  // x0, y0, x1, y1 of each centre line, grown by its half width
  for (const EdieRegion& r : regions) {
    std::array<double, 4> b{1e300, 1e300, -1e300, -1e300};
    for (const Vec2& p : r.centre_m)
      b = {std::min(b[0], p.x()), std::min(b[1], p.y()), std::max(b[2], p.x()), std::max(b[3], p.y())};
    box.push_back({b[0] - r.half_width_m, b[1] - r.half_width_m, b[2] + r.half_width_m, b[3] + r.half_width_m});
  }
  std::vector<EdieCell> cells(regions.size() * bins);
  std::vector<std::vector<TrackId>> seen(cells.size());
  for (std::size_t r = 0; r < regions.size(); ++r)
    for (std::size_t k = 0; k < bins; ++k) {
      EdieCell& c = cells[r * bins + k];
      c.name = regions[r].name, c.interval = k, c.length_m = regions[r].s1_m - regions[r].s0_m;
      c.duration_s = std::min(o.bin_s, (last_frame + 1) / o.fps - static_cast<double>(k) * o.bin_s);
    }
  const double cos_tol = std::cos(o.heading_tolerance_deg * std::numbers::pi / 180);
  const detail::VehicleRows vr = detail::vehicle_rows(d);
  for (const auto& [first, count] : vr.spans)
    for (std::size_t k = first + 1; k < first + count; ++k) {
      const std::size_t a = vr.order[k - 1], b = vr.order[k];
      const Vec2 pa(d.local_x[a], d.local_y[a]), pb(d.local_x[b], d.local_y[b]);
      if (!pa.allFinite() || !pb.allFinite()) continue;
      const double ta = static_cast<double>(d.frame[a]) / o.fps, tb = static_cast<double>(d.frame[b]) / o.fps;
      if (!(tb > ta)) continue;
      // the nearest region whose half width holds both rows and that the step drives along
      const double v_kmh = std::isfinite(d.speed_kmh[a]) ? d.speed_kmh[a] : (pb - pa).norm() / (tb - ta) * 3.6;
      const bool slow = v_kmh < o.slow_kmh;
      std::size_t r = regions.size();
      double best = std::numeric_limits<double>::infinity(), sa = 0, sb = 0;
      for (std::size_t q = 0; q < regions.size(); ++q) {
        const auto& bq = box[q];
        if (pa.x() < bq[0] || pa.y() < bq[1] || pa.x() > bq[2] || pa.y() > bq[3]) continue;
        // the feet on the centre line extended straight beyond its ends
        const auto fa = traffic::detail::project_onto(regions[q].centre_m, pa);
        const auto fb = traffic::detail::project_onto(regions[q].centre_m, pb);
        const double xa = fa.s, xb = fb.s;
        const double off = std::max(fa.distance, fb.distance), step = (pb - pa).norm();
        if (off > regions[q].half_width_m || off >= best) continue;
        // not along the lane (or backwards); a slow or standing vehicle's position noise is on it
        if (!slow && xb - xa < cos_tol * step) continue;
        best = off, r = q, sa = xa, sb = xb;
      }
      if (r < regions.size()) {
        const EdieRegion& reg = regions[r];
        const double ds = sb - sa;
        // the part of the step inside [s0, s1] (linear in time), then split at interval boundaries
        double u0 = 0, u1 = 1;
        if (ds > 0) {
          u0 = std::max(0.0, (reg.s0_m - sa) / ds), u1 = std::min(1.0, (reg.s1_m - sa) / ds);
        } else if (sa < reg.s0_m || sa > reg.s1_m) {
          continue;  // standing outside the stretch
        }
        if (!(u1 > u0)) continue;
        double t = ta + u0 * (tb - ta);
        const double t_end = ta + u1 * (tb - ta);
        while (t < t_end) {
          const auto bin = static_cast<std::size_t>(std::floor(t / o.bin_s));
          if (bin >= bins) break;
          const double t_next = std::min(t_end, static_cast<double>(bin + 1) * o.bin_s);
          EdieCell& c = cells[r * bins + bin];
          c.time_s += t_next - t;
          c.distance_m += ds * (t_next - t) / (tb - ta);
          auto& v = seen[r * bins + bin];
          if (v.empty() || v.back() != d.vehicle_id[b]) v.push_back(d.vehicle_id[b]);
          t = t_next;
        }
      }
    }
  for (std::size_t i = 0; i < cells.size(); ++i) cells[i].vehicles = seen[i].size();
  return cells;
}

/// Edie's measures per section from those of its lanes (edie on `regions`): the lanes' sums over
/// the section's length (its longest region), not each lane's; Vehicles sums the lanes' (a vehicle
/// that changes lane in an interval counts in both).
[[nodiscard]] inline std::vector<EdieCell> section_cells(const std::vector<EdieRegion>& regions,
                                                         const std::vector<EdieCell>& lane_cells) {
  std::vector<EdieCell> out;
  if (regions.empty()) return out;
  const std::size_t bins = lane_cells.size() / regions.size();
  std::map<std::string, std::vector<std::size_t>> by_section;
  for (std::size_t r = 0; r < regions.size(); ++r) by_section[regions[r].section].push_back(r);
  for (const auto& [sec, rs] : by_section)
    for (std::size_t k = 0; k < bins; ++k) {
      EdieCell c;
      c.name = sec, c.interval = k, c.duration_s = lane_cells[rs.front() * bins + k].duration_s;
      for (std::size_t r : rs) {
        const EdieCell& x = lane_cells[r * bins + k];
        c.length_m = std::max(c.length_m, x.length_m), c.distance_m += x.distance_m, c.time_s += x.time_s;
        c.vehicles += x.vehicles;
      }
      out.push_back(c);
    }
  return out;
}

/// One region per derived lane (traffic::derive_lanes on the same dataset): its whole centre line
/// in the local CRS, its half width, named `<section>:<lane>`.
/// @throws Error when the dataset has no Local_X/Y to place the lanes.
[[nodiscard]] inline std::vector<EdieRegion> regions_from_lanes(const traffic::LaneDerivation& lanes,
                                                                const DatasetTable& d) {
  const AffineFit to_local = fit_affine(d.ortho_x, d.ortho_y, d.local_x, d.local_y);
  if (!to_local.ok) throw make_error({"", 0, "Local_X"}, "the dataset has no Local_X/Y to place the lanes");
  std::vector<EdieRegion> out;
  for (const auto& l : lanes.lanes) {
    if (l.centre_px.size() < 2) continue;
    EdieRegion r;
    r.name = l.section + ":" + std::to_string(l.number), r.section = l.section;
    for (const Vec2& p : l.centre_px) r.centre_m.push_back(to_local(p));
    r.half_width_m = l.width_px * to_local.scale() / 2;
    for (std::size_t i = 1; i < r.centre_m.size(); ++i) r.s1_m += (r.centre_m[i] - r.centre_m[i - 1]).norm();
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace geotrack::measures
