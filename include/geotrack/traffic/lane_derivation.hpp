// SPDX-License-Identifier: MIT
/// @file Lanes, sections, the intersection area, stop lines and turning movements derived from the
/// trajectories alone (docs/layouts.md): no hand-drawn polygon.
///
/// Method, in orthophoto pixels (image axes: x right, y down), with every length option in metres:
/// 1. Each vehicle's moving rows (speed >= `moving_kmh`) are resampled every `step_m` along their
///    path, with the local direction of travel.
/// 2. The samples fill a flow density: cells of `cell_m` per direction bin (`heading_bins`).
/// 3. Seeds (one per occupied cell of 2 x `cell_m` and direction bin) climb the density across the
///    flow only: a one-dimensional mean shift of their lateral offset with a Gaussian kernel of sd
///    `bandwidth_m`, over the cells within `window_m` along the flow and `heading_tolerance_deg`
///    of their direction. Seeds converge onto the ridges of the flow, the lane centre lines; a
///    vehicle changing lanes, drifting or badly tracked adds little density between two ridges.
/// 4. Where flows cross at more than `crossing_deg` (and less than 180 - `crossing_deg`: opposing
///    lanes are parallel) within a cell of `crossing_radius_m`, each with `crossing_min_vehicles`,
///    lies the intersection area; its seeds belong to no lane.
/// 5. Converged seeds within `link_m` along the flow and `link_across_m` across it of one another
///    and of compatible direction form one lane
///    (pieces side by side within a quarter of `min_width_m`, or end to end within `gap_m` outside
///    the intersection, as where the queue heads start too slowly to trace the lane, are joined);
///    a lane needs `min_vehicles` distinct vehicles and `min_length_m`, the others are reported as
///    rejected candidates, not invented. Its centre line: the converged seeds binned every
///    `step_m` along the lane's mean direction, smoothed over five bins.
///    A lane goes on, straight, through the vehicles standing or creeping (speed < `moving_kmh`) in
///    line with its ends, `queue_gap_m` apart at most, that no other lane and no intersection
///    claims: a queue nobody left during the recording.
/// 6. Width: the median lateral distance to the neighbouring lane of the same direction, within
///    [`min_width_m`, `max_width_m`]; a lane without one takes the median of those that have one
///    (`default_width_m` if none has).
/// 7. Sections: lanes of the same direction side by side; numbered from the centre line (lane 1 is
///    the leftmost in the direction of travel under right-hand traffic, the rightmost under
///    left-hand). Named by the arm they lie on as seen from the intersection area's centre, with
///    `_in` / `_out` (towards it or away), e.g. `W_in`; without an intersection area, by their
///    direction of travel (`EB`, `NB`, ...). North is up (-y) on the orthophoto.
/// 8. Stop lines: per lane, the front bumpers of the vehicles standing in it or up to
///    `stop_search_m` beyond its end (speed < `standing_kmh`); the stop line is the median of the
///    farthest cluster of fronts (within `stop_cluster_m`) that `min_stop_vehicles` vehicles and at
///    least half the best cluster's vehicles support. It is where the queue heads' front bumpers
///    stand, which drivers keep a little short of the painted line.
/// 9. Turning movements: each vehicle's lanes in order (runs of `min_run_m`); its last inbound lane
///    (the one it reached the stop line in, after any lane change) and the first outbound lane of
///    another section after it are one movement (left / straight / right / U by the heading
///    change, `straight_deg`), with its share of the entry lane's movements and its mean path
///    through the intersection.
///
/// A dataset from several sites (or several orthophotos) is refused: its orthophoto and local
/// coordinates are not one affine map (`max_site_residual_m`).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <string>
#include <unordered_map>
#include <vector>

#include "geotrack/core/affine.hpp"
#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/lanes.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::traffic {

/// How lanes are derived from trajectories. Lengths in metres, angles in degrees, speeds in km/h.
struct LaneDerivationOptions {
  /// Orthophoto ground sampling distance (m/px); 0 (default) = estimated from the dataset's
  /// Ortho_X/Y and Local_X/Y columns (the scale of their affine map).
  double gsd_m_per_px = 0;
  double step_m = 1.0;                ///< paths resampled every step (m), > 0; default 1
  double moving_kmh = 5;              ///< rows at or above this speed trace lanes (km/h); default 5
  double standing_kmh = 2;            ///< rows below this speed stand (stop lines; km/h); default 2
  double cell_m = 0.25;               ///< cell of the flow density (m), > 0; default 0.25
  int heading_bins = 24;              ///< direction bins of the density (>= 8); default 24 (15 deg)
  double heading_tolerance_deg = 20;  ///< directions within this are one flow (deg); default 20
  /// A path turning by more than turn_deg over turn_m traces no lane (a turning movement or a
  /// sharp curve): defaults 10 deg over 10 m, a radius of about 57 m.
  double turn_deg = 10, turn_m = 10;
  double bandwidth_m = 0.5;               ///< sd of the mean shift's kernel across the flow (m); default 0.5
  double window_m = 4;                    ///< half-length of the kernel along the flow (m); default 4
  double max_shift_m = 2.0;               ///< a seed moves at most this far across the flow (m); default 2
  int iterations = 20;                    ///< mean-shift steps (>= 1); default 20
  double crossing_deg = 45;               ///< flows crossing at more than this mark the intersection (deg); default 45
  double crossing_radius_m = 3;           ///< cell of the crossing test (m); default 3
  std::size_t crossing_min_vehicles = 3;  ///< vehicles each crossing flow needs in the cell; default 3
  /// Converged seeds of compatible direction within link_m along the flow and link_across_m across
  /// it join one lane (m); defaults 1.1 (a lane traced by a few vehicles, sampled every step_m) and
  /// 0.3 (a seed half-way between two lanes links neither).
  double link_m = 1.1, link_across_m = 0.3;
  double gap_m = 8;  ///< pieces of one lane this far apart end to end are joined (m); default 8
  /// A lane goes on through the standing or creeping vehicles in line with its ends up to this far
  /// apart (m; a queue nobody left during the recording); 0 = off; default 10.
  double queue_gap_m = 10;
  std::size_t min_vehicles = 10;                ///< distinct vehicles a lane needs; default 10
  double min_length_m = 15;                     ///< length a lane needs (m); default 15
  double default_width_m = 3.2;                 ///< width when no lane has a neighbour (m); default 3.2
  double min_width_m = 2.4, max_width_m = 4.6;  ///< widths are clamped to this range (m)
  double stop_cluster_m = 3;          ///< fronts this close to the farthest one make the stop line (m); default 3
  std::size_t min_stop_vehicles = 3;  ///< vehicles a stop line needs; default 3
  double stop_search_m = 20;          ///< stop lines are searched up to this far beyond a lane's end (m); default 20
  double min_run_m = 5;               ///< a vehicle is on a lane after this much of its path in it (m); default 5
  double straight_deg = 30;           ///< |heading change| below this is straight, above 180 - this a U-turn (deg)
  bool right_hand_traffic = true;     ///< lane 1 is the leftmost lane in the travel direction; default true
  double max_site_residual_m = 2;     ///< RMS of the Ortho -> Local affine fit above this = several sites (m)
};

/// Kind of turning movement.
enum class Turn : std::uint8_t { straight, left, right, u_turn };

