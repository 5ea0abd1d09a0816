// SPDX-License-Identifier: MIT
/// @file Microscopic traffic on the lane paths: Poisson arrivals, the Intelligent Driver Model
/// (Treiber et al. 2000) with curve speed limits, a split-phase signal plan for stop-and-go,
/// parked vehicles, and scripted vehicles that drive a plan of their own (planted conflicts).
/// Exact state per step: position, heading, speed, acceleration, dimensions.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/sim/lanes.hpp"

namespace geotrack::sim {

/// Driver and signal parameters. SI units; positions in scene px converted with `gsd_m_per_px`.
struct TrafficOptions {
  double gsd_m_per_px = 0.05;       ///< scene ground sampling distance (m/px), default 0.05
  double desired_speed_kmh = 50;    ///< mean desired speed (km/h), default 50 (Songdo limit)
  double desired_speed_sd_kmh = 4;  ///< spread of desired speeds (km/h), default 4
  double max_accel_car = 1.6;       ///< IDM a for cars and motorcycles (m/s^2), default 1.6
  double max_accel_heavy = 0.9;     ///< IDM a for buses and trucks (m/s^2), default 0.9
  double comfort_decel = 2.0;       ///< IDM b (m/s^2), default 2.0
  double max_decel = 6.0;           ///< hard braking limit (m/s^2), default 6.0
  double min_gap_m = 2.0;           ///< IDM s0 (m), default 2
  double time_headway_s = 1.4;      ///< IDM T (s), default 1.4
  double lateral_accel = 2.0;       ///< curve speed limit v = sqrt(a_lat / curvature) (m/s^2), default 2
  double green_s = 11;              ///< green time per signal group (s), default 11
  double clearance_s = 3;           ///< amber + all-red between groups (s), default 3
  double flow_scale = 1.0;          ///< multiplies every route's arrival rate, default 1
  double class_probs[4] = {0.86, 0.03, 0.07, 0.04};  ///< car, bus, truck, motorcycle shares
  /// Share of moving vehicles that enter in the lane beside their route's entry lane (a lane of
  /// the same direction 1.5-5 m to its side) and change into it before the stop line, in [0, 1];
  /// default 0 (no lane changes; the draws of other flights are unchanged).
  double lane_change_share = 0;
  double lane_change_length_m = 40;  ///< length of a lane change along the lane (m), > 0; default 40
  /// The critical gaps of the drivers on yielding routes (Route::yield_to): log-normal, its median
  /// (s, > 0; default 4.5) and the standard deviation of its log (>= 0; default 0.2). Drawn only
  /// for them (the draws of other flights are unchanged).
  double critical_gap_median_s = 4.5;
  double critical_gap_sd_log = 0.2;
};

inline void validate(const TrafficOptions& o) {
  if (!(o.lane_change_share >= 0 && o.lane_change_share <= 1))
    throw make_error({"", 0, "lane_change_share"}, "must be in [0, 1]", value_text(o.lane_change_share));
  if (!(o.lane_change_length_m > 0))
    throw make_error({"", 0, "lane_change_length_m"}, "must be > 0", value_text(o.lane_change_length_m));
  if (!(o.gsd_m_per_px > 0)) throw make_error({"", 0, "gsd_m_per_px"}, "must be positive", value_text(o.gsd_m_per_px));
  if (!(o.desired_speed_kmh > 5 && o.desired_speed_kmh < 150))
    throw make_error({"", 0, "desired_speed_kmh"}, "must be in (5, 150)", value_text(o.desired_speed_kmh));
  if (!(o.green_s > 0 && o.clearance_s >= 0))
    throw make_error({"", 0, "green_s"}, "green must be positive and clearance >= 0", value_text(o.green_s));
  if (!(o.flow_scale >= 0)) throw make_error({"", 0, "flow_scale"}, "must be >= 0", value_text(o.flow_scale));
  if (!(o.critical_gap_median_s > 0) || !(o.critical_gap_sd_log >= 0))
    throw make_error({"", 0, "critical_gap_median_s"}, "needs a median > 0 and a log sd >= 0",
                     value_text(o.critical_gap_median_s) + ", " + value_text(o.critical_gap_sd_log));
}

/// The fixed-time split-phase signal plan: the groups' greens in order, each followed by a
/// clearance; `offset_s` shifts the cycle (a group g is green on
/// [g c_g, g c_g + green_s) modulo the cycle, c_g = green_s + clearance_s, of t + offset_s).
struct SignalPlan {
  int groups = 4;
  double green_s = 11, clearance_s = 3, offset_s = 0;
  [[nodiscard]] double cycle_s() const noexcept { return groups * (green_s + clearance_s); }
  /// Signal group with green at time t (s), or -1 during clearance.
  [[nodiscard]] int green_group(double t) const {
    const double u = std::fmod(t + offset_s, cycle_s());
    const int g = static_cast<int>(u / (green_s + clearance_s));
    return (u - g * (green_s + clearance_s)) < green_s ? g : -1;
  }
  /// The greens of `group` that overlap [t0, t1]: (start, end) times (s), in order.
  [[nodiscard]] std::vector<std::pair<double, double>> greens(int group, double t0, double t1) const {
    std::vector<std::pair<double, double>> out;
    const double phase = group * (green_s + clearance_s) - offset_s;
    for (double s = phase + std::floor((t0 - phase) / cycle_s()) * cycle_s(); s <= t1; s += cycle_s())
      if (s + green_s >= t0) out.emplace_back(s, s + green_s);
    return out;
  }
};

/// A vehicle driven by a plan instead of the driver model: constant speed, then optionally a
/// braking to a lower speed; it ignores signals and other vehicles (they still react to it).
/// Its constant-speed plan puts its centre at arc length `pass_s_px` at time `pass_time_s`; it
/// enters at the route's start.
struct ScriptedDrive {
  int route = 0;
  double speed_mps = 10;   ///< speed until it brakes (m/s), > 0
  double pass_s_px = 0;    ///< the plan's reference point: arc length on the route (px)
  double pass_time_s = 0;  ///< when the constant-speed plan passes it (simulator s)
  /// It brakes from the first step at or after this time (simulator s); +inf = never.
  double brake_time_s = std::numeric_limits<double>::infinity();
  double brake_mps2 = 6;    ///< deceleration (m/s^2), > 0
  double brake_to_mps = 0;  ///< down to this speed (m/s), then holds it
};

/// The motion of a scripted vehicle, step by step: at simulator time t_s its arc length s_px,
/// speed v_mps, and the acceleration a_mps2 applied until the next entry (exact between them:
/// s(t) = s + v tau + a tau^2 / 2).
struct ScriptStep {
  double t_s = 0, s_px = 0, v_mps = 0, a_mps2 = 0;
};

/// A scripted vehicle as the simulator drove it: its uid (-1 until it entered), its size and its
/// steps (empty until it entered).
struct ScriptedRun {
  int uid = -1;
  double length_m = 0, width_m = 0;
  std::vector<ScriptStep> steps;
};

/// One simulated vehicle (moving on a route, or parked when `route < 0`).
struct SimVehicle {
  int uid = 0;     ///< creation order (0-based)
  int route = -1;  ///< index into Layout::routes, -1 = parked
  ClassId class_id = 0;
  int sprite = 0;  ///< index into the class's sprite pool
  double length_m = 0, width_m = 0;
  double s_px = 0;     ///< arc length on the route (px)
  double v = 0;        ///< speed (m/s)
  double a = 0;        ///< acceleration applied over the next step (m/s^2)
  double v0 = 0;       ///< desired speed (m/s)
  double a_max = 0;    ///< IDM a (m/s^2)
  Vec2 pos{0, 0};      ///< centre (scene px)
  double heading = 0;  ///< direction of travel (rad, image axes)
  bool done = false;   ///< left the route end
  /// Lane change: lateral offset (px, along the left normal (-sin, cos) of the heading) before
  /// `lc_start_px`, eased to 0 over `lc_length_px` of arc length; 0 = none.
  double lc_offset_px = 0, lc_start_px = 0, lc_length_px = 1;
  int script = -1;  ///< index of its ScriptedDrive, -1 = the driver model
  /// On a yielding route: its critical gap (s; NaN elsewhere), when it arrived at the stop line
  /// (first below 5 km/h within 15 m of it; simulator s, NaN before) and whether it has accepted a gap.
  double critical_gap_s = std::numeric_limits<double>::quiet_NaN();
  double arrived_s = std::numeric_limits<double>::quiet_NaN();
  bool accepted = false;
};

/// Sprite sizes by class: (length_px, width_px) of each sprite, from the scene.
using SpriteSizes = std::array<std::vector<std::pair<double, double>>, 4>;

/// Steps the traffic on a layout with a fixed time step.
class TrafficSim {
 public:
  TrafficSim(Layout layout, SpriteSizes sizes, TrafficOptions o, std::uint32_t seed, std::size_t parked)
      : layout_(std::move(layout)), sizes_(std::move(sizes)), o_(o), rng_(seed) {
    validate(o_);
    if (sizes_[0].empty()) throw make_error({"", 0, "sprites"}, "no car sprite");
    next_arrival_.resize(layout_.routes.size());
    for (std::size_t r = 0; r < layout_.routes.size(); ++r) next_arrival_[r] = draw_gap(r);
    build_speed_limits();
    find_yield_points();
    if (o_.lane_change_share > 0) find_neighbour_lanes();
    for (std::size_t i = 0; i < std::min(parked, layout_.parking.size()); ++i) {
      SimVehicle v = new_vehicle(-1);
      v.pos = layout_.parking[i].centre;
      v.heading = layout_.parking[i].heading_rad;
      vehicles_.push_back(v);
    }
  }

