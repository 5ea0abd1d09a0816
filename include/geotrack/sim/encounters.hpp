// SPDX-License-Identifier: MIT
/// @file Planted conflicts: pairs of scripted vehicles (ScriptedDrive) whose paths cross, or who
/// follow each other on one route, timed for a chosen encounter, and the encounter's truth from
/// the simulator's own motion: the post-encroachment time at the crossing of the two paths (a's
/// rear leaving the point, b's front reaching it, solved on the exact motion) and the smallest
/// two-dimensional time to collision over the flight's frames (the exact rectangles moved ahead at
/// their velocities in 1-ms steps until they overlap, refined by bisection). Independent of the
/// measures' code: this is what the measures are checked against.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/sim/flight.hpp"
#include "geotrack/sim/lanes.hpp"

namespace geotrack::sim {

/// The exact state of a scripted vehicle at flight time t: arc length (px), speed (m/s), centre
/// (scene px) and heading (rad, image axes); `present` false before it entered or after it left.
struct ScriptedState {
  bool present = false;
  double s_px = 0, v_mps = 0;
  Vec2 centre{0, 0};
  double heading_rad = 0;
};

[[nodiscard]] inline ScriptedState scripted_state(const FlightPlan::ScriptedTruth& v, double t, double gsd) {
  ScriptedState st;
  const auto& steps = v.steps;
  if (steps.size() < 2 || t < steps.front().t_s || t > steps.back().t_s) return st;
  const auto it =
      std::upper_bound(steps.begin(), steps.end(), t, [](double x, const ScriptStep& s) { return x < s.t_s; });
  const ScriptStep& k = *(it - 1);
  const double tau = t - k.t_s;
  st.present = true;
  st.s_px = k.s_px + (k.v_mps * tau + 0.5 * k.a_mps2 * tau * tau) / gsd;
  st.v_mps = k.v_mps + k.a_mps2 * tau;
  st.centre = v.path.point(st.s_px);
  st.heading_rad = v.path.heading(st.s_px);
  return st;
}

namespace detail {
/// Bisection of [lo, hi] where `below` holds at lo and not at hi: `iterations` halvings, the
/// final bracket (lo, hi).
template <class F>
[[nodiscard]] std::pair<double, double> bisect(double lo, double hi, const F& below, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    const double mid = (lo + hi) / 2;
    (below(mid) ? lo : hi) = mid;
  }
  return {lo, hi};
}

/// Whether two convex quadrilaterals overlap with a positive area (separating axes).
[[nodiscard]] inline bool quads_overlap(const std::array<Vec2, 4>& a, const std::array<Vec2, 4>& b) {
  for (const auto* q : {&a, &b})
    for (std::size_t e = 0; e < 4; ++e) {
      const Vec2 edge = (*q)[(e + 1) % 4] - (*q)[e], n(-edge.y(), edge.x());
      double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
      for (const Vec2& p : a) a0 = std::min(a0, n.dot(p)), a1 = std::max(a1, n.dot(p));
      for (const Vec2& p : b) b0 = std::min(b0, n.dot(p)), b1 = std::max(b1, n.dot(p));
      if (a1 <= b0 || b1 <= a0) return false;
    }
  return true;
}
}  // namespace detail

/// The truth of an encounter of scripted vehicles a and b (indices into FlightPlan::scripted).
struct EncounterTruth {
  /// PET at the first crossing of their paths (s): the later one's front reaching the point minus
  /// the earlier one's rear leaving it (a rear, a front: the centre half the length from it);
  /// NaN when the paths do not cross at `min_angle_deg` or more, or one does not get there.
  double pet_s = std::numeric_limits<double>::quiet_NaN();
  TrackId first = 0;   ///< the truth ID that passes the point first
  Vec2 point_m{0, 0};  ///< the crossing (metres: scene px x gsd, image axes)
  /// The smallest two-dimensional TTC on the flight's frames where both are present (s), +inf
  /// when their rectangles at their velocities never meet within `horizon_s`; -1 overlapping.
  double min_ttc_s = std::numeric_limits<double>::infinity();
  double min_ttc_time_s = std::numeric_limits<double>::quiet_NaN();  ///< its frame's time (s)
};