[[nodiscard]] constexpr const char* to_string(Turn t) noexcept {
  return t == Turn::left ? "left" : t == Turn::right ? "right" : t == Turn::u_turn ? "u_turn" : "straight";
}

/// One derived lane.
struct DerivedLane {
  std::string section;          ///< e.g. "W_in"
  std::int64_t number = 0;      ///< 1 = next to the centre line
  bool inbound = false;         ///< runs towards the intersection area
  std::vector<Vec2> centre_px;  ///< centre line in the direction of travel, every step_m (orthophoto px)
  double width_px = 0;          ///< lane width (px)
  std::size_t vehicles = 0;     ///< distinct vehicles that drove it
  double stop_s_px = std::numeric_limits<double>::quiet_NaN();  ///< stop line's arc length on centre_px (NaN = none)
  std::size_t stop_vehicles = 0;  ///< vehicles whose standing fronts support the stop line
  [[nodiscard]] double length_px() const noexcept {
    double s = 0;
    for (std::size_t i = 1; i < centre_px.size(); ++i) s += (centre_px[i] - centre_px[i - 1]).norm();
    return s;
  }
};

/// One turning movement: entry lane -> exit lane.
struct TurningMovement {
  std::size_t from = 0, to = 0;  ///< indices into LaneDerivation::lanes
  Turn turn = Turn::straight;
  std::size_t vehicles = 0;
  double share = 0;           ///< of the entry lane's movements, in [0, 1]
  std::vector<Vec2> path_px;  ///< mean path from the entry lane's last sample to the exit lane's first (21 points)
};

/// A ridge of the flow that did not make a lane (too few vehicles or too short).
struct LaneCandidate {
  Vec2 centre_px{0, 0};
  double heading_rad = 0;  ///< image axes
  double length_m = 0;
  std::size_t vehicles = 0;
};

/// One vehicle's lanes in the order it drove them (runs of at least min_run_m of its path).
struct VehicleLanes {
  TrackId vehicle = 0;
  std::vector<std::size_t> lanes;  ///< indices into LaneDerivation::lanes
};

/// What the derivation found.
struct LaneDerivation {
  Status status = Status::ok;  ///< empty_input without moving vehicles
  double gsd_m_per_px = 0;     ///< the scale used
  std::vector<DerivedLane> lanes;
  std::vector<TurningMovement> movements;
  std::vector<Vec2> intersection_px;  ///< convex hull of the intersection area (empty = none found)
  std::vector<LaneCandidate> rejected;
  std::vector<VehicleLanes> vehicle_lanes;  ///< every moving vehicle with a lane run, by Vehicle_ID
  std::size_t vehicles = 0;                 ///< moving vehicles in the dataset
  std::size_t vehicles_on_lanes = 0;        ///< of them, on at least one derived lane
  double frames = 0;                        ///< frames spanned by the dataset
};

/// @throws Error naming the option for an option outside its range.
inline void validate(const LaneDerivationOptions& o) {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw make_error({"", 0, name}, "must be > 0", value_text(v));
  };
  if (!(o.gsd_m_per_px >= 0)) throw make_error({"", 0, "gsd_m_per_px"}, "must be >= 0", value_text(o.gsd_m_per_px));
  positive(o.step_m, "step_m"), positive(o.cell_m, "cell_m"), positive(o.bandwidth_m, "bandwidth_m");
  positive(o.window_m, "window_m"), positive(o.max_shift_m, "max_shift_m"), positive(o.link_m, "link_m");
  positive(o.gap_m, "gap_m"), positive(o.link_across_m, "link_across_m");
  if (!(o.queue_gap_m >= 0)) throw make_error({"", 0, "queue_gap_m"}, "must be >= 0", value_text(o.queue_gap_m));
  positive(o.crossing_radius_m, "crossing_radius_m"), positive(o.default_width_m, "default_width_m");
  positive(o.min_width_m, "min_width_m"), positive(o.stop_cluster_m, "stop_cluster_m");
  positive(o.max_site_residual_m, "max_site_residual_m"), positive(o.turn_m, "turn_m"),
      positive(o.stop_search_m, "stop_search_m");
  if (!(o.turn_deg > 0 && o.turn_deg < 90))
    throw make_error({"", 0, "turn_deg"}, "must be in (0, 90)", value_text(o.turn_deg));
  if (o.max_width_m < o.min_width_m)
    throw make_error({"", 0, "max_width_m"}, "must be >= min_width_m", value_text(o.max_width_m));
  if (o.heading_bins < 8 || o.heading_bins > 360)
    throw make_error({"", 0, "heading_bins"}, "must be within 8..360", value_text(o.heading_bins));
  if (o.iterations < 1) throw make_error({"", 0, "iterations"}, "must be >= 1", value_text(o.iterations));
  if (!(o.heading_tolerance_deg > 0 && o.heading_tolerance_deg < 90))
    throw make_error({"", 0, "heading_tolerance_deg"}, "must be in (0, 90)", value_text(o.heading_tolerance_deg));
  if (!(o.crossing_deg > 0 && o.crossing_deg < 90))
    throw make_error({"", 0, "crossing_deg"}, "must be in (0, 90)", value_text(o.crossing_deg));
  if (!(o.straight_deg > 0 && o.straight_deg < 90))
    throw make_error({"", 0, "straight_deg"}, "must be in (0, 90)", value_text(o.straight_deg));
  if (!(o.moving_kmh >= o.standing_kmh && o.standing_kmh >= 0))
    throw make_error({"", 0, "moving_kmh"}, "must be >= standing_kmh >= 0", value_text(o.moving_kmh));
}

namespace detail {

/// Where a point falls on a polyline: arc length of its foot (extended beyond both ends),
/// signed lateral offset (+ = left of travel in image axes), the distance to the foot and whether
/// the foot is interior.
struct PolylineFoot {
  double s = 0, lateral = 0, distance = std::numeric_limits<double>::infinity();
  bool interior = false;
};

[[nodiscard]] inline PolylineFoot project_onto(const std::vector<Vec2>& line, const Vec2& p) {
  PolylineFoot best;
  double best_d = std::numeric_limits<double>::infinity(), s0 = 0;
  const std::size_t n = line.size();
  for (std::size_t i = 1; i < n; ++i) {
    const Vec2 a = line[i - 1], d = line[i] - a;
    const double len = d.norm();
    if (len <= 0) continue;
    const Vec2 u = d / len;
    double t = (p - a).dot(u);
    const bool first = i == 1, last = i + 1 == n;
    const bool interior = t >= 0 && t <= len;
    if (!(first && t < 0) && !(last && t > len)) t = std::clamp(t, 0.0, len);
    const Vec2 foot = a + t * u;
    const double dist = (p - foot).norm();
    if (dist < best_d) {
      best_d = dist;
      const Vec2 left(u.y(), -u.x());
      best = {s0 + t, (p - foot).dot(left), dist, interior};
    }
    s0 += len;
  }
  return best;
}

[[nodiscard]] inline double polyline_length(const std::vector<Vec2>& line) {
  double s = 0;
  for (std::size_t i = 1; i < line.size(); ++i) s += (line[i] - line[i - 1]).norm();
  return s;
}

[[nodiscard]] inline Vec2 point_at(const std::vector<Vec2>& line, double s) {
  double s0 = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const double len = (line[i] - line[i - 1]).norm();
    if (s <= s0 + len || i + 1 == line.size()) {
      const Vec2 u = len > 0 ? Vec2((line[i] - line[i - 1]) / len) : Vec2(1, 0);
      return line[i - 1] + (s - s0) * u;
    }
    s0 += len;
  }
  return line.empty() ? Vec2(0, 0) : line.front();
}