  /// Adds a scripted vehicle (it enters when its plan reaches the route's start). Returns its index.
  /// @throws Error for a route that does not exist or a speed or deceleration <= 0.
  std::size_t script(const ScriptedDrive& d) {
    if (d.route < 0 || static_cast<std::size_t>(d.route) >= layout_.routes.size())
      throw make_error({"", 0, "route"}, "no such route", value_text(d.route));
    if (!(d.speed_mps > 0) || !(d.brake_mps2 > 0) || !(d.brake_to_mps >= 0))
      throw make_error({"", 0, "speed_mps"}, "speed and deceleration must be > 0", value_text(d.speed_mps));
    scripts_.push_back(d);
    runs_.emplace_back();
    return scripts_.size() - 1;
  }
  /// Scripted vehicle k as driven so far.
  [[nodiscard]] const ScriptedRun& scripted_run(std::size_t k) const { return runs_.at(k); }
  [[nodiscard]] std::size_t scripts() const noexcept { return scripts_.size(); }

  /// Signal group with green at time t (s), or -1 during clearance.
  [[nodiscard]] int green_group(double t) const { return signals().green_group(t); }
  void set_signal_offset(double s) { offset_s_ = s; }
  /// The speed a vehicle would drive at its position on a free road (m/s): its desired speed,
  /// capped by the curve speed limit ahead; 0 for a parked one.
  [[nodiscard]] double free_speed(const SimVehicle& v) const {
    return v.route < 0 ? 0.0 : std::min(v.v0, speed_limit(v.route, v.s_px));
  }
  [[nodiscard]] SignalPlan signals() const noexcept {
    return {layout_.signal_groups, o_.green_s, o_.clearance_s, offset_s_};
  }

