// SPDX-License-Identifier: MIT
/// @file Queues per approach over time: the vehicles that stand (a stop of find_stops) before
/// they cross their journey's entry line, counted every `step_s`, and the back of the queue, the
/// largest distance from the entry line to a queued vehicle's rear; the maximum and the 95th
/// percentile of the back of queue per approach, and the time the queue spills back beyond a
/// limit (docs/measures.md, "Queues").
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "geotrack/core/numeric.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/stops.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::measures {

struct QueueOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0; default 29.97
  double step_s = 1;              ///< sampling interval of the queue (s), > 0; default 1
  /// A vehicle still queued when the recording ends (it crosses no gate) joins the approach whose
  /// entry line its direction of travel meets within this distance ahead (m), > 0; default 150.
  double max_ahead_m = 150;
  /// Spillback: the distance from the entry line at which the queue blocks what lies upstream (an
  /// upstream intersection or access, m), > 0; NaN (default): the edge of the view, where the
  /// queue may go on unseen: the median distance from the line at which the approach's vehicles
  /// are first seen, less one queued vehicle's spacing (7 m).
  double spillback_m = std::numeric_limits<double>::quiet_NaN();
};

inline void validate(const QueueOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.step_s > 0) || !std::isfinite(o.step_s))
    throw make_error({"", 0, "step_s"}, "must be > 0", value_text(o.step_s));
  if (!(o.max_ahead_m > 0) || !std::isfinite(o.max_ahead_m))
    throw make_error({"", 0, "max_ahead_m"}, "must be > 0", value_text(o.max_ahead_m));
  if (!std::isnan(o.spillback_m) && !(o.spillback_m > 0 && std::isfinite(o.spillback_m)))
    throw make_error({"", 0, "spillback_m"}, "must be > 0 (or NaN: the edge of the view)", value_text(o.spillback_m));
}

/// The queue of one approach at one instant.
struct QueueSample {
  double time_s = 0;  ///< s from frame 0 (a multiple of step_s)
  int gate = -1;      ///< the approach's entry gate (index into the gates)
  std::size_t vehicles = 0;
  double back_m = 0;       ///< entry line to the rear of the farthest queued vehicle (m), 0 without one
  bool spillback = false;  ///< the back of queue at or beyond the approach's spillback limit
};

/// One approach's queue over the recording.
struct ApproachQueue {
  int gate = -1;
  std::size_t max_vehicles = 0;
  double mean_vehicles = 0;
  double max_back_m = 0, p95_back_m = 0;  ///< over the samples (NumPy's linear percentile)
  double queued_vehicle_s = 0;            ///< vehicle-seconds spent in the queue
  /// The median distance from the entry line at which its vehicles are first seen (m): the view's
  /// reach upstream.
  double observed_m = std::numeric_limits<double>::quiet_NaN();
  double spillback_limit_m = std::numeric_limits<double>::quiet_NaN();  ///< QueueOptions::spillback_m
  double spillback_s = 0;  ///< time with the back of queue at the limit (samples x step)
};

struct Queues {
  double step_s = 1;
  std::vector<QueueSample> samples;       ///< time-major, then gate
  std::vector<ApproachQueue> approaches;  ///< gates that are some journey's entry, ascending
};