/// Unit direction of a polyline at arc length s: the chord over s +- 0.5 units, clamped to the
/// line; `fallback` where that chord has no length.
[[nodiscard]] inline Vec2 direction_at(const std::vector<Vec2>& line, double s, const Vec2& fallback = Vec2(1, 0)) {
  const double len = polyline_length(line);
  const Vec2 d = point_at(line, std::min(len, s + 0.5)) - point_at(line, std::max(0.0, s - 0.5));
  return d.norm() > 0 ? Vec2(d / d.norm()) : fallback;
}

/// The bounding box of a polyline grown by `h` on every side (empty for an empty line).
[[nodiscard]] inline Eigen::AlignedBox2d grown_box(const std::vector<Vec2>& line, double h) {
  Eigen::AlignedBox2d b;
  for (const Vec2& q : line) b.extend(q);
  return b.isEmpty() ? b : Eigen::AlignedBox2d(b.min().array() - h, b.max().array() + h);
}

[[nodiscard]] inline Vec2 mean_direction(const std::vector<Vec2>& line) {
  const Vec2 d = line.back() - line.front();
  return d.norm() > 0 ? Vec2(d.normalized()) : Vec2(1, 0);
}

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

[[nodiscard]] inline std::uint64_t cell_key(std::int64_t ix, std::int64_t iy, int bin) {
  return (static_cast<std::uint64_t>(ix + (1 << 23)) << 40) | (static_cast<std::uint64_t>(iy + (1 << 23)) << 16) |
         static_cast<std::uint64_t>(bin);
}

/// Convex hull (Andrew's monotone chain), counter-clockwise in image axes.
[[nodiscard]] inline std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  const auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

/// The affine map (x, y) = f(Ortho_X, Ortho_Y) fitted to the rows (core/affine.hpp).
using OrthoAffineFit = AffineFit;
[[nodiscard]] inline OrthoAffineFit fit_ortho_affine(const DatasetTable& d, const std::vector<double>& x,
                                                     const std::vector<double>& y) {
  return fit_affine(d.ortho_x, d.ortho_y, x, y);
}

}  // namespace detail

/// Which derived lane a point lies on: the nearest lane (by lateral offset) whose centre line has
/// an interior foot within half the lane's width and, when a direction is given, whose mean
/// direction is within the heading tolerance of it; -1 on none. Each lane's bounding box grown by
/// half its width skips most lanes without a projection. Keeps a reference to the lanes.
class LaneLocator {
 public:
  /// @param cos_tolerance cosine of the heading tolerance of the directional lookup
  explicit LaneLocator(const std::vector<DerivedLane>& lanes, double cos_tolerance = 1)
      : lanes_(&lanes), cos_tol_(cos_tolerance) {
    for (const auto& l : lanes)
      dir_.push_back(detail::mean_direction(l.centre_px)),
          box_.push_back(detail::grown_box(l.centre_px, l.width_px / 2));
  }
  [[nodiscard]] std::int64_t operator()(const Vec2& p, const Vec2* u = nullptr) const {
    std::int64_t best = -1;
    double best_lat = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < lanes_->size(); ++i) {
      if ((u != nullptr && dir_[i].dot(*u) < cos_tol_) || !box_[i].contains(p)) continue;
      const DerivedLane& l = (*lanes_)[i];
      const auto f = detail::project_onto(l.centre_px, p);
      if (!f.interior || std::abs(f.lateral) > l.width_px / 2) continue;
      if (std::abs(f.lateral) < best_lat) best_lat = std::abs(f.lateral), best = static_cast<std::int64_t>(i);
    }
    return best;
  }
  /// Lane i's mean direction (its centre line's end minus its start, unit).
  [[nodiscard]] const Vec2& direction(std::size_t i) const { return dir_[i]; }

 private:
  const std::vector<DerivedLane>* lanes_;
  double cos_tol_;
  std::vector<Vec2> dir_;
  std::vector<Eigen::AlignedBox2d> box_;
};

