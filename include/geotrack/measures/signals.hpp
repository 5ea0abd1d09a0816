// SPDX-License-Identifier: MIT
/// @file Signal timing from the trajectories: the green starts of each approach inferred from the
/// queue's start of motion, the discharge headways of the queued vehicles per lane and cycle at
/// the entry line, the saturation headway from the 5th queued vehicle on (HCM), the start-up lost
/// time and the saturation flow (docs/measures.md, "Signals").
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "geotrack/core/numeric.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/stops.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::measures {

struct SignalOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0; default 29.97
  /// Starts of motion of an approach's queued vehicles further apart than this begin a new green
  /// (s), > 0; default 20 (shorter than any red of a signal with two or more phases).
  double cycle_gap_s = 20;
  /// Entry crossings further apart along the entry line than this are in different lanes (m),
  /// > 0; default 1.5 (half a narrow lane).
  double lane_split_m = 1.5;
  /// Queue position of the first headway at saturation, >= 2; default 5 (HCM: the first four
  /// vehicles' headways include the start-up lost time).
  int first_saturated = 5;
  /// The start of motion is extrapolated from the times at which the vehicle has moved these
  /// distances from where it stood (m), 0 < near < far; defaults 1 and 4.
  double near_m = 1, far_m = 4;
  /// Taken from the first start of motion to give the green start (s), >= 0; default 0: the
  /// green start is when the queue moves, the drivers' reaction time belongs to the red.
  double reaction_s = 0;
  /// A stop is the vehicle's place in the queue only when it ends at most this long before the
  /// entry crossing (s), > 0; default 30 (the back of a long queue drives up to the line).
  double max_departure_s = 30;
};

inline void validate(const SignalOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.cycle_gap_s > 0)) throw make_error({"", 0, "cycle_gap_s"}, "must be > 0", value_text(o.cycle_gap_s));
  if (!(o.lane_split_m > 0)) throw make_error({"", 0, "lane_split_m"}, "must be > 0", value_text(o.lane_split_m));
  if (o.first_saturated < 2)
    throw make_error({"", 0, "first_saturated"}, "must be >= 2", value_text(o.first_saturated));
  if (!(o.near_m > 0 && o.far_m > o.near_m))
    throw make_error({"", 0, "near_m"}, "needs 0 < near_m < far_m", value_text(o.near_m) + ", " + value_text(o.far_m));
  if (!(o.reaction_s >= 0)) throw make_error({"", 0, "reaction_s"}, "must be >= 0", value_text(o.reaction_s));
  if (!(o.max_departure_s > 0))
    throw make_error({"", 0, "max_departure_s"}, "must be > 0", value_text(o.max_departure_s));
}

/// One queued vehicle leaving at a green: it stood before its entry line and crossed it.
struct Discharge {
  TrackId vehicle = 0;  ///< its journey's first Vehicle_ID
  ClassId vehicle_class = 0;
  int gate = -1;          ///< the entry gate
  std::size_t green = 0;  ///< index into SignalTimings::greens
  int lane = 0;           ///< lane at the entry line, 0-based along the gate's points
  int position = 0;       ///< 1-based place in its lane's queue at this green
  double start_of_motion_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN when not measurable
  double crossing_s = 0;                                                ///< its entry crossing (s)
  double headway_s = 0;  ///< crossing minus the previous one in the lane (the green start for position 1)
};

/// One green of one approach, seen from its queue.
struct GreenStart {
  int gate = -1;
  double start_s = 0;          ///< the first start of motion minus reaction_s (s)
  std::size_t queued = 0;      ///< queued vehicles that left at it
  double last_crossing_s = 0;  ///< the last of them crossing the entry line (s)
};

/// Saturation of one lane of one approach over all greens.
struct LaneSaturation {
  int gate = -1;
  int lane = 0;
  double offset_m = 0;                 ///< median crossing position along the entry line (m from its first point)
  std::size_t greens = 0;              ///< greens at which the lane had a queue
  std::size_t saturated_headways = 0;  ///< headways at queue positions >= first_saturated
  double saturation_headway_s = std::numeric_limits<double>::quiet_NaN();     ///< their mean
  double saturation_headway_se_s = std::numeric_limits<double>::quiet_NaN();  ///< its standard error
  double saturation_flow_vph = std::numeric_limits<double>::quiet_NaN();      ///< 3600 / saturation headway
  /// Mean over the greens with a queue of >= first_saturated - 1 vehicles of
  /// sum_{i < first_saturated} (h_i - saturation headway) (s).
  double startup_lost_time_s = std::numeric_limits<double>::quiet_NaN();
};

