// SPDX-License-Identifier: MIT
/// @file Traffic conflicts from the trajectories (docs/measures.md, "Conflicts"): on every frame
/// the two-dimensional time to collision of each pair of vehicles that could touch within the TTC
/// threshold (their oriented rectangles at their current velocities, traffic/surrogate_safety.hpp),
/// and at every point where two paths cross the post-encroachment time; the frames and crossings of
/// a pair below the thresholds become one conflict with its type (rear end, lane change, crossing by
/// the angle between the headings, the limits of FHWA's SSAM), severity, time and place.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "geotrack/measures/gates.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/surrogate_safety.hpp"

namespace geotrack::measures {

/// By the angle between the two vehicles' headings (SSAM, Gettman et al. 2008): below
/// `rear_end_deg` a rear end, above `crossing_deg` a crossing, between a lane change (merging).
enum class ConflictType { rear_end, lane_change, crossing };
/// By the smaller of the conflict's minimum TTC and its PET: high at or below
/// ConflictOptions::high_s, medium at or below medium_s, low up to the thresholds.
enum class ConflictSeverity { low, medium, high };

[[nodiscard]] inline const char* to_string(ConflictType t) noexcept {
  return t == ConflictType::rear_end ? "rear_end" : t == ConflictType::lane_change ? "lane_change" : "crossing";
}
[[nodiscard]] inline const char* to_string(ConflictSeverity s) noexcept {
  return s == ConflictSeverity::low ? "low" : s == ConflictSeverity::medium ? "medium" : "high";
}

struct ConflictOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0; default 29.97
  double ttc_s = 1.5;             ///< a two-dimensional TTC at or below this is a conflict (s), > 0; default 1.5
  double pet_s = 1.5;             ///< a PET at or below this is a conflict (s), > 0; default 1.5
  /// TTC only where the gap between the two rectangles closes faster than this on average until
  /// their predicted contact (the current distance over the TTC; m/s, >= 0; default 2 = 7.2 km/h):
  /// creeping queues, the jitter of standing vehicles and the grazing contacts that a heading
  /// error of a few degrees predicts for vehicles passing side by side are not conflicts.
  double min_closing_mps = 2;
  /// PET only where both vehicles pass the crossing point faster than this (m/s, > 0; default 1).
  double min_speed_mps = 1;
  double rear_end_deg = 30;  ///< below this angle between headings a rear end (deg); default 30 (SSAM)
  double crossing_deg = 85;  ///< above this a crossing, between the two a lane change (deg); default 85 (SSAM)
  /// Frames of a pair below the TTC threshold less than this apart (each reaching to its
  /// predicted contact) are one conflict, and a PET of the pair that close to them joins it
  /// (s, >= 0; default 1).
  double merge_gap_s = 1;
  double high_s = 0.5;    ///< severity high at or below this TTC or PET (s); default 0.5
  double medium_s = 1.0;  ///< severity medium at or below this (s), >= high_s; default 1
  /// Standard deviation of the Gaussian that smooths the velocities of the rectangles (s, > 0;
  /// default 0.3: on the planted conflicts of docs/measures.md the paper's 0.467 s (14 frames at
  /// 29.97 frames/s) lags a hard braking by about 0.1 s, 0.2 s lets noise through).
  double velocity_sigma_s = 0.3;
};