/// The truth of the encounter of scripted vehicles a and b over the plan's frames.
[[nodiscard]] inline EncounterTruth encounter_truth(const FlightPlan& plan, std::size_t a, std::size_t b,
                                                    double min_angle_deg = 30, double horizon_s = 3) {
  const double gsd = plan.options.traffic.gsd_m_per_px, fps = plan.options.fps;
  const auto& va = plan.scripted.at(a);
  const auto& vb = plan.scripted.at(b);
  EncounterTruth out;
  // --- PET ---
  if (const auto c = first_crossing(va.path, vb.path); c && c->angle_deg >= min_angle_deg) {
    out.point_m = c->point * gsd;
    // time at which a vehicle's centre passes arc length s (bisection on its steps; NaN if never)
    const auto pass_time = [&](const FlightPlan::ScriptedTruth& v, double s) {
      if (v.steps.size() < 2) return std::numeric_limits<double>::quiet_NaN();  // it never entered
      const double lo = v.steps.front().t_s, hi = v.steps.back().t_s;
      if (!(scripted_state(v, lo, gsd).s_px <= s && scripted_state(v, hi, gsd).s_px >= s))
        return std::numeric_limits<double>::quiet_NaN();
      const auto [l, h] = detail::bisect(
          lo, hi, [&](double t) { return scripted_state(v, t, gsd).s_px < s; }, 80);
      return (l + h) / 2;
    };
    const double ta = pass_time(va, c->s_a_px), tb = pass_time(vb, c->s_b_px);
    if (std::isfinite(ta) && std::isfinite(tb)) {
      const bool a_first = ta <= tb;
      const auto& f = a_first ? va : vb;
      const auto& g = a_first ? vb : va;
      const double tf = a_first ? ta : tb, tg = a_first ? tb : ta;
      // the distance of the centre from the point, a function of time; leave: first time after
      // tf it reaches L/2; arrive: last time before tg it was L/2 away
      const auto dist = [&](const FlightPlan::ScriptedTruth& v, double t) {
        const ScriptedState st = scripted_state(v, t, gsd);
        return st.present ? (st.centre - c->point).norm() * gsd : std::numeric_limits<double>::quiet_NaN();
      };
      const auto solve = [&](const FlightPlan::ScriptedTruth& v, double t0, double dir, double r) {
        double t = t0;
        const double step = 0.01;
        while (true) {
          const double nt = t + dir * step;
          const double dn = dist(v, nt);
          if (!std::isfinite(dn)) return std::numeric_limits<double>::quiet_NaN();
          if (dn >= r) {  // dist(t) < r <= dist(nt)
            const auto [l, h] = detail::bisect(
                t, nt, [&](double x) { return dist(v, x) < r; }, 60);
            return (l + h) / 2;
          }
          t = nt;
        }
      };
      const double leave = solve(f, tf, +1, f.length_m / 2), arrive = solve(g, tg, -1, g.length_m / 2);
      out.pet_s = arrive - leave;
      out.first = f.id;
    }
  }
  // --- the smallest TTC over the frames ---
  for (std::size_t k = 0; k < plan.frames.size(); ++k) {
    const double t = static_cast<double>(k) / fps;
    const ScriptedState sa = scripted_state(va, t, gsd), sb = scripted_state(vb, t, gsd);
    if (!sa.present || !sb.present) continue;
    const auto at = [&](const ScriptedState& s, const FlightPlan::ScriptedTruth& v, double tau) {
      const Vec2 vel = s.v_mps * Vec2(std::cos(s.heading_rad), std::sin(s.heading_rad));
      return vehicle_corners(s.centre * gsd + vel * tau, s.heading_rad, v.length_m, v.width_m);
    };
    const auto overlap = [&](double tau) { return detail::quads_overlap(at(sa, va, tau), at(sb, vb, tau)); };
    const double reach =
        (sa.v_mps + sb.v_mps) * horizon_s + std::hypot(va.length_m, va.width_m) + std::hypot(vb.length_m, vb.width_m);
    if ((sa.centre - sb.centre).norm() * gsd > reach) continue;
    double ttc = std::numeric_limits<double>::infinity();
    constexpr double kStep = 2e-3;  // s: far shorter than any overlap of two vehicles lasts
    if (overlap(0)) {
      ttc = -1;
    } else {
      for (double tau = kStep; tau <= horizon_s; tau += kStep)
        if (overlap(tau)) {
          ttc = detail::bisect(
                    tau - kStep, tau, [&](double x) { return !overlap(x); }, 30)
                    .second;
          break;
        }
    }
    if (ttc < out.min_ttc_s) out.min_ttc_s = ttc, out.min_ttc_time_s = t;
  }
  return out;
}

/// Two scripted vehicles whose paths cross: a (route ra, speed_a) passes the first crossing of the
/// two paths at flight time `time_s`; b (route rb, speed_b) is planned to pass it `lag_s` later
/// (its PET is then lag_s less the two half lengths over the speeds); with a finite
/// `brake_lead_s` b brakes that long before its planned passage, at `brake_mps2` down to
/// `brake_to_mps` (a near miss avoided by braking when lag_s is about 0).
/// @throws Error when the two paths do not cross.
[[nodiscard]] inline std::array<ScriptedDrive, 2> crossing_encounter(
    const Layout& layout, int ra, int rb, double time_s, double lag_s, double speed_a, double speed_b,
    double brake_lead_s = std::numeric_limits<double>::infinity(), double brake_mps2 = 6, double brake_to_mps = 2) {
  const auto c = first_crossing(layout.routes.at(static_cast<std::size_t>(ra)).path,
                                layout.routes.at(static_cast<std::size_t>(rb)).path);
  if (!c) throw make_error({"", 0, "route"}, "the two routes do not cross", value_text(ra) + ", " + value_text(rb));
  ScriptedDrive a{ra, speed_a, c->s_a_px, time_s}, b{rb, speed_b, c->s_b_px, time_s + lag_s};
  if (std::isfinite(brake_lead_s)) b.brake_time_s = time_s + lag_s - brake_lead_s;
  b.brake_mps2 = brake_mps2, b.brake_to_mps = brake_to_mps;
  return {a, b};
}

/// A rear end on route r: the leader a passes arc length `s_px` at flight time `time_s` at
/// `speed_a`; the follower b, faster at `speed_b`, is then `ttc_s` of closing behind it (bumper to
/// bumper, both `length_m` long) and brakes at `brake_mps2` down to the leader's speed.
[[nodiscard]] inline std::array<ScriptedDrive, 2> rear_end_encounter(int r, double s_px, double time_s, double speed_a,
                                                                     double speed_b, double ttc_s, double length_m,
                                                                     double gsd_m_per_px, double brake_mps2 = 6) {
  const double behind_m = ttc_s * (speed_b - speed_a) + length_m;  // centre to centre
  ScriptedDrive a{r, speed_a, s_px, time_s}, b{r, speed_b, s_px - behind_m / gsd_m_per_px, time_s};
  b.brake_time_s = time_s, b.brake_mps2 = brake_mps2, b.brake_to_mps = speed_a;
  return {a, b};
}

}  // namespace geotrack::sim