/// Derives lanes, sections, stop lines and turning movements from a dataset's trajectories
/// (Vehicle_ID, Frame_Number, Ortho_X/Y, Vehicle_Speed, Vehicle_Length; Local_X/Y for the scale).
/// @throws Error for invalid options, a dataset without a scale (no Local columns and no
/// gsd_m_per_px) or one from several sites.
[[nodiscard]] inline LaneDerivation derive_lanes(const DatasetTable& d, const LaneDerivationOptions& o = {}) {
  using detail::cell_key;
  validate(o);
  LaneDerivation out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (d.empty()) {
    out.status = Status::empty_input;
    return out;
  }
  double gsd = o.gsd_m_per_px;
  if (gsd == 0) {
    const auto fit = detail::fit_ortho_affine(d, d.local_x, d.local_y);
    const double scale = fit.ok ? fit.scale() : 0, rms = fit.rms;
    if (!(scale > 0))
      throw make_error({"", 0, "Local_X"}, "no scale: the dataset has no Local_X/Local_Y and gsd_m_per_px is 0");
    if (rms > o.max_site_residual_m)
      throw make_error({"", 0, "Ortho_X"},
                       "Ortho_X/Y and Local_X/Y are not one affine map (RMS residual in m): a dataset from several "
                       "sites or orthophotos; derive each site on its own",
                       value_text(rms));
    gsd = scale;
  }
  out.gsd_m_per_px = gsd;
  const double px = 1.0 / gsd;  // px per metre
  const double step = o.step_m * px, cell = o.cell_m * px;
  const int nb = o.heading_bins;
  const double bin_w = 2 * std::numbers::pi / nb;
  const auto bin_of = [&](const Vec2& u) {
    const double a = std::atan2(u.y(), u.x());
    return static_cast<int>(std::floor((a + std::numbers::pi) / bin_w)) % nb;
  };
  const double cos_tol = std::cos(o.heading_tolerance_deg * std::numbers::pi / 180);

  // 1. per vehicle: rows in frame order; moving runs resampled
  std::map<TrackId, std::vector<std::size_t>> by_id;
  FrameIndex f_lo = std::numeric_limits<FrameIndex>::max(), f_hi = std::numeric_limits<FrameIndex>::min();
  for (std::size_t i = 0; i < d.size(); ++i) {
    by_id[d.vehicle_id[i]].push_back(i);
    f_lo = std::min(f_lo, d.frame[i]), f_hi = std::max(f_hi, d.frame[i]);
  }
  out.frames = static_cast<double>(f_hi - f_lo + 1);
  struct Sample {
    Vec2 p, u;
    std::uint32_t vehicle;
    bool turning;  ///< on a curve sharper than turn_deg per turn_m: no lane
  };
  const auto turn_half = static_cast<std::size_t>(std::max(1.0, std::round(o.turn_m / 2 / o.step_m)));
  const double cos_turn = std::cos(o.turn_deg * std::numbers::pi / 180);
  struct Stand {
    Vec2 p;
    double half_length_px;
    std::uint32_t vehicle;
  };
  std::vector<Sample> samples;
  std::vector<Stand> stands, slows;  // episodes below standing_kmh / below moving_kmh
  std::vector<TrackId> ids;
  for (auto& [id, rows] : by_id) {
    std::sort(rows.begin(), rows.end(), [&](auto a, auto b) { return d.frame[a] < d.frame[b]; });
    const auto v = static_cast<std::uint32_t>(ids.size());
    ids.push_back(id);
    bool moved = false;
    std::vector<Vec2> run;
    const auto flush = [&] {
      std::vector<Vec2> pts;  // resampled
      double carry = 0;
      for (std::size_t k = 1; k < run.size(); ++k) {
        const Vec2 a = run[k - 1], b = run[k];
        const double len = (b - a).norm();
        if (len <= 0) continue;
        if (pts.empty()) pts.push_back(a);
        double s = step - carry;
        while (s <= len) pts.push_back(a + s / len * (b - a)), s += step;
        carry = len - (s - step);
      }
      if (pts.size() >= 3) {
        const std::size_t first = samples.size();
        for (std::size_t k = 0; k < pts.size(); ++k) {
          const Vec2 dd = pts[std::min(k + 1, pts.size() - 1)] - pts[k == 0 ? 0 : k - 1];
          if (dd.norm() > 0) samples.push_back({pts[k], dd.normalized(), v, false});
        }
        // turning: the direction changes by more than turn_deg over turn_m of the path
        const std::size_t n = samples.size() - first;
        for (std::size_t k = 0; k < n; ++k) {
          const std::size_t a = k >= turn_half ? k - turn_half : 0, b = std::min(n - 1, k + turn_half);
          samples[first + k].turning = b > a && samples[first + a].u.dot(samples[first + b].u) < cos_turn;
        }
        moved = true;
      }
      run.clear();
    };
    std::vector<Vec2> standing, creeping;
    double half_len = 0;
    const auto mean_of = [](const std::vector<Vec2>& ps) {
      Vec2 m(0, 0);
      for (const auto& p : ps) m += p;
      return Vec2(m / static_cast<double>(ps.size()));
    };
    const auto flush_stand = [&] {
      if (!standing.empty()) stands.push_back({mean_of(standing), half_len, v});
      if (!creeping.empty()) slows.push_back({mean_of(creeping), half_len, v});
      standing.clear(), creeping.clear();
    };
    for (const std::size_t i : rows) {
      const Vec2 p(d.ortho_x[i], d.ortho_y[i]);
      const double sp = i < d.speed_kmh.size() ? d.speed_kmh[i] : nan;
      if (!p.allFinite() || !std::isfinite(sp)) {
        flush(), flush_stand();
        continue;
      }
      half_len = i < d.length_m.size() && std::isfinite(d.length_m[i]) ? d.length_m[i] * px / 2 : 2.25 * px;
      if (sp >= o.moving_kmh)
        run.push_back(p), flush_stand();
      else {
        flush();
        creeping.push_back(p);
        if (sp < o.standing_kmh) standing.push_back(p);
      }
    }
    flush(), flush_stand();
    out.vehicles += moved ? 1 : 0;
  }
  if (samples.empty()) {
    out.status = Status::empty_input;
    return out;
  }

  // 2. flow density: cells per direction bin (count, sum of positions, sum of directions)
  struct Cell {
    Vec2 sum_p{0, 0}, sum_u{0, 0};
    double count = 0;
  };
  std::unordered_map<std::uint64_t, std::size_t> cell_index;
  std::vector<Cell> cells;
  constexpr std::size_t kNoSeed = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> sample_seed(samples.size(), kNoSeed);
  std::unordered_map<std::uint64_t, std::size_t> seed_index;
  std::vector<Cell> seeds;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const auto& s = samples[k];
    if (s.turning) continue;
    const int b = bin_of(s.u);
    const auto ix = static_cast<std::int64_t>(std::floor(s.p.x() / cell));
    const auto iy = static_cast<std::int64_t>(std::floor(s.p.y() / cell));
    const auto [it, fresh] = cell_index.try_emplace(cell_key(ix, iy, b), cells.size());
    if (fresh) cells.emplace_back();
    auto& c = cells[it->second];
    c.sum_p += s.p, c.sum_u += s.u, c.count += 1;
    const auto [jt, sfresh] = seed_index.try_emplace(cell_key(ix >> 1, iy >> 1, b), seeds.size());
    if (sfresh) seeds.emplace_back();
    auto& e = seeds[jt->second];
    e.sum_p += s.p, e.sum_u += s.u, e.count += 1;
    sample_seed[k] = jt->second;
  }
  // a coarse index of the cells for the neighbourhood queries: cells of `window` px per bin
  const double window = o.window_m * px;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> coarse;
  std::vector<int> cell_bin(cells.size());
  for (const auto& [key, idx] : cell_index) {
    cell_bin[idx] = static_cast<int>(key & 0xFFFF);
    const Vec2 c = cells[idx].sum_p / cells[idx].count;
    coarse[cell_key(static_cast<std::int64_t>(std::floor(c.x() / window)),
                    static_cast<std::int64_t>(std::floor(c.y() / window)), cell_bin[idx])]
        .push_back(idx);
  }
  const int bin_reach = static_cast<int>(std::ceil(o.heading_tolerance_deg * std::numbers::pi / 180 / bin_w));

  // 3. mean shift across the flow
  const double bw = o.bandwidth_m * px, max_shift = o.max_shift_m * px;
  std::vector<Vec2> conv(seeds.size()), dir(seeds.size());
  std::vector<bool> weak(seeds.size(), false);
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    const Vec2 c0 = seeds[k].sum_p / seeds[k].count;
    const Vec2 u = seeds[k].sum_u.norm() > 0 ? Vec2(seeds[k].sum_u.normalized()) : Vec2(1, 0);
    const Vec2 n(-u.y(), u.x());
    dir[k] = u;
    const int b = bin_of(u);
    std::vector<std::pair<double, double>> near;  // (lateral offset, weight)
    const auto gx = static_cast<std::int64_t>(std::floor(c0.x() / window));
    const auto gy = static_cast<std::int64_t>(std::floor(c0.y() / window));
    for (int db = -bin_reach; db <= bin_reach; ++db)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = coarse.find(cell_key(gx + dx, gy + dy, ((b + db) % nb + nb) % nb));
          if (it == coarse.end()) continue;
          for (const std::size_t j : it->second) {
            const Cell& c = cells[j];
            if (c.sum_u.norm() <= 0 || c.sum_u.normalized().dot(u) < cos_tol) continue;
            const Vec2 q = c.sum_p / c.count - c0;
            const double along = q.dot(u), lat = q.dot(n);
            if (std::abs(along) > window || std::abs(lat) > max_shift + 3 * bw) continue;
            near.push_back({lat, c.count});
          }
        }
    double off = 0;
    for (int it = 0; it < o.iterations; ++it) {
      double sw = 0, swd = 0;
      for (const auto& [lat, w] : near) {
        const double e = lat - off;
        if (std::abs(e) > 3 * bw) continue;
        const double k2 = w * std::exp(-e * e / (2 * bw * bw));
        sw += k2, swd += k2 * e;
      }
      if (sw <= 0) break;
      const double next = std::clamp(off + swd / sw, -max_shift, max_shift);
      const bool done = std::abs(next - off) < 0.005 * px;
      off = next;
      if (done) break;
    }
    // the seed snaps to the densest point within half the narrowest lane width (a seed held by its
    // own track beside a ridge joins the ridge); a weak mode (a lane change, a stray track) with a
    // point 5 times as dense within 0.65 of the narrowest lane width is no lane of its own (the
    // flank of a neighbouring lane's ridge, at least a lane width away, is that dense only when the
    // lane carries 20 times the traffic)
    const auto density = [&](double t) {
      double f = 0;
      for (const auto& [lat, w] : near)
        if (std::abs(lat - t) <= 3 * bw) f += w * std::exp(-(lat - t) * (lat - t) / (2 * bw * bw));
      return f;
    };
    const double reach = o.min_width_m * px;
    double best_t = off, best_f = density(off);
    for (double t = off - reach / 2; t <= off + reach / 2; t += 0.05 * px)
      if (const double f = density(t); f > best_f) best_f = f, best_t = t;
    off = std::clamp(best_t, -max_shift, max_shift);
    conv[k] = c0 + off * n;
    const double own = density(off);
    for (double t = off - 0.65 * reach; t <= off + 0.65 * reach && !weak[k]; t += 0.1 * px)
      weak[k] = density(t) > 5 * own;
  }

  // 4. the intersection area: crossing flows in one cell
  const double xr = o.crossing_radius_m * px;
  std::unordered_map<std::uint64_t, std::map<int, std::vector<std::uint32_t>>> xcells;  // cell -> bin -> vehicles
  for (const auto& s : samples) {
    auto& vs = xcells[cell_key(static_cast<std::int64_t>(std::floor(s.p.x() / xr)),
                               static_cast<std::int64_t>(std::floor(s.p.y() / xr)), 0)][bin_of(s.u)];
    if (vs.empty() || vs.back() != s.vehicle) vs.push_back(s.vehicle);
  }
  std::unordered_map<std::uint64_t, bool> crossing;
  std::vector<Vec2> xpoints;
  const double lo = o.crossing_deg * std::numbers::pi / 180, hi = std::numbers::pi - lo;
  for (auto& [key, bins] : xcells) {
    std::vector<double> angles;
    for (auto& [b, vs] : bins) {
      std::sort(vs.begin(), vs.end());
      vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
      if (vs.size() >= o.crossing_min_vehicles) angles.push_back((b + 0.5) * bin_w);
    }
    bool x = false;
    for (std::size_t i = 0; i < angles.size() && !x; ++i)
      for (std::size_t j = i + 1; j < angles.size() && !x; ++j) {
        const double a = std::abs(std::remainder(angles[i] - angles[j], 2 * std::numbers::pi));
        x = a > lo && a < hi;
      }
    if (x) {
      crossing[key] = true;
      const auto ix = static_cast<std::int64_t>(key >> 40) - (1 << 23);
      const auto iy = static_cast<std::int64_t>((key >> 16) & 0xFFFFFF) - (1 << 23);
      for (const double ox : {0.0, 1.0})
        for (const double oy : {0.0, 1.0})
          xpoints.push_back({(static_cast<double>(ix) + ox) * xr, (static_cast<double>(iy) + oy) * xr});
    }
  }
  const auto in_crossing = [&](const Vec2& p) {
    return crossing.count(cell_key(static_cast<std::int64_t>(std::floor(p.x() / xr)),
                                   static_cast<std::int64_t>(std::floor(p.y() / xr)), 0)) > 0;
  };
  out.intersection_px = detail::convex_hull(xpoints);
  const auto in_hull = [&](const Vec2& p) {
    const auto& h = out.intersection_px;
    if (h.size() < 3) return false;
    for (std::size_t i = 0, j = h.size() - 1; i < h.size(); j = i++) {
      const Vec2 e = h[i] - h[j], q = p - h[j];
      if (e.x() * q.y() - e.y() * q.x() < 0) return false;
    }
    return true;
  };

  // 5. converged seeds -> lanes: linked within link_m and the heading tolerance; a component keeps
  // the seeds within the tolerance of its dominant direction (a lane continuing into a turn loses
  // the turn), the others are linked anew, until nothing changes
  const double link = o.link_m * px, link_across = o.link_across_m * px;
  std::vector<bool> usable(seeds.size());
  for (std::size_t k = 0; k < seeds.size(); ++k) usable[k] = !weak[k] && !in_crossing(conv[k]) && !in_hull(conv[k]);
  std::vector<std::int64_t> group(seeds.size(), -1);  // component label of the final pass
  std::vector<std::size_t> active;
  for (std::size_t k = 0; k < seeds.size(); ++k)
    if (usable[k]) active.push_back(k);
  detail::UnionFind uf(seeds.size());
  for (int pass = 0; pass < 4 && !active.empty(); ++pass) {
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> lgrid;
    for (const std::size_t k : active)
      lgrid[cell_key(static_cast<std::int64_t>(std::floor(conv[k].x() / link)),
                     static_cast<std::int64_t>(std::floor(conv[k].y() / link)), 0)]
          .push_back(k);
    for (const std::size_t k : active) uf.parent[k] = k;
    for (const std::size_t k : active) {
      const auto gx = static_cast<std::int64_t>(std::floor(conv[k].x() / link));
      const auto gy = static_cast<std::int64_t>(std::floor(conv[k].y() / link));
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = lgrid.find(cell_key(gx + dx, gy + dy, 0));
          if (it == lgrid.end()) continue;
          for (const std::size_t j : it->second)
            if (j > k && dir[j].dot(dir[k]) >= cos_tol) {
              const Vec2 q = conv[j] - conv[k];
              if (std::abs(q.dot(dir[k])) <= link && std::abs(q.x() * dir[k].y() - q.y() * dir[k].x()) <= link_across)
                uf.join(j, k);
            }
        }
    }
    // dominant direction per component: the weighted mean of its seeds' directions in the modal bin
    std::unordered_map<std::size_t, std::map<int, Vec2>> bins;
    for (const std::size_t k : active) bins[uf.find(k)][bin_of(dir[k])] += seeds[k].count * dir[k];
    std::unordered_map<std::size_t, Vec2> dominant;
    for (auto& [root, per_bin] : bins) {
      Vec2 best(0, 0);
      for (const auto& [b, v] : per_bin) {
        Vec2 around = v;  // the bin and its neighbours
        for (const int db : {-1, 1})
          if (const auto it = per_bin.find(((b + db) % nb + nb) % nb); it != per_bin.end()) around += it->second;
        if (around.norm() > best.norm()) best = around;
      }
      dominant[root] = best.normalized();
    }
    std::vector<std::size_t> rest;
    for (const std::size_t k : active) {
      const std::size_t r = uf.find(k);
      if (dir[k].dot(dominant[r]) >= cos_tol)
        group[k] = static_cast<std::int64_t>(r);
      else
        rest.push_back(k);
    }
    active = std::move(rest);
  }
  for (std::size_t k = 0; k < seeds.size(); ++k) usable[k] = group[k] >= 0;
  // distinct vehicles per component (a vehicle counts after min_run_m of its samples)
  std::unordered_map<std::size_t, std::map<std::uint32_t, std::size_t>> comp_vehicles;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::size_t sd = sample_seed[k];
    if (sd != kNoSeed && usable[sd]) ++comp_vehicles[static_cast<std::size_t>(group[sd])][samples[k].vehicle];
  }
  const auto min_run = static_cast<std::size_t>(std::max(1.0, std::ceil(o.min_run_m / o.step_m)));
  std::map<std::size_t, std::vector<std::size_t>> by_group;
  for (std::size_t k = 0; k < seeds.size(); ++k)
    if (usable[k]) by_group[static_cast<std::size_t>(group[k])].push_back(k);
  struct Component {
    std::vector<std::size_t> members;
    std::map<std::uint32_t, std::size_t> vehicles;  // samples per vehicle
    Vec2 u{1, 0}, mean{0, 0};
    double smin = 0, smax = 0;
    std::vector<Vec2> line;  // centre line: seeds binned along u, weighted, smoothed over five bins
  };
  const auto shape = [&](Component& c) {
    Vec2 su(0, 0), sp(0, 0);
    double w = 0;
    for (const std::size_t k : c.members)
      su += seeds[k].count * dir[k], sp += seeds[k].count * conv[k], w += seeds[k].count;
    c.u = su.norm() > 0 ? Vec2(su.normalized()) : Vec2(1, 0), c.mean = sp / w;
    c.smin = std::numeric_limits<double>::infinity(), c.smax = -c.smin;
    for (const std::size_t k : c.members)
      c.smin = std::min(c.smin, conv[k].dot(c.u)), c.smax = std::max(c.smax, conv[k].dot(c.u));
    const auto nbins = static_cast<std::size_t>(std::floor((c.smax - c.smin) / step)) + 1;
    std::vector<Vec2> acc(nbins, Vec2(0, 0));
    std::vector<double> wt(nbins, 0);
    for (const std::size_t k : c.members) {
      const auto b = std::min(nbins - 1, static_cast<std::size_t>((conv[k].dot(c.u) - c.smin) / step));
      acc[b] += seeds[k].count * conv[k], wt[b] += seeds[k].count;
    }
    std::vector<Vec2> raw;
    for (std::size_t b = 0; b < nbins; ++b)
      if (wt[b] > 0) raw.push_back(acc[b] / wt[b]);
    c.line.clear();
    for (std::size_t b = 0; b < raw.size(); ++b) {
      const std::size_t a0 = b >= 2 ? b - 2 : 0, a1 = std::min(raw.size() - 1, b + 2);
      Vec2 m(0, 0);
      for (std::size_t q = a0; q <= a1; ++q) m += raw[q];
      c.line.push_back(m / static_cast<double>(a1 - a0 + 1));
    }
  };
  std::vector<Component> comps;
  for (auto& [root, members] : by_group) {
    Component c;
    c.members = std::move(members), c.vehicles = std::move(comp_vehicles[root]);
    shape(c);
    comps.push_back(std::move(c));
  }
  // pieces of one ridge that the passes above split (same direction, side by side within a quarter
  // of the narrowest lane width: a lane change between two lanes is farther from both) are one lane
  {
    detail::UnionFind same(comps.size());
    for (std::size_t i = 0; i < comps.size(); ++i)
      for (std::size_t j = 0; j < comps.size(); ++j) {
        if (i == j || comps[i].line.size() < 2 || comps[i].u.dot(comps[j].u) < cos_tol) continue;
        std::vector<double> lat;
        for (const Vec2& p : comps[j].line) {
          const auto f = detail::project_onto(comps[i].line, p);
          if (f.interior) lat.push_back(std::abs(f.lateral));
        }
        const double close = 0.25 * o.min_width_m * px;
        if (lat.size() >= 3) {
          std::nth_element(lat.begin(), lat.begin() + static_cast<std::ptrdiff_t>(lat.size() / 2), lat.end());
          if (lat[lat.size() / 2] < close) same.join(i, j);
          continue;
        }
        // j continues i after a gap (where the queue heads start, too slow to trace the lane, or an
        // occlusion): its start on i's line extended, within gap_m beyond i's end, not in the
        // intersection
        if (comps[j].line.size() < 2) continue;
        const double len_i = comps[i].smax - comps[i].smin;
        const auto f = detail::project_onto(comps[i].line, comps[j].line.front());
        const Vec2 e = comps[i].line.back();
        const Vec2 mid = (comps[j].line.front() + e) / 2;
        if (std::abs(f.lateral) < close && (comps[j].line.front() - e).dot(comps[i].u) > 0 &&
            (comps[j].line.front() - e).norm() <= o.gap_m * px && f.s >= 0.5 * len_i && !in_hull(mid) &&
            !in_crossing(mid))
          same.join(i, j);
      }
    std::map<std::size_t, Component> merged;
    for (std::size_t i = 0; i < comps.size(); ++i) {
      Component& m = merged[same.find(i)];
      m.members.insert(m.members.end(), comps[i].members.begin(), comps[i].members.end());
      for (const auto& [v, n] : comps[i].vehicles) m.vehicles[v] += n;
    }
    comps.clear();
    for (auto& [root, c] : merged) {
      shape(c);
      comps.push_back(std::move(c));
    }
  }
  for (const Component& c : comps) {
    std::size_t nveh = 0;
    for (const auto& [v, n] : c.vehicles) nveh += n >= min_run ? 1 : 0;
    const double length_m = (c.smax - c.smin) * gsd;
    if (nveh < o.min_vehicles || length_m < o.min_length_m || c.line.size() < 2) {
      if (nveh >= 2 && length_m >= o.min_run_m)
        out.rejected.push_back({c.mean, std::atan2(c.u.y(), c.u.x()), length_m, nveh});
      continue;
    }
    DerivedLane lane;
    lane.centre_px = c.line;
    lane.vehicles = nveh;
    out.lanes.push_back(std::move(lane));
  }
  if (out.lanes.empty()) return out;
  const std::size_t nl = out.lanes.size();

  // queues: a lane goes on, straight, through the vehicles standing or creeping in line with its
  // ends (within half the default width across, queue_gap_m apart), as a queue that nobody left
  // during the recording
  if (o.queue_gap_m > 0 && !slows.empty()) {
    // the slow episodes no lane, intersection or crossing claims
    std::vector<Vec2> free;
    for (const auto& st : slows) {
      if (in_hull(st.p) || in_crossing(st.p)) continue;
      bool claimed = false;
      for (const auto& l : out.lanes) {
        const auto f = detail::project_onto(l.centre_px, st.p);
        if (f.interior && std::abs(f.lateral) <= 0.5 * o.default_width_m * px) claimed = true;
        if (claimed) break;
      }
      if (!claimed) free.push_back(st.p);
    }
    const auto back = static_cast<std::size_t>(std::max(1.0, std::round(10 / o.step_m)));  // direction over 10 m
    for (auto& l : out.lanes) {
      for (const bool at_end : {true, false}) {
        for (;;) {
          auto& c = l.centre_px;
          const std::size_t k0 = std::min(back, c.size() - 1);
          const Vec2 e = at_end ? c.back() : c.front();
          const Vec2 u = ((at_end ? c.back() - c[c.size() - 1 - k0] : c.front() - c[k0])).normalized();
          double best = std::numeric_limits<double>::infinity();
          for (const Vec2& p : free) {
            const Vec2 q = p - e;
            const double along = q.dot(u), across = std::abs(q.x() * u.y() - q.y() * u.x());
            if (along > 0.5 * step && along <= o.queue_gap_m * px && across <= 0.5 * o.default_width_m * px)
              best = std::min(best, along);
          }
          if (!std::isfinite(best) || in_hull(e + best * u)) break;
          const auto n = static_cast<std::size_t>(std::ceil(best / step));
          for (std::size_t k = 1; k <= n; ++k) {
            const Vec2 q = e + (best * static_cast<double>(k) / static_cast<double>(n)) * u;
            if (at_end)
              c.push_back(q);
            else
              c.insert(c.begin(), q);
          }
        }
      }
    }
  }

  // 6. widths from the neighbouring lanes of the same direction
  std::vector<Vec2> ldir(nl);
  for (std::size_t i = 0; i < nl; ++i) ldir[i] = detail::mean_direction(out.lanes[i].centre_px);
  std::vector<std::vector<std::pair<std::size_t, double>>> neighbours(nl);  // (lane, median |lateral|)
  for (std::size_t i = 0; i < nl; ++i)
    for (std::size_t j = 0; j < nl; ++j) {
      if (i == j || ldir[i].dot(ldir[j]) < cos_tol) continue;
      std::vector<double> lat;
      for (const Vec2& p : out.lanes[i].centre_px) {
        const auto f = detail::project_onto(out.lanes[j].centre_px, p);
        if (f.interior) lat.push_back(std::abs(f.lateral));
      }
      if (static_cast<double>(lat.size()) * o.step_m < o.min_run_m) continue;
      std::nth_element(lat.begin(), lat.begin() + static_cast<std::ptrdiff_t>(lat.size() / 2), lat.end());
      const double med = lat[lat.size() / 2];
      if (med <= 1.5 * o.max_width_m * px) neighbours[i].push_back({j, med});
    }
  std::vector<double> known;
  for (std::size_t i = 0; i < nl; ++i) {
    double w = std::numeric_limits<double>::infinity();
    for (const auto& [j, med] : neighbours[i]) w = std::min(w, med);
    if (std::isfinite(w)) {
      out.lanes[i].width_px = std::clamp(w, o.min_width_m * px, o.max_width_m * px);
      known.push_back(out.lanes[i].width_px);
    }
  }
  double fallback = o.default_width_m * px;
  if (!known.empty()) {
    std::nth_element(known.begin(), known.begin() + static_cast<std::ptrdiff_t>(known.size() / 2), known.end());
    fallback = known[known.size() / 2];
  }
  for (auto& l : out.lanes)
    if (l.width_px == 0) l.width_px = fallback;

  // 7. sections: side-by-side lanes of one direction; named by arm and in/out; numbered
  detail::UnionFind sec(nl);
  for (std::size_t i = 0; i < nl; ++i)
    for (const auto& [j, med] : neighbours[i])
      if (med <= 0.75 * (out.lanes[i].width_px + out.lanes[j].width_px)) sec.join(i, j);
  Vec2 centre(0, 0);
  const bool has_x = !out.intersection_px.empty();
  if (has_x) {
    for (const auto& p : out.intersection_px) centre += p;
    centre /= static_cast<double>(out.intersection_px.size());
  }
  std::map<std::size_t, std::vector<std::size_t>> sections;
  for (std::size_t i = 0; i < nl; ++i) sections[sec.find(i)].push_back(i);
  std::map<std::string, int> used_names;
  const auto compass = [](const Vec2& v) {       // image axes, north = -y
    const double a = std::atan2(-v.y(), v.x());  // 0 = east, counter-clockwise
    const int q = static_cast<int>(std::lround(a / (std::numbers::pi / 2))) & 3;
    return std::string(q == 0 ? "E" : q == 1 ? "N" : q == 2 ? "W" : "S");
  };
  for (auto& [root, members] : sections) {
    Vec2 su(0, 0), sp(0, 0);
    double n = 0;
    for (const std::size_t i : members) {
      su += ldir[i];
      for (const auto& p : out.lanes[i].centre_px) sp += p, n += 1;
    }
    const Vec2 u = su.normalized(), mean = sp / n;
    std::string name;
    bool inbound = false;
    if (has_x) {
      inbound = u.dot(centre - mean) > 0;
      name = compass(mean - centre) + (inbound ? "_in" : "_out");
    } else {
      name = compass(u) + "B";
    }
    if (const int k = ++used_names[name]; k > 1) name += "_" + std::to_string(k);
    const Vec2 left(u.y(), -u.x());
    std::vector<std::pair<double, std::size_t>> order;
    for (const std::size_t i : members) {
      Vec2 m(0, 0);
      for (const auto& p : out.lanes[i].centre_px) m += p;
      order.push_back({(m / static_cast<double>(out.lanes[i].centre_px.size())).dot(left), i});
    }
    std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
      return o.right_hand_traffic ? a.first > b.first : a.first < b.first;
    });
    for (std::size_t r = 0; r < order.size(); ++r) {
      auto& l = out.lanes[order[r].second];
      l.section = name, l.number = static_cast<std::int64_t>(r) + 1, l.inbound = inbound;
    }
  }
  // lanes in (section, number) order
  std::vector<std::size_t> perm(nl);
  std::iota(perm.begin(), perm.end(), 0);
  std::sort(perm.begin(), perm.end(), [&](auto a, auto b) {
    return std::tie(out.lanes[a].section, out.lanes[a].number) < std::tie(out.lanes[b].section, out.lanes[b].number);
  });
  {
    std::vector<DerivedLane> sorted;
    for (const std::size_t i : perm) sorted.push_back(std::move(out.lanes[i]));
    out.lanes = std::move(sorted);
  }

  // which lane a point moving along u is on (-1 = none); the lanes' directions in their new order
  const LaneLocator lane_of(out.lanes, cos_tol);

  // 8. stop lines: standing fronts per lane (the standing vehicle's lane by position alone, up to
  // stop_search_m beyond the lane's end: the straight part of a turning lane ends before its line)
  std::vector<std::vector<std::pair<double, std::uint32_t>>> fronts(nl);
  for (const auto& st : stands) {
    std::int64_t best = -1;
    double best_lat = std::numeric_limits<double>::infinity(), best_s = 0;
    for (std::size_t i = 0; i < nl; ++i) {
      const auto f = detail::project_onto(out.lanes[i].centre_px, st.p);
      const double len = out.lanes[i].length_px();
      if (f.s < 0 || f.s > len + o.stop_search_m * px || std::abs(f.lateral) > out.lanes[i].width_px / 2) continue;
      if (std::abs(f.lateral) < best_lat)
        best_lat = std::abs(f.lateral), best = static_cast<std::int64_t>(i), best_s = f.s;
    }
    if (best >= 0) fronts[static_cast<std::size_t>(best)].push_back({best_s + st.half_length_px, st.vehicle});
  }
  for (std::size_t i = 0; i < nl; ++i) {
    auto& f = fronts[i];
    std::sort(f.begin(), f.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    // clusters of fronts within stop_cluster_m below each front; the farthest one with at least
    // half the best support (and min_stop_vehicles) is the stop line: a few vehicles standing
    // beyond it (in the intersection, in an exit lane) do not make one
    std::vector<std::pair<std::size_t, std::size_t>> clusters;  // (first index, distinct vehicles)
    std::size_t best = 0;
    for (std::size_t top = 0; top < f.size(); ++top) {
      std::vector<std::uint32_t> vs;
      for (std::size_t k = top; k < f.size() && f[k].first >= f[top].first - o.stop_cluster_m * px; ++k)
        vs.push_back(f[k].second);
      std::sort(vs.begin(), vs.end());
      vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
      clusters.push_back({top, vs.size()});
      best = std::max(best, vs.size());
    }
    for (const auto& [top, support] : clusters) {
      if (support < o.min_stop_vehicles || 2 * support < best) continue;
      std::vector<double> near;
      for (std::size_t k = top; k < f.size() && f[k].first >= f[top].first - o.stop_cluster_m * px; ++k)
        near.push_back(f[k].first);
      std::sort(near.begin(), near.end());
      const std::size_t m = near.size() / 2;
      out.lanes[i].stop_s_px = near.size() % 2 ? near[m] : (near[m - 1] + near[m]) / 2;
      out.lanes[i].stop_vehicles = support;
      break;
    }
  }

  // 9. turning movements: per run of samples, its lane runs
  struct Visit {
    std::int64_t lane;
    std::size_t first, last;  // sample indices
  };
  std::vector<std::vector<Visit>> visits(ids.size());
  {
    std::vector<std::size_t> count_in_run;
    std::size_t k = 0;
    while (k < samples.size()) {
      const std::uint32_t v = samples[k].vehicle;
      std::vector<Visit> seq;
      for (; k < samples.size() && samples[k].vehicle == v; ++k) {
        const std::int64_t l = lane_of(samples[k].p, &samples[k].u);
        if (l < 0) continue;
        if (!seq.empty() && seq.back().lane == l)
          seq.back().last = k;
        else
          seq.push_back({l, k, k});
      }
      std::erase_if(seq, [&](const Visit& x) { return x.last - x.first + 1 < min_run; });
      visits[v] = std::move(seq);
    }
  }
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::pair<std::size_t, std::size_t>>> moves;
  for (std::size_t v = 0; v < visits.size(); ++v) {
    const auto& seq = visits[v];
    if (!seq.empty()) {
      ++out.vehicles_on_lanes;
      VehicleLanes vl{ids[v], {}};
      for (const Visit& x : seq) vl.lanes.push_back(static_cast<std::size_t>(x.lane));
      out.vehicle_lanes.push_back(std::move(vl));
    }
    // entry: the last inbound lane (the one at the stop line, after any lane change); exit: the
    // first outbound lane of another section after it
    std::size_t e = seq.size();
    for (std::size_t k = 0; k < seq.size(); ++k)
      if (out.lanes[static_cast<std::size_t>(seq[k].lane)].inbound) e = k;
    if (e == seq.size()) continue;
    const auto a = static_cast<std::size_t>(seq[e].lane);
    for (std::size_t k = e + 1; k < seq.size(); ++k) {
      const auto b = static_cast<std::size_t>(seq[k].lane);
      if (out.lanes[b].inbound || out.lanes[b].section == out.lanes[a].section) continue;
      moves[{a, b}].push_back({seq[e].last, seq[k].first});
      break;
    }
  }
  std::map<std::size_t, std::size_t> from_total;
  for (const auto& [ab, list] : moves) from_total[ab.first] += list.size();
  for (const auto& [ab, list] : moves) {
    TurningMovement m;
    m.from = ab.first, m.to = ab.second, m.vehicles = list.size();
    m.share = static_cast<double>(list.size()) / static_cast<double>(from_total[ab.first]);
    const Vec2 &u_to = lane_of.direction(ab.second), &u_from = lane_of.direction(ab.first);
    const double dh =
        std::remainder(std::atan2(u_to.y(), u_to.x()) - std::atan2(u_from.y(), u_from.x()), 2 * std::numbers::pi) *
        180 / std::numbers::pi;
    m.turn = std::abs(dh) < o.straight_deg         ? Turn::straight
             : std::abs(dh) > 180 - o.straight_deg ? Turn::u_turn
             : dh < 0                              ? Turn::left
                                                   : Turn::right;
    // mean path: each vehicle's samples from the entry's last to the exit's first at 21 fractions
    m.path_px.assign(21, Vec2(0, 0));
    std::size_t used = 0;
    for (const auto& [s0, s1] : list) {
      if (s1 <= s0) continue;
      std::vector<double> cum{0};
      for (std::size_t k = s0 + 1; k <= s1; ++k) cum.push_back(cum.back() + (samples[k].p - samples[k - 1].p).norm());
      if (cum.back() <= 0) continue;
      for (std::size_t q = 0; q <= 20; ++q) {
        const double t = cum.back() * static_cast<double>(q) / 20;
        const auto it = std::upper_bound(cum.begin(), cum.end(), t);
        const std::size_t j = std::min<std::size_t>(cum.size() - 1, static_cast<std::size_t>(it - cum.begin()));
        const std::size_t i0 = j == 0 ? 0 : j - 1;
        const double seg = cum[j] - cum[i0];
        const double f = seg > 0 ? (t - cum[i0]) / seg : 0;
        m.path_px[q] += (1 - f) * samples[s0 + i0].p + f * samples[s0 + j].p;
      }
      ++used;
    }
    if (used == 0) continue;
    for (auto& p : m.path_px) p /= static_cast<double>(used);
    out.movements.push_back(std::move(m));
  }
  return out;
}