inline void validate(const ConflictOptions& o) {
  const auto positive = [](double v, const char* field) {
    if (!(v > 0) || !std::isfinite(v)) throw make_error({"", 0, field}, "must be > 0", value_text(v));
  };
  positive(o.fps, "fps"), positive(o.ttc_s, "ttc_s"), positive(o.pet_s, "pet_s");
  positive(o.min_speed_mps, "min_speed_mps"), positive(o.velocity_sigma_s, "velocity_sigma_s");
  if (!(o.min_closing_mps >= 0) || !std::isfinite(o.min_closing_mps))
    throw make_error({"", 0, "min_closing_mps"}, "must be >= 0", value_text(o.min_closing_mps));
  if (!(o.rear_end_deg > 0 && o.rear_end_deg <= o.crossing_deg && o.crossing_deg < 180))
    throw make_error({"", 0, "rear_end_deg"}, "needs 0 < rear_end_deg <= crossing_deg < 180",
                     value_text(o.rear_end_deg) + ", " + value_text(o.crossing_deg));
  if (!(o.merge_gap_s >= 0) || !std::isfinite(o.merge_gap_s))
    throw make_error({"", 0, "merge_gap_s"}, "must be >= 0", value_text(o.merge_gap_s));
  if (!(o.high_s >= 0 && o.medium_s >= o.high_s && std::isfinite(o.medium_s)))
    throw make_error({"", 0, "high_s"}, "needs 0 <= high_s <= medium_s",
                     value_text(o.high_s) + ", " + value_text(o.medium_s));
}

/// One conflict of two vehicles: the frames on which their TTC was at or below the threshold and
/// the crossing of their paths with a PET at or below it, whichever of the two it has.
struct Conflict {
  /// a passes the conflict point first (with a PET), else a is the vehicle closing on b (the
  /// follower of a rear end).
  TrackId vehicle_a = 0, vehicle_b = 0;
  ClassId class_a = 0, class_b = 0;
  ConflictType type = ConflictType::rear_end;
  ConflictSeverity severity = ConflictSeverity::low;
  double time_s = 0;  ///< the frame of the minimum TTC, else b's arrival at the conflict point (s from frame 0)
  /// The first and last frame at or below the TTC threshold; for a conflict without one a's
  /// departure from and b's arrival at the conflict point (s).
  double start_s = 0, end_s = 0;
  double min_ttc_s = std::numeric_limits<double>::quiet_NaN();      ///< NaN: no TTC at or below the threshold
  double max_drac_mps2 = std::numeric_limits<double>::quiet_NaN();  ///< over those frames (m/s^2)
  /// Post-encroachment time at the crossing of the paths (s; NaN: none at or below the threshold):
  /// b's front reaching the point minus a's rear leaving it; <= 0 both covered it at once.
  double pet_s = std::numeric_limits<double>::quiet_NaN();
  double angle_deg = 0;  ///< between the headings, [0, 180] (deg): at the crossing with a PET, else at time_s
  double speed_a_kmh = 0, speed_b_kmh = 0;  ///< at time_s (km/h)
  /// Where (local CRS, m): the crossing point with a PET, else midway between the centres at time_s.
  Vec2 position_m{0, 0};
};

struct Conflicts {
  std::vector<Conflict> list;   ///< ordered by time_s
  std::size_t pair_frames = 0;  ///< pairs of vehicles whose TTC was computed, summed over the frames
  /// Of them, rectangles overlapping (a TTC of -1): boxes too long or too wide, or a collision.
  std::size_t overlapping_pair_frames = 0;
  std::size_t path_crossings = 0;  ///< crossings of two paths at an angle >= rear_end_deg, both moving
  ConflictOptions options;         ///< the thresholds used
  [[nodiscard]] std::size_t count(ConflictType t) const {
    return static_cast<std::size_t>(
        std::count_if(list.begin(), list.end(), [&](const Conflict& c) { return c.type == t; }));
  }
  [[nodiscard]] std::size_t count(ConflictSeverity s) const {
    return static_cast<std::size_t>(
        std::count_if(list.begin(), list.end(), [&](const Conflict& c) { return c.severity == s; }));
  }
};