/// The queue of every approach (a gate that is some journey's entry) every `step_s` from the
/// first to the last frame. A vehicle is in its approach's queue while it stands (a stop of
/// `stops`, whose hysteresis decides when it starts and ends) before its journey's entry
/// crossing and is seen at the sample (out of view it is not counted); its distance is that of its
/// row at the sample to the entry gate (m), plus half its length. A vehicle that crosses no gate
/// before the recording ends joins the approach ahead of it (QueueOptions::max_ahead_m); one that
/// never moves (parked) is in no queue. O(rows + samples x approaches); single-threaded.
/// @throws Error for invalid options.
[[nodiscard]] inline Queues queue_lengths(const DatasetTable& d, const std::vector<Gate>& gates, const JourneySet& js,
                                          const std::vector<VehicleStop>& stops, const QueueOptions& o = {}) {
  validate(o);
  Queues q;
  q.step_s = o.step_s;
  if (d.empty()) return q;
  std::map<TrackId, std::size_t> journey_of;
  std::vector<int> approach_gates;
  for (std::size_t k = 0; k < js.journeys.size(); ++k) {
    for (TrackId id : js.journeys[k].pieces) journey_of[id] = k;
    if (js.journeys[k].entry_gate >= 0) approach_gates.push_back(js.journeys[k].entry_gate);
  }
  std::sort(approach_gates.begin(), approach_gates.end());
  approach_gates.erase(std::unique(approach_gates.begin(), approach_gates.end()), approach_gates.end());
  std::vector<int> slot(gates.size(), -1);
  for (std::size_t a = 0; a < approach_gates.size(); ++a)
    slot[static_cast<std::size_t>(approach_gates[a])] = static_cast<int>(a);

  const auto [lo, hi] = std::minmax_element(d.frame.begin(), d.frame.end());
  const double t_lo = static_cast<double>(*lo) / o.fps, t_hi = static_cast<double>(*hi) / o.fps;
  const auto k0 = static_cast<long long>(std::ceil(t_lo / o.step_s - 1e-9));
  const auto k1 = static_cast<long long>(std::floor(t_hi / o.step_s + 1e-9));
  const std::size_t n = k1 >= k0 ? static_cast<std::size_t>(k1 - k0 + 1) : 0;
  const std::size_t na = approach_gates.size();
  q.samples.resize(n * na);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t a = 0; a < na; ++a)
      q.samples[k * na + a] = {static_cast<double>(k0 + static_cast<long long>(k)) * o.step_s, approach_gates[a], 0,
                               0.0};

  // rows of each vehicle, by frame
  const detail::VehicleRows vr = detail::vehicle_rows(d);
  const auto span_of = detail::spans_by_vehicle(d, vr);
  // the vehicle's row of the sample's frame (the last row at or before t, at most one frame
  // earlier); -1 when it is not seen then
  const auto row_at = [&](TrackId id, double t) -> std::ptrdiff_t {
    const auto [first, count] = span_of.at(id);
    const auto b = vr.order.begin() + static_cast<std::ptrdiff_t>(first), e = b + static_cast<std::ptrdiff_t>(count);
    const double f = t * o.fps + 1e-6;
    auto it = std::upper_bound(b, e, f, [&](double x, std::size_t i) { return x < static_cast<double>(d.frame[i]); });
    if (it == b || f - static_cast<double>(d.frame[*(it - 1)]) > 1 + 2e-6) return -1;
    return static_cast<std::ptrdiff_t>(*(it - 1));
  };
  // a journey that crosses no gate before the recording ends (queued at its end): the approach
  // line that its direction of travel (first row to last) meets within max_ahead_m ahead of its
  // last row, crossed inward; -1 when none
  const auto pending_entry = [&](const Journey& j) -> int {
    const auto& [f0, c0] = span_of.at(j.pieces.front());
    const auto& [f1, c1] = span_of.at(j.pieces.back());
    const std::size_t r0 = vr.order[f0], r1 = vr.order[f1 + c1 - 1];
    const Vec2 p0(d.local_x[r0], d.local_y[r0]), p1(d.local_x[r1], d.local_y[r1]);
    const Vec2 step = p1 - p0;
    if (!step.allFinite() || step.norm() < 1) return -1;
    const Vec2 far = p1 + step.normalized() * o.max_ahead_m;
    int best = -1;
    double best_t = 2;
    for (int gi : approach_gates) {
      const Gate& g = gates[static_cast<std::size_t>(gi)];
      if (g.kind != GateKind::line || g.inward.dot(step) <= 0) continue;
      for (std::size_t i = 0; i + 1 < g.points.size(); ++i) {
        double t = 0, u = 0;
        if (detail::intersect(p1, far, g.points[i], g.points[i + 1], t, u) && t < best_t) best_t = t, best = gi;
      }
    }
    return best;
  };
  for (const VehicleStop& s : stops) {
    const auto jt = journey_of.find(s.vehicle);
    if (jt == journey_of.end()) continue;
    const Journey& j = js.journeys[jt->second];
    int entry = j.entry_gate;
    double entry_s = j.entry_s;
    if (entry < 0 && j.exit_gate < 0) {
      entry = pending_entry(j), entry_s = std::numeric_limits<double>::infinity();
    }
    if (entry < 0 || !(s.start_s < entry_s)) continue;
    const double end = std::min(s.end_s, entry_s);
    const Gate& g = gates[static_cast<std::size_t>(entry)];
    const auto a = static_cast<std::size_t>(slot[static_cast<std::size_t>(entry)]);
    const auto ka = std::max(k0, static_cast<long long>(std::ceil(s.start_s / o.step_s - 1e-9)));
    for (long long k = ka; k <= k1 && static_cast<double>(k) * o.step_s < end; ++k) {
      const std::ptrdiff_t i = row_at(s.vehicle, static_cast<double>(k) * o.step_s);
      if (i < 0) continue;
      const auto r = static_cast<std::size_t>(i);
      const Vec2 p(d.local_x[r], d.local_y[r]);
      if (!p.allFinite()) continue;
      const double len = std::isfinite(d.length_m[r]) ? d.length_m[r] : 0.0;
      QueueSample& x = q.samples[static_cast<std::size_t>(k - k0) * na + a];
      ++x.vehicles;
      x.back_m = std::max(x.back_m, traffic::detail::project_onto(g.points, p).distance + len / 2);
    }
  }
  // the view's reach upstream per approach: its journeys' first rows before the entry line
  std::vector<std::vector<double>> first_seen(na);
  for (const Journey& j : js.journeys) {
    if (j.entry_gate < 0 || slot[static_cast<std::size_t>(j.entry_gate)] < 0) continue;
    const auto it = span_of.find(j.pieces.front());
    if (it == span_of.end()) continue;
    const std::size_t r = vr.order[it->second.first];
    const Vec2 p(d.local_x[r], d.local_y[r]);
    if (p.allFinite())
      first_seen[static_cast<std::size_t>(slot[static_cast<std::size_t>(j.entry_gate)])].push_back(
          traffic::detail::project_onto(gates[static_cast<std::size_t>(j.entry_gate)].points, p).distance);
  }
  for (std::size_t a = 0; a < na; ++a) {
    ApproachQueue aq;
    aq.gate = approach_gates[a];
    if (!first_seen[a].empty()) aq.observed_m = percentile_linear(first_seen[a], 50);
    aq.spillback_limit_m = std::isnan(o.spillback_m) ? aq.observed_m - 7 : o.spillback_m;
    std::vector<double> back(n);
    double sum = 0;
    for (std::size_t k = 0; k < n; ++k) {
      QueueSample& x = q.samples[k * na + a];
      x.spillback = x.vehicles > 0 && x.back_m >= aq.spillback_limit_m;
      aq.spillback_s += x.spillback ? o.step_s : 0.0;
      back[k] = x.back_m, sum += static_cast<double>(x.vehicles);
      aq.max_vehicles = std::max(aq.max_vehicles, x.vehicles);
      aq.max_back_m = std::max(aq.max_back_m, x.back_m);
    }
    aq.mean_vehicles = n > 0 ? sum / static_cast<double>(n) : 0.0;
    aq.queued_vehicle_s = sum * o.step_s;
    aq.p95_back_m = n > 0 ? percentile_linear(back, 95) : 0.0;
    q.approaches.push_back(aq);
  }
  return q;
}

}  // namespace geotrack::measures