  /// Advances by dt seconds: spawns, computes IDM accelerations, integrates, removes finished.
  void step(double dt) {
    spawn();
    const int green = green_group(t_);
    const double gsd = o_.gsd_m_per_px;
    std::vector<double> acc(vehicles_.size(), 0.0);
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      SimVehicle& me = vehicles_[i];
      if (me.route < 0) continue;
      if (me.script >= 0) {
        const ScriptedDrive& sd = scripts_[static_cast<std::size_t>(me.script)];
        acc[i] = t_ >= sd.brake_time_s && me.v > sd.brake_to_mps
                     ? std::max(-sd.brake_mps2, (sd.brake_to_mps - me.v) / dt)
                     : 0.0;
        continue;
      }
      const Route& rt = layout_.routes[static_cast<std::size_t>(me.route)];
      const double v0 = std::min(me.v0, speed_limit(me.route, me.s_px));
      double a = idm_free(me, v0);
      // leaders: same route by arc length, other vehicles ahead in a corridor
      const Vec2 dir(std::cos(me.heading), std::sin(me.heading));
      for (std::size_t j = 0; j < vehicles_.size(); ++j) {
        if (j == i) continue;
        const SimVehicle& o = vehicles_[j];
        double gap = std::numeric_limits<double>::infinity(), vl = o.v;
        if (o.route == me.route && o.s_px > me.s_px) {
          gap = (o.s_px - me.s_px) * gsd - (o.length_m + me.length_m) / 2;
        } else {
          const Vec2 d = (o.pos - me.pos) * gsd;
          const double ahead = d.dot(dir), lat = std::abs(d.x() * dir.y() - d.y() * dir.x());
          // a parked vehicle blocks only what would touch it: drivers pass a car at the kerb
          // closely, where a moving one ahead keeps its corridor's margin
          const double reach = (o.width_m + me.width_m) / 2 + (o.route < 0 ? 0.0 : 0.6);
          // two vehicles each in the other's corridor (side by side where lanes converge): the
          // earlier one goes first, or both would wait for ever
          const Vec2 odir(std::cos(o.heading), std::sin(o.heading));
          const double o_ahead = -d.dot(odir), o_lat = std::abs(d.x() * odir.y() - d.y() * odir.x());
          const bool yields = o.route >= 0 && me.uid < o.uid && o_ahead > 0 && o_ahead < 80 && o_lat < reach;
          if (ahead > 0 && ahead < 80 && lat < reach && !yields) {
            const double along = std::abs(std::cos(o.heading - me.heading));
            gap = ahead - me.length_m / 2 - (o.length_m * along + o.width_m * (1 - along)) / 2;
            vl = o.v * std::cos(o.heading - me.heading);
          }
        }
        if (std::isfinite(gap)) a = std::min(a, idm(me, v0, gap, me.v - vl));
      }
      // red signal: a stationary obstacle at the stop line when the vehicle can still stop
      const double to_stop = (rt.stop_s_px - me.s_px) * gsd - me.length_m / 2;
      if (!rt.yield_to.empty() && !me.accepted) {  // a two-way stop: stop, then wait for a gap
        if (me.v < 0.1 && to_stop < 3 && gap_open(me)) me.accepted = true;
        if (!me.accepted) a = std::min(a, idm(me, v0, std::max(to_stop, 0.01), me.v));
      }
      if (rt.signal_group >= 0 && rt.signal_group != green && to_stop > -0.5) {  // group < 0: no signal
        const double need = me.v * me.v / (2 * std::max(to_stop, 0.1));
        if (need < 4.5) a = std::min(a, idm(me, v0, std::max(to_stop, 0.01), me.v));
      }
      acc[i] = std::clamp(a, -o_.max_decel, me.a_max);
    }
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      SimVehicle& me = vehicles_[i];
      if (me.route < 0) continue;
      double a = acc[i];
      if (me.v + a * dt < 0) a = -me.v / dt;  // stop exactly, never reverse
      me.a = a;
      if (me.script >= 0) runs_[static_cast<std::size_t>(me.script)].steps.back().a_mps2 = a;
      const double s_before = me.s_px;
      me.s_px += (me.v * dt + 0.5 * a * dt * dt) / gsd;
      for (auto& yp : yield_points_)  // the last passage of a centre over each yield point (linear in the step)
        if (yp.major == me.route && s_before < yp.s_major_px && me.s_px >= yp.s_major_px)
          yp.last_pass_s = t_ + dt * (yp.s_major_px - s_before) / (me.s_px - s_before);
      me.v += a * dt;
      place(me);
      if (me.script >= 0) runs_[static_cast<std::size_t>(me.script)].steps.push_back({t_ + dt, me.s_px, me.v, 0});
      const Route& rt = layout_.routes[static_cast<std::size_t>(me.route)];
      if (!rt.yield_to.empty() && std::isnan(me.arrived_s) && me.v < 5 / 3.6 &&
          (rt.stop_s_px - me.s_px) * gsd - me.length_m / 2 < 15)
        me.arrived_s = t_ + dt;
      if (me.s_px >= layout_.routes[static_cast<std::size_t>(me.route)].path.length()) me.done = true;
    }
    std::erase_if(vehicles_, [](const SimVehicle& v) { return v.done; });
    t_ += dt;
  }

  [[nodiscard]] const std::vector<SimVehicle>& vehicles() const noexcept { return vehicles_; }
  [[nodiscard]] double time() const noexcept { return t_; }
  [[nodiscard]] const Layout& layout() const noexcept { return layout_; }
  /// Positions `v` on its route at its arc length (centre and heading).
  void place(SimVehicle& v) const {
    const Path& p = layout_.routes[static_cast<std::size_t>(v.route)].path;
    v.pos = p.point(v.s_px);
    v.heading = p.heading(v.s_px);
    if (v.lc_offset_px != 0) {  // cosine ease from the neighbour lane into the route's lane
      const double t = std::clamp((v.s_px - v.lc_start_px) / v.lc_length_px, 0.0, 1.0);
      const double off = v.lc_offset_px * 0.5 * (1 + std::cos(M_PI * t));
      const double slope = t > 0 && t < 1 ? -v.lc_offset_px * 0.5 * M_PI * std::sin(M_PI * t) / v.lc_length_px : 0;
      v.pos += off * Vec2(-std::sin(v.heading), std::cos(v.heading));
      v.heading += std::atan(slope);
    }
  }

 private:
  double draw_gap(std::size_t r) {
    const double rate = layout_.routes[r].flow_veh_per_h * o_.flow_scale / 3600.0;
    if (rate <= 0) return std::numeric_limits<double>::infinity();
    return t_ - std::log(1.0 - rng_.uniform01()) / rate;
  }
  SimVehicle new_vehicle(int route) {
    SimVehicle v;
    v.uid = next_uid_++;
    v.route = route;
    double u = rng_.uniform01(), c = 0;
    v.class_id = 0;
    for (int k = 0; k < 4; ++k) {
      c += o_.class_probs[k];
      if (u < c) {
        v.class_id = k;
        break;
      }
    }
    if (sizes_[static_cast<std::size_t>(v.class_id)].empty()) v.class_id = 0;
    const auto& pool = sizes_[static_cast<std::size_t>(v.class_id)];
    v.sprite = static_cast<int>(rng_.randint(0, static_cast<std::int64_t>(pool.size())));
    v.length_m = pool[static_cast<std::size_t>(v.sprite)].first * o_.gsd_m_per_px;
    v.width_m = pool[static_cast<std::size_t>(v.sprite)].second * o_.gsd_m_per_px;
    const bool heavy = v.class_id == 1 || v.class_id == 2;
    v.v0 = std::max(5.0, rng_.normal(o_.desired_speed_kmh, o_.desired_speed_sd_kmh) / 3.6 * (heavy ? 0.9 : 1.0));
    v.a_max = heavy ? o_.max_accel_heavy : o_.max_accel_car * (v.class_id == 3 ? 1.3 : 1.0);
    if (route >= 0 && o_.lane_change_share > 0 && !neighbours_[static_cast<std::size_t>(route)].empty() &&
        rng_.uniform01() < o_.lane_change_share) {
      const auto& nb = neighbours_[static_cast<std::size_t>(route)];
      v.lc_offset_px = nb[static_cast<std::size_t>(rng_.randint(0, static_cast<std::int64_t>(nb.size())))];
      v.lc_length_px = o_.lane_change_length_m / o_.gsd_m_per_px;
      // done 10 m before the stop line, started anywhere before that
      const double latest =
          layout_.routes[static_cast<std::size_t>(route)].stop_s_px - v.lc_length_px - 10 / o_.gsd_m_per_px;
      v.lc_start_px = latest > 0 ? rng_.uniform(0, latest) : 0;
    }
    return v;
  }
  /// Per route: the signed lateral offsets (px, along the left normal at the start) of the other
  /// routes' entry lanes that start beside it in the same direction, 1.5-5 m away.
  void find_neighbour_lanes() {
    const double gsd = o_.gsd_m_per_px;
    neighbours_.assign(layout_.routes.size(), {});
    for (std::size_t r = 0; r < layout_.routes.size(); ++r) {
      const Path& a = layout_.routes[r].path;
      const double h = a.heading(0);
      const Vec2 u(std::cos(h), std::sin(h)), n(-u.y(), u.x());
      for (std::size_t q = 0; q < layout_.routes.size(); ++q) {
        const Path& b = layout_.routes[q].path;
        if (q == r || std::cos(b.heading(0) - h) < 0.995) continue;
        const Vec2 d = (b.point(0) - a.point(0)) * gsd;
        const double lat = d.dot(n);
        if (std::abs(d.dot(u)) < 5 && std::abs(lat) >= 1.5 && std::abs(lat) <= 5) {
          const double px = lat / gsd;
          if (std::none_of(neighbours_[r].begin(), neighbours_[r].end(),
                           [&](double x) { return std::abs(x - px) < 1; }))
            neighbours_[r].push_back(px);
        }
      }
    }
  }
  void spawn() {
    for (std::size_t k = 0; k < scripts_.size(); ++k) {
      const ScriptedDrive& sd = scripts_[k];
      const double enter = sd.pass_time_s - sd.pass_s_px * o_.gsd_m_per_px / sd.speed_mps;
      ScriptedRun& run = runs_[k];
      if (run.uid >= 0 || t_ < enter) continue;
      SimVehicle v;
      v.uid = next_uid_++, v.route = sd.route, v.class_id = 0, v.sprite = 0, v.script = static_cast<int>(k);
      v.length_m = sizes_[0][0].first * o_.gsd_m_per_px, v.width_m = sizes_[0][0].second * o_.gsd_m_per_px;
      v.v = v.v0 = sd.speed_mps, v.a_max = o_.max_accel_car;
      v.s_px = (t_ - enter) * sd.speed_mps / o_.gsd_m_per_px;
      place(v);
      vehicles_.push_back(v);
      run.uid = v.uid, run.length_m = v.length_m, run.width_m = v.width_m;
      run.steps.push_back({t_, v.s_px, v.v, 0});
    }
    for (std::size_t r = 0; r < layout_.routes.size(); ++r) {
      if (t_ < next_arrival_[r]) continue;
      // room at the path start?
      double last_s = std::numeric_limits<double>::infinity(), last_v = 0, last_len = 0;
      for (const auto& v : vehicles_)
        if (v.route == static_cast<int>(r) && v.s_px < last_s) last_s = v.s_px, last_v = v.v, last_len = v.length_m;
      SimVehicle v = new_vehicle(static_cast<int>(r));
      const double gap = std::isfinite(last_s) ? last_s * o_.gsd_m_per_px - (last_len + v.length_m) / 2 : 1e9;
      if (gap < o_.min_gap_m + 4) {
        --next_uid_;  // retry next step with a fresh draw
        continue;
      }
      v.v = std::isfinite(last_s) ? std::min(v.v0, std::max(last_v, 0.0) + std::max(0.0, gap - 10) * 0.3) : v.v0;
      v.v = std::min(v.v, speed_limit(static_cast<int>(r), 0));
      if (!layout_.routes[r].yield_to.empty())
        v.critical_gap_s = o_.critical_gap_median_s * std::exp(o_.critical_gap_sd_log * rng_.normal(0, 1));
      place(v);
      vehicles_.push_back(v);
      next_arrival_[r] = draw_gap(r);
    }
  }
  /// The points where a yielding route's path crosses a route it yields to.
  struct YieldPoint {
    int minor = 0, major = 0;
    double s_major_px = 0;
    double last_pass_s = -std::numeric_limits<double>::infinity();  ///< last centre passage (simulator s)
  };
  void find_yield_points() {
    for (std::size_t r = 0; r < layout_.routes.size(); ++r)
      for (const int q : layout_.routes[r].yield_to) {
        if (q < 0 || static_cast<std::size_t>(q) >= layout_.routes.size())
          throw make_error({"", 0, "yield_to"}, "no such route", value_text(q));
        const auto c = first_crossing(layout_.routes[r].path, layout_.routes[static_cast<std::size_t>(q)].path);
        if (!c) throw make_error({"", 0, "yield_to"}, "the paths do not cross", value_text(r) + " " + value_text(q));
        yield_points_.push_back({static_cast<int>(r), q, c->s_b_px});
      }
  }
  /// Whether the driver `me`, standing at its stop line, may go: at every point where it crosses a
  /// route it yields to, no vehicle of that route covers the point, and the time from the last
  /// passage there (or from its own arrival, if later) to the next one (at the current speeds) is
  /// at least its critical gap.
  [[nodiscard]] bool gap_open(const SimVehicle& me) const {
    const double gsd = o_.gsd_m_per_px;
    for (const YieldPoint& yp : yield_points_) {
      if (yp.minor != me.route) continue;
      double next = std::numeric_limits<double>::infinity();
      for (const SimVehicle& o : vehicles_) {
        if (o.route != yp.major) continue;
        const double ahead_m = (yp.s_major_px - o.s_px) * gsd;                // centre to the point
        if (std::abs(ahead_m) < (o.length_m + me.width_m) / 2) return false;  // on the point
        if (ahead_m > 0) next = std::min(next, t_ + ahead_m / std::max(o.v, 0.1));
      }
      const double start = std::max(yp.last_pass_s, me.arrived_s);
      if (next - start < me.critical_gap_s) return false;
    }
    return true;
  }
  [[nodiscard]] double idm_free(const SimVehicle& me, double v0) const {
    return me.a_max * (1 - std::pow(me.v / std::max(v0, 0.1), 4));
  }
  [[nodiscard]] double idm(const SimVehicle& me, double v0, double gap_m, double dv) const {
    const double s_star = o_.min_gap_m + std::max(0.0, me.v * o_.time_headway_s +
                                                           me.v * dv / (2 * std::sqrt(me.a_max * o_.comfort_decel)));
    const double g = std::max(gap_m, 0.05);
    return me.a_max * (1 - std::pow(me.v / std::max(v0, 0.1), 4) - (s_star / g) * (s_star / g));
  }
  void build_speed_limits() {
    // v_lim(s) = min over the road ahead of sqrt(v_curve^2 + 2 b d): drivers slow down before curves.
    limits_.resize(layout_.routes.size());
    for (std::size_t r = 0; r < layout_.routes.size(); ++r) {
      const Path& p = layout_.routes[r].path;
      const auto n = static_cast<std::size_t>(std::ceil(p.length() / kLimitStepPx)) + 1;
      std::vector<double> lim(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double kappa = p.curvature(static_cast<double>(i) * kLimitStepPx) / o_.gsd_m_per_px;  // 1/m
        lim[i] = kappa > 1e-6 ? std::sqrt(o_.lateral_accel / kappa) : 1e9;
      }
      for (std::size_t i = n - 1; i-- > 0;)
        lim[i] = std::min(
            lim[i], std::sqrt(lim[i + 1] * lim[i + 1] + 2 * 0.8 * o_.comfort_decel * kLimitStepPx * o_.gsd_m_per_px));
      limits_[r] = std::move(lim);
    }
  }
  [[nodiscard]] double speed_limit(int route, double s_px) const {
    const auto& l = limits_[static_cast<std::size_t>(route)];
    const auto i = std::min(l.size() - 1, static_cast<std::size_t>(std::max(0.0, s_px) / kLimitStepPx));
    return l[i];
  }

  static constexpr double kLimitStepPx = 10;
  Layout layout_;
  SpriteSizes sizes_;
  TrafficOptions o_;
  Rng rng_;
  std::vector<SimVehicle> vehicles_;
  std::vector<double> next_arrival_;
  std::vector<std::vector<double>> limits_;
  std::vector<std::vector<double>> neighbours_;  ///< per route: lateral offsets of the lanes beside it (px)
  std::vector<ScriptedDrive> scripts_;
  std::vector<ScriptedRun> runs_;  ///< per scripted vehicle
  std::vector<YieldPoint> yield_points_;
  double t_ = 0, offset_s_ = 0;
  int next_uid_ = 0;
};

}  // namespace geotrack::sim