namespace detail {

/// The angle between two headings in degrees, [0, 180].
[[nodiscard]] inline double heading_difference_deg(double a_deg, double b_deg) noexcept {
  const double d = std::fmod(std::abs(a_deg - b_deg), 360.0);
  return d > 180 ? 360 - d : d;
}

[[nodiscard]] inline ConflictType conflict_type(double angle_deg, const ConflictOptions& o) noexcept {
  return angle_deg < o.rear_end_deg   ? ConflictType::rear_end
         : angle_deg > o.crossing_deg ? ConflictType::crossing
                                      : ConflictType::lane_change;
}

/// A vehicle's usable rows in frame order (positions into the table): finite position, velocity
/// and heading (the motion's usable rows), a size > 0.
struct Path {
  TrackId id = 0;
  std::vector<std::size_t> rows;
};

/// The first parameter s in [0, 1] at which p + s (q - p) lies `r` from c, with |p - c| < r <=
/// |q - c| (the segment leaves the disc).
[[nodiscard]] inline double leave_disc(const Vec2& p, const Vec2& q, const Vec2& c, double r) noexcept {
  const Vec2 d = q - p, f = p - c;
  const double a = d.squaredNorm(), b = 2 * f.dot(d), k = f.squaredNorm() - r * r;
  if (!(a > 0)) return 0;
  const double disc = std::max(0.0, b * b - 4 * a * k);
  return std::clamp((-b + std::sqrt(disc)) / (2 * a), 0.0, 1.0);
}

/// One candidate of a pair: a frame below the TTC threshold or a crossing below the PET threshold.
struct PairEvent {
  TrackId lo = 0, hi = 0;  ///< the pair, lo < hi
  double t0 = 0, t1 = 0;   ///< time span (s): the frame to its predicted contact; the PET's departure and arrival
  bool pet = false;
  Conflict c;  ///< the values of this event alone
};

}  // namespace detail