struct SignalTimings {
  std::vector<GreenStart> greens;     ///< by gate, then time
  std::vector<Discharge> discharges;  ///< by green, lane, position
  std::vector<LaneSaturation> lanes;  ///< by gate, lane
};

namespace detail {

/// Time (s) at which the path from `p0` first reaches distance `dist` (linear between rows), NaN
/// when it never does or when a step before is longer than `max_step_s` (a departure out of
/// view). `pos`/`t` are the vehicle's rows from where it stood on.
[[nodiscard]] inline double time_at_distance(const std::vector<Vec2>& pos, const std::vector<double>& t, const Vec2& p0,
                                             double dist, double max_step_s) {
  double prev = 0;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    if (k > 0 && t[k] - t[k - 1] > max_step_s) return std::numeric_limits<double>::quiet_NaN();
    const double r = (pos[k] - p0).norm();
    if (r >= dist) {
      if (k == 0) return t[0];
      const double u = (dist - prev) / (r - prev);
      return t[k - 1] + u * (t[k] - t[k - 1]);
    }
    prev = r;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace detail

/// Greens, discharges and lane saturation of every approach.
///
/// A journey is queued at its entry when one of its stops began before its entry crossing and
/// ended at most `max_departure_s` before it; its last such stop is the one it left at the green.
/// Where it stood is the component-wise median of that stop's last run of rows below the stop
/// speed (a stop that crawls up with its queue stands in several places); its start of motion t0
/// comes from the times t1, t2 at which it has moved `near_m` and `far_m` from there, assuming a
/// constant acceleration from rest: sqrt(d) grows linearly in t, so
/// t0 = (sqrt(far) t1 - sqrt(near) t2) / (sqrt(far) - sqrt(near)), kept between the start of that
/// run and t1; a departure across a gap of more than three frames in its rows has none. The queued vehicles of an
/// approach, ordered by start of motion, form one green while successive starts are at most
/// `cycle_gap_s` apart; the green starts at the first start of motion minus `reaction_s`. Lanes:
/// the entry crossings' positions along the entry line, split where neighbours are more than
/// `lane_split_m` apart. Per green and lane the queued vehicles in crossing order have headways
/// h_1 = crossing_1 - green start and h_i = crossing_i - crossing_{i-1} (vehicle centres).
/// O(rows + journeys log journeys); single-threaded.
/// @throws Error for invalid options.
[[nodiscard]] inline SignalTimings signal_timings(const DatasetTable& d, const std::vector<Gate>& gates,
                                                  const std::vector<GateCrossing>& crossings, const JourneySet& js,
                                                  const std::vector<VehicleStop>& stops, const SignalOptions& o = {},
                                                  const StopOptions& so = {}) {
  validate(o);
  SignalTimings out;
  const detail::VehicleRows vr = detail::vehicle_rows(d);
  const auto span_of = detail::spans_by_vehicle(d, vr);
  std::map<TrackId, std::vector<const VehicleStop*>> stops_of;
  for (const VehicleStop& s : stops) stops_of[s.vehicle].push_back(&s);

  std::multimap<TrackId, const GateCrossing*> crossings_of;
  for (const GateCrossing& c : crossings) crossings_of.emplace(c.vehicle, &c);
  // a vehicle's position at a sub-frame frame (linear between its rows); NaN outside them
  const auto position_at = [&](TrackId id, double frame) {
    const auto [first, count] = span_of.at(id);
    for (std::size_t r = first; r + 1 < first + count; ++r) {
      const std::size_t i = vr.order[r], i2 = vr.order[r + 1];
      const double fa = static_cast<double>(d.frame[i]), fb = static_cast<double>(d.frame[i2]);
      if (fa <= frame && fb >= frame) {
        const Vec2 p(d.local_x[i], d.local_y[i]), p2(d.local_x[i2], d.local_y[i2]);
        return Vec2(p + (p2 - p) * (fb > fa ? (frame - fa) / (fb - fa) : 0.0));
      }
    }
    return Vec2(std::numeric_limits<double>::quiet_NaN(), 0);
  };

  struct Queued {
    std::size_t journey;
    int gate;
    double t0, crossing, along;
    [[nodiscard]] double key() const { return std::isfinite(t0) ? t0 : crossing; }
  };
  std::vector<Queued> queued;
  std::vector<Vec2> pos;
  std::vector<double> tt, xs, ys;
  for (std::size_t k = 0; k < js.journeys.size(); ++k) {
    const Journey& j = js.journeys[k];
    if (j.entry_gate < 0 || !std::isfinite(j.entry_s)) continue;
    const auto gate = static_cast<std::size_t>(j.entry_gate);
    const VehicleStop* last = nullptr;
    const GateCrossing* entry = nullptr;
    for (TrackId id : j.pieces) {
      if (const auto it = stops_of.find(id); it != stops_of.end())
        for (const VehicleStop* s : it->second)
          if (s->start_s < j.entry_s && (!last || s->start_s > last->start_s)) last = s;
      for (auto [it, end] = crossings_of.equal_range(id); it != end; ++it)
        if (it->second->gate == gate && it->second->time_s == j.entry_s) entry = it->second;
    }
    if (!last || !entry || j.entry_s - last->end_s > o.max_departure_s) continue;
    const Vec2 at = position_at(entry->vehicle, entry->frame);
    if (!at.allFinite()) continue;
    const double along = traffic::detail::project_onto(gates[gate].points, at).s;
    // where it stood last: the component-wise median of the stop's last run of rows below the
    // stop speed (a stop that crawls forward with its queue has several places); then its way on
    const auto [first, count] = span_of.at(last->vehicle);
    pos.clear(), tt.clear(), xs.clear(), ys.clear();
    std::size_t from = 0;
    bool standing = false;
    for (std::size_t r = first; r < first + count; ++r) {
      const std::size_t i = vr.order[r];
      const double t = static_cast<double>(d.frame[i]) / o.fps;
      const Vec2 p(d.local_x[i], d.local_y[i]);
      if (t < last->start_s - 1e-9 || !p.allFinite()) continue;
      const bool slow = t < last->end_s && d.speed_kmh[i] < so.stop_kmh;
      if (slow && !standing) xs.clear(), ys.clear(), from = pos.size();
      if (slow) xs.push_back(p.x()), ys.push_back(p.y());
      standing = slow;
      pos.push_back(p), tt.push_back(t);
    }
    double t0 = std::numeric_limits<double>::quiet_NaN();
    if (!xs.empty() && !last->at_end) {
      const Vec2 stood(percentile_linear(xs, 50), percentile_linear(ys, 50));
      // from its last row near that point while it still stood
      const double run_start = tt[from];
      for (std::size_t m = from; m < tt.size() && tt[m] < last->end_s; ++m)
        if ((pos[m] - stood).norm() < o.near_m / 2) from = m;
      const std::vector<Vec2> p(pos.begin() + static_cast<std::ptrdiff_t>(from), pos.end());
      const std::vector<double> t(tt.begin() + static_cast<std::ptrdiff_t>(from), tt.end());
      // rows at most three frames apart: a departure in a gap of the track has no start of motion
      const double max_step = 3.5 / o.fps;
      const double t1 = detail::time_at_distance(p, t, stood, o.near_m, max_step);
      const double t2 = detail::time_at_distance(p, t, stood, o.far_m, max_step);
      if (std::isfinite(t1) && std::isfinite(t2)) {
        const double a = std::sqrt(o.near_m), b = std::sqrt(o.far_m);
        // not before it last came to stand (a rolling start extrapolates too far back)
        t0 = std::clamp((b * t1 - a * t2) / (b - a), run_start, t1);
      }
    }
    queued.push_back({k, j.entry_gate, t0, j.entry_s, along});
  }

  // greens per approach: starts of motion at most cycle_gap_s apart
  std::sort(queued.begin(), queued.end(),
            [](const Queued& a, const Queued& b) { return a.gate != b.gate ? a.gate < b.gate : a.key() < b.key(); });
  std::vector<std::size_t> green_of(queued.size());
  for (std::size_t k = 0; k < queued.size(); ++k) {
    const Queued& q = queued[k];
    const bool fresh = k == 0 || queued[k - 1].gate != q.gate || q.key() - queued[k - 1].key() > o.cycle_gap_s;
    if (fresh) out.greens.push_back({q.gate, std::numeric_limits<double>::infinity(), 0, 0});
    GreenStart& g = out.greens.back();
    if (std::isfinite(q.t0)) g.start_s = std::min(g.start_s, q.t0 - o.reaction_s);
    ++g.queued;
    g.last_crossing_s = std::max(g.last_crossing_s, q.crossing);
    green_of[k] = out.greens.size() - 1;
  }
  for (GreenStart& g : out.greens)
    if (!std::isfinite(g.start_s)) g.start_s = std::numeric_limits<double>::quiet_NaN();

  // lanes per approach: crossing positions along the entry line split at gaps
  std::map<int, std::vector<std::size_t>> by_gate;
  for (std::size_t k = 0; k < queued.size(); ++k) by_gate[queued[k].gate].push_back(k);
  std::vector<int> lane_of(queued.size(), 0);
  for (auto& [g, ks] : by_gate) {
    const int gate = g;  // a structured binding is not captured by a lambda before C++20's P1091 (Clang 14)
    std::sort(ks.begin(), ks.end(), [&](std::size_t a, std::size_t b) { return queued[a].along < queued[b].along; });
    int lane = 0;
    std::vector<double> offsets;
    const auto close_lane = [&] {
      LaneSaturation ls;
      ls.gate = gate, ls.lane = lane;
      std::nth_element(offsets.begin(), offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2),
                       offsets.end());
      ls.offset_m = offsets[offsets.size() / 2];
      out.lanes.push_back(ls);
      offsets.clear();
    };
    for (std::size_t m = 0; m < ks.size(); ++m) {
      if (m > 0 && queued[ks[m]].along - queued[ks[m - 1]].along > o.lane_split_m) close_lane(), ++lane;
      lane_of[ks[m]] = lane;
      offsets.push_back(queued[ks[m]].along);
    }
    if (!offsets.empty()) close_lane();
  }

  // discharges: per green and lane in crossing order
  std::vector<std::size_t> order(queued.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (green_of[a] != green_of[b]) return green_of[a] < green_of[b];
    if (lane_of[a] != lane_of[b]) return lane_of[a] < lane_of[b];
    return queued[a].crossing < queued[b].crossing;
  });
  for (std::size_t m = 0; m < order.size(); ++m) {
    const std::size_t k = order[m];
    const Queued& q = queued[k];
    const Journey& j = js.journeys[q.journey];
    const bool first = m == 0 || green_of[order[m - 1]] != green_of[k] || lane_of[order[m - 1]] != lane_of[k];
    Discharge x;
    x.vehicle = j.pieces.front(), x.vehicle_class = j.vehicle_class, x.gate = q.gate, x.green = green_of[k];
    x.lane = lane_of[k], x.start_of_motion_s = q.t0, x.crossing_s = q.crossing;
    x.position = first ? 1 : out.discharges.back().position + 1;
    x.headway_s = q.crossing - (first ? out.greens[green_of[k]].start_s : out.discharges.back().crossing_s);
    out.discharges.push_back(x);
  }