/// The derived lanes as a geo-trax road segmentation (what `georeference --segmentation` reads):
/// one quadrilateral per stretch of about `piece_m` of each centre line (corners tl, bl, br, tr =
/// left-start, left-end, right-end, right-start of the travel direction), the lane's section and
/// number. An inbound lane ends at its stop line where it has one.
[[nodiscard]] inline RoadSegmentation to_segmentation(const LaneDerivation& d, double piece_m = 5) {
  RoadSegmentation seg;
  const double piece = std::max(1.0, piece_m / d.gsd_m_per_px);
  for (const auto& l : d.lanes) {
    double len = l.length_px();
    if (l.inbound && std::isfinite(l.stop_s_px)) len = std::min(len, std::max(piece, l.stop_s_px));
    const auto n = static_cast<std::size_t>(std::max(1.0, std::round(len / piece)));
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 a = detail::point_at(l.centre_px, len * static_cast<double>(k) / static_cast<double>(n));
      const Vec2 b = detail::point_at(l.centre_px, len * static_cast<double>(k + 1) / static_cast<double>(n));
      if ((b - a).norm() <= 0) continue;
      const Vec2 u = (b - a).normalized(), left(u.y(), -u.x());
      const double h = l.width_px / 2;
      seg.lanes.push_back({l.section, l.number, {a + h * left, b + h * left, b - h * left, a - h * left}});
    }
  }
  return seg;
}

}  // namespace geotrack::traffic