/// Every conflict of the dataset. `motion` is traffic::dataset_motion of `d` (velocities and
/// headings); the overload without it computes it with the Gaussian of `velocity_sigma_s`.
///
/// TTC: on each frame, each pair of usable rows (finite position, velocity, heading; length and
/// width > 0) whose centres can come within half their diagonals' sum in `ttc_s` at their
/// current velocities gets its two-dimensional TTC and DRAC (traffic::surrogate_safety, the
/// rectangles along the headings); a TTC counts when the gap closes at `min_closing_mps` or faster
/// on average until the contact (current distance / TTC). PET: where the
/// polylines of two vehicles' centres cross at an angle of at least `rear_end_deg` between their
/// headings, both faster than `min_speed_mps`, a leaves the point when its centre is half its
/// length past it and b arrives when its centre is half its length short of it (linear between
/// rows, so sub-frame); PET = arrival - departure. Smaller angles are vehicles in one lane, judged by
/// TTC. The events of a pair less than `merge_gap_s` apart are one conflict, a frame's event
/// lasting to its predicted contact (its time plus its TTC): a near miss avoided by braking, whose
/// paths then cross behind, is one conflict with both its TTC and its PET.
/// @throws Error for invalid options or a motion of another size. O(n log n) in the rows, plus the
/// pairs near each other on each frame and the path pieces near each other in space and time.
[[nodiscard]] inline Conflicts find_conflicts(const DatasetTable& d, const traffic::DatasetMotion& motion,
                                              const ConflictOptions& o = {}) {
  validate(o);
  if (motion.size() != d.size())
    throw make_error({"", 0, "motion"}, "must have one row per dataset row (" + std::to_string(d.size()) + ")",
                     std::to_string(motion.size()));
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Conflicts out;
  out.options = o;
  const std::size_t n = d.size();
  const auto usable = [&](std::size_t i) {
    return std::isfinite(d.local_x[i]) && std::isfinite(d.local_y[i]) && std::isfinite(motion.vx_mps[i]) &&
           std::isfinite(motion.vy_mps[i]) && std::isfinite(motion.heading_deg[i]) && d.length_m[i] > 0 &&
           d.width_m[i] > 0 && std::isfinite(d.length_m[i]) && std::isfinite(d.width_m[i]);
  };
  const auto time_of = [&](std::size_t i) { return static_cast<double>(d.frame[i]) / o.fps; };
  const auto centre = [&](std::size_t i) { return Vec2(d.local_x[i], d.local_y[i]); };
  const auto velocity = [&](std::size_t i) { return Vec2(motion.vx_mps[i], motion.vy_mps[i]); };
  const auto speed_kmh = [&](std::size_t i) {
    return std::isfinite(d.speed_kmh[i]) ? d.speed_kmh[i] : velocity(i).norm() * 3.6;
  };
  std::vector<detail::PairEvent> events;

  // --- TTC, frame by frame ---
  std::vector<std::size_t> by_frame;
  by_frame.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (usable(i)) by_frame.push_back(i);
  std::sort(by_frame.begin(), by_frame.end(), [&](std::size_t a, std::size_t b) {
    return d.frame[a] != d.frame[b] ? d.frame[a] < d.frame[b] : d.local_x[a] < d.local_x[b];
  });
  const auto state = [&](std::size_t i) {
    const double h = motion.heading_deg[i] * (M_PI / 180);
    const Vec2 dir(std::cos(h), std::sin(h));
    const double acc = std::isfinite(motion.ax_mps2[i]) && std::isfinite(motion.ay_mps2[i])
                           ? Vec2(motion.ax_mps2[i], motion.ay_mps2[i]).dot(dir)
                           : 0.0;
    return traffic::VehicleState{centre(i), velocity(i), dir, acc, d.length_m[i], d.width_m[i]};
  };
  std::vector<double> reach;
  for (std::size_t f0 = 0; f0 < by_frame.size();) {
    std::size_t f1 = f0;
    while (f1 < by_frame.size() && d.frame[by_frame[f1]] == d.frame[by_frame[f0]]) ++f1;
    reach.assign(f1 - f0, 0);
    double max_reach = 0;
    for (std::size_t k = f0; k < f1; ++k) {
      const std::size_t i = by_frame[k];
      reach[k - f0] = velocity(i).norm() * o.ttc_s + std::hypot(d.length_m[i], d.width_m[i]) / 2;
      max_reach = std::max(max_reach, reach[k - f0]);
    }
    for (std::size_t a = f0; a < f1; ++a) {
      const std::size_t i = by_frame[a];
      for (std::size_t b = a + 1; b < f1; ++b) {
        const std::size_t j = by_frame[b];
        if (d.local_x[j] - d.local_x[i] > reach[a - f0] + max_reach) break;
        const Vec2 dc = centre(j) - centre(i), w = velocity(j) - velocity(i);
        if (dc.norm() > reach[a - f0] + reach[b - f0] || d.vehicle_id[i] == d.vehicle_id[j]) continue;
        const double ww = w.squaredNorm();
        if (!(std::sqrt(ww) > o.min_closing_mps) || ww == 0) continue;
        const double tc = std::clamp(-dc.dot(w) / ww, 0.0, o.ttc_s);
        const double touch = (std::hypot(d.length_m[i], d.width_m[i]) + std::hypot(d.length_m[j], d.width_m[j])) / 2;
        if ((dc + w * tc).norm() > touch) continue;
        // a: the vehicle that closes on the other faster along the line between them
        const Vec2 u = dc.normalized();
        const bool i_first = velocity(i).dot(u) >= -velocity(j).dot(u);
        const std::size_t ra = i_first ? i : j, rb = i_first ? j : i;
        const traffic::SurrogateSafety s = traffic::surrogate_safety(state(ra), state(rb));
        ++out.pair_frames;
        if (s.overlapping) {
          ++out.overlapping_pair_frames;
          continue;
        }
        if (!(s.ttc_s <= o.ttc_s) || (s.ttc_s > 0 && s.current_distance_m / s.ttc_s < o.min_closing_mps)) continue;
        detail::PairEvent e;
        e.lo = std::min(d.vehicle_id[i], d.vehicle_id[j]), e.hi = std::max(d.vehicle_id[i], d.vehicle_id[j]);
        e.t0 = time_of(i), e.t1 = e.t0 + s.ttc_s;  // to the predicted contact
        Conflict& c = e.c;
        c.vehicle_a = d.vehicle_id[ra], c.vehicle_b = d.vehicle_id[rb];
        c.class_a = d.vehicle_class[ra], c.class_b = d.vehicle_class[rb];
        c.time_s = c.start_s = c.end_s = e.t0;
        c.min_ttc_s = s.ttc_s, c.max_drac_mps2 = s.drac_mps2;
        c.angle_deg = detail::heading_difference_deg(motion.heading_deg[ra], motion.heading_deg[rb]);
        c.speed_a_kmh = speed_kmh(ra), c.speed_b_kmh = speed_kmh(rb);
        c.position_m = (centre(i) + centre(j)) / 2;
        events.push_back(e);
      }
    }
    f0 = f1;
  }

  // --- PET, where paths cross ---
  std::vector<detail::Path> paths;
  {
    const detail::VehicleRows vr = detail::vehicle_rows(d);
    for (const auto& [first, count] : vr.spans) {
      detail::Path p{d.vehicle_id[vr.order[first]], {}};
      for (std::size_t k = first; k < first + count; ++k)
        if (usable(vr.order[k])) p.rows.push_back(vr.order[k]);
      if (p.rows.size() >= 2) paths.push_back(std::move(p));
    }
  }
  struct Piece {
    std::int64_t cell;
    std::uint32_t path, k;  // segment rows[k] -> rows[k + 1] of paths[path]
    double t0, t1, hold_s;  // its times; half the vehicle's length over its speed
  };
  constexpr double kCell = 10;  // m
  const auto cell_of = [](double v) { return static_cast<std::int64_t>(std::floor(v / kCell)); };
  // a hash of the cell (two cells may share one: their pieces are then compared too, harmlessly)
  const auto cell_key = [](std::int64_t cx, std::int64_t cy) { return cx * 4000037 + cy; };
  const double max_step_s = 1.0;
  std::vector<Piece> pieces;
  double max_hold = 0;
  for (std::size_t p = 0; p < paths.size(); ++p) {
    const auto& rows = paths[p].rows;
    for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
      const std::size_t r0 = rows[k], r1 = rows[k + 1];
      const double t0 = time_of(r0), t1 = time_of(r1);
      if (t1 - t0 > max_step_s || velocity(r0).norm() < o.min_speed_mps || velocity(r1).norm() < o.min_speed_mps)
        continue;
      const double hold = d.length_m[r0] / 2 / std::min(velocity(r0).norm(), velocity(r1).norm());
      max_hold = std::max(max_hold, hold);
      const Vec2 a = centre(r0), b = centre(r1);
      const auto cx0 = cell_of(std::min(a.x(), b.x())), cx1 = cell_of(std::max(a.x(), b.x()));
      const auto cy0 = cell_of(std::min(a.y(), b.y())), cy1 = cell_of(std::max(a.y(), b.y()));
      for (auto cx = cx0; cx <= cx1; ++cx)
        for (auto cy = cy0; cy <= cy1; ++cy)
          pieces.push_back(
              {cell_key(cx, cy), static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(k), t0, t1, hold});
    }
  }
  std::sort(pieces.begin(), pieces.end(),
            [](const Piece& a, const Piece& b) { return a.cell != b.cell ? a.cell < b.cell : a.t0 < b.t0; });
  const double cos_limit = std::cos(o.rear_end_deg * M_PI / 180);
  // The time at which a path that passes `point` at parameter u of its segment k is `r` from it:
  // forward, when it leaves the disc of radius r; backward, when it entered it. NaN beyond the
  // path's ends.
  const auto disc_time = [&](const detail::Path& path, std::size_t k, double u, const Vec2& point, double r,
                             bool forward) {
    const auto& rows = path.rows;
    const auto t_at = [&](std::size_t m, double s) {
      return time_of(rows[m]) + s * (time_of(rows[m + 1]) - time_of(rows[m]));
    };
    if (forward) {
      for (std::size_t m = k; m + 1 < rows.size(); ++m) {  // from the point (m = k) or row m to row m + 1
        const Vec2 q = centre(rows[m + 1]);
        if ((q - point).norm() < r) continue;
        const double s0 = m == k ? u : 0.0;
        return t_at(m, s0 + detail::leave_disc(m == k ? point : centre(rows[m]), q, point, r) * (1 - s0));
      }
    } else {
      for (std::size_t m = k + 1; m-- > 0;) {  // from the point (m = k) or row m + 1 back to row m
        const Vec2 q = centre(rows[m]);
        if ((q - point).norm() < r) continue;
        const double s1 = m == k ? u : 1.0;
        return t_at(m, s1 * (1 - detail::leave_disc(m == k ? point : centre(rows[m + 1]), q, point, r)));
      }
    }
    return nan;
  };
  for (std::size_t c0 = 0; c0 < pieces.size();) {
    std::size_t c1 = c0;
    while (c1 < pieces.size() && pieces[c1].cell == pieces[c0].cell) ++c1;
    for (std::size_t x = c0; x < c1; ++x) {
      const Piece& e = pieces[x];
      const double window = o.pet_s + e.hold_s + max_hold + 2;  // 2 s: slowing down past the point
      for (std::size_t y = x + 1; y < c1 && pieces[y].t0 <= e.t1 + window; ++y) {
        const Piece& f = pieces[y];
        if (f.path == e.path) continue;
        const detail::Path &pe = paths[e.path], &pf = paths[f.path];
        const std::size_t e0 = pe.rows[e.k], e1 = pe.rows[e.k + 1], f0 = pf.rows[f.k], f1 = pf.rows[f.k + 1];
        const double he = motion.heading_deg[e0] * (M_PI / 180), hf = motion.heading_deg[f0] * (M_PI / 180);
        if (std::cos(he - hf) > cos_limit) continue;
        double u = 0, v = 0;
        if (!detail::intersect(centre(e0), centre(e1), centre(f0), centre(f1), u, v)) continue;
        if (u < 0 || u > 1 || v < 0 || v > 1) continue;
        const Vec2 point = centre(e0) + u * (centre(e1) - centre(e0));
        if (cell_key(cell_of(point.x()), cell_of(point.y())) != e.cell)
          continue;  // the two pieces share other cells: counted once, in the point's
        ++out.path_crossings;
        const double te = time_of(e0) + u * (time_of(e1) - time_of(e0));
        const double tf = time_of(f0) + v * (time_of(f1) - time_of(f0));
        const bool e_first = te <= tf;
        const detail::Path &first = e_first ? pe : pf, &second = e_first ? pf : pe;
        const std::size_t kf = e_first ? e.k : f.k, ks = e_first ? f.k : e.k;
        const double uf = e_first ? u : v, us = e_first ? v : u;
        const std::size_t ra = first.rows[kf], rb = second.rows[ks];
        const double leave = disc_time(first, kf, uf, point, d.length_m[ra] / 2, true);
        const double arrive = disc_time(second, ks, us, point, d.length_m[rb] / 2, false);
        if (!std::isfinite(leave) || !std::isfinite(arrive) || !(arrive - leave <= o.pet_s)) continue;
        detail::PairEvent ev;
        ev.lo = std::min(first.id, second.id), ev.hi = std::max(first.id, second.id);
        ev.t0 = leave, ev.t1 = arrive, ev.pet = true;
        Conflict& c = ev.c;
        c.vehicle_a = first.id, c.vehicle_b = second.id;
        c.class_a = d.vehicle_class[ra], c.class_b = d.vehicle_class[rb];
        c.time_s = arrive, c.start_s = leave, c.end_s = arrive;
        c.pet_s = arrive - leave;
        c.angle_deg = detail::heading_difference_deg(motion.heading_deg[ra], motion.heading_deg[rb]);
        c.speed_a_kmh = speed_kmh(ra), c.speed_b_kmh = speed_kmh(rb);
        c.position_m = point;
        events.push_back(ev);
      }
    }
    c0 = c1;
  }

  // --- the events of a pair, joined ---
  std::sort(events.begin(), events.end(), [](const detail::PairEvent& a, const detail::PairEvent& b) {
    return a.lo != b.lo ? a.lo < b.lo : a.hi != b.hi ? a.hi < b.hi : a.t0 < b.t0;
  });
  const auto severity = [&](const Conflict& c) {
    const double m = std::min(std::isfinite(c.min_ttc_s) ? c.min_ttc_s : std::numeric_limits<double>::infinity(),
                              std::isfinite(c.pet_s) ? c.pet_s : std::numeric_limits<double>::infinity());
    return m <= o.high_s ? ConflictSeverity::high : m <= o.medium_s ? ConflictSeverity::medium : ConflictSeverity::low;
  };
  for (std::size_t g0 = 0; g0 < events.size();) {
    std::size_t g1 = g0;
    while (g1 < events.size() && events[g1].lo == events[g0].lo && events[g1].hi == events[g0].hi) ++g1;
    // clusters of the pair's events, each less than merge_gap_s after the cluster's end
    for (std::size_t k0 = g0; k0 < g1;) {
      std::size_t k1 = k0 + 1;
      double end = events[k0].t1;
      while (k1 < g1 && events[k1].t0 - end < o.merge_gap_s) end = std::max(end, events[k1].t1), ++k1;
      const detail::PairEvent* ttc_min = nullptr;
      const detail::PairEvent* pet_min = nullptr;
      double max_drac = nan, ttc_start = nan, ttc_end = nan;
      for (std::size_t k = k0; k < k1; ++k) {
        const detail::PairEvent& e = events[k];
        if (e.pet) {
          if (!pet_min || e.c.pet_s < pet_min->c.pet_s) pet_min = &e;
          continue;
        }
        if (!ttc_min || e.c.min_ttc_s < ttc_min->c.min_ttc_s) ttc_min = &e;
        if (!(max_drac >= e.c.max_drac_mps2)) max_drac = e.c.max_drac_mps2;
        ttc_start = std::isfinite(ttc_start) ? std::min(ttc_start, e.c.start_s) : e.c.start_s;
        ttc_end = std::isfinite(ttc_end) ? std::max(ttc_end, e.c.end_s) : e.c.end_s;
      }
      Conflict c = ttc_min ? ttc_min->c : pet_min->c;
      if (ttc_min) {
        c.max_drac_mps2 = max_drac, c.start_s = ttc_start, c.end_s = ttc_end;
        if (pet_min) {  // the crossing orders the pair and sets the angle and place
          c.pet_s = pet_min->c.pet_s, c.angle_deg = pet_min->c.angle_deg, c.position_m = pet_min->c.position_m;
          if (c.vehicle_a != pet_min->c.vehicle_a) {
            std::swap(c.vehicle_a, c.vehicle_b), std::swap(c.class_a, c.class_b);
            std::swap(c.speed_a_kmh, c.speed_b_kmh);
          }
        }
      }
      c.type = detail::conflict_type(c.angle_deg, o);
      c.severity = severity(c);
      out.list.push_back(c);
      k0 = k1;
    }
    g0 = g1;
  }
  std::sort(out.list.begin(), out.list.end(), [](const Conflict& a, const Conflict& b) {
    return a.time_s != b.time_s         ? a.time_s < b.time_s
           : a.vehicle_a != b.vehicle_a ? a.vehicle_a < b.vehicle_a
                                        : a.vehicle_b < b.vehicle_b;
  });
  return out;
}

/// The same, with the dataset's motion from the Gaussian of `velocity_sigma_s`.
[[nodiscard]] inline Conflicts find_conflicts(const DatasetTable& d, const ConflictOptions& o = {}) {
  validate(o);
  const traffic::smoothing::Gaussian smooth({.sigma = o.velocity_sigma_s * o.fps});
  return find_conflicts(d, traffic::dataset_motion(d, {.fps = o.fps}, smooth), o);
}

}  // namespace geotrack::measures