  // saturation per lane: pooled headways from first_saturated on, then the lost time per green
  for (LaneSaturation& ls : out.lanes) {
    std::vector<double> h;
    std::map<std::size_t, std::vector<double>> early;  // green -> headways before first_saturated
    std::map<std::size_t, int> depth;
    for (const Discharge& x : out.discharges) {
      if (x.gate != ls.gate || x.lane != ls.lane || !std::isfinite(x.headway_s)) continue;
      depth[x.green] = std::max(depth[x.green], x.position);
      if (x.position >= o.first_saturated)
        h.push_back(x.headway_s);
      else
        early[x.green].push_back(x.headway_s);
    }
    ls.greens = depth.size();
    ls.saturated_headways = h.size();
    if (h.empty()) continue;
    double s = 0, s2 = 0;
    for (double v : h) s += v;
    const double mean = s / static_cast<double>(h.size());
    for (double v : h) s2 += (v - mean) * (v - mean);
    ls.saturation_headway_s = mean;
    ls.saturation_headway_se_s =
        h.size() > 1 ? std::sqrt(s2 / static_cast<double>(h.size() - 1) / static_cast<double>(h.size())) : 0.0;
    ls.saturation_flow_vph = 3600.0 / mean;
    double lost = 0;
    std::size_t n = 0;
    for (const auto& [g, hs] : early)
      if (static_cast<int>(hs.size()) == o.first_saturated - 1) {
        for (double v : hs) lost += v - mean;
        ++n;
      }
    if (n > 0) ls.startup_lost_time_s = lost / static_cast<double>(n);
  }
  return out;
}

}  // namespace geotrack::measures
