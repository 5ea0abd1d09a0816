// SPDX-License-Identifier: MIT
/// @file Control delay per journey: its travel time from a point upstream of its entry line (where
/// the approach's queue has not reached) to its exit line less its movement's free-flow travel
/// time over the same stretch; the mean per movement, approach and intersection, and the HCM level
/// of service (docs/measures.md, "Delay").
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/dataset.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/gates.hpp"

namespace geotrack::measures {

/// How the intersection is controlled: it picks the HCM's level-of-service thresholds.
enum class IntersectionControl : std::uint8_t {
  signalized,    ///< HCM signalised intersections: A <= 10 s, B <= 20, C <= 35, D <= 55, E <= 80, F above
  unsignalized,  ///< HCM two-way and all-way stop control: A <= 10 s, B <= 15, C <= 25, D <= 35, E <= 50, F above
};
[[nodiscard]] constexpr const char* to_string(IntersectionControl c) noexcept {
  return c == IntersectionControl::signalized ? "signalized" : "unsignalized";
}

/// The HCM level of service of a mean control delay (s/veh): 'A'..'F', '-' for NaN.
[[nodiscard]] inline char level_of_service(double delay_s, IntersectionControl c) noexcept {
  if (!std::isfinite(delay_s)) return '-';
  static constexpr double kSignalized[] = {10, 20, 35, 55, 80};
  static constexpr double kUnsignalized[] = {10, 15, 25, 35, 50};
  const double* limits = c == IntersectionControl::signalized ? kSignalized : kUnsignalized;
  for (int k = 0; k < 5; ++k)
    if (delay_s <= limits[k]) return static_cast<char>('A' + k);
  return 'F';
}

struct DelayOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0; default 29.97
  /// The delay is counted from this far upstream of the entry line (m, along the vehicle's path),
  /// > 0; default 100 (the HCM's control delay includes the deceleration and the time in the
  /// queue before the stop line). Per approach the stretch is shortened to what `coverage` of its
  /// journeys were seen over.
  double upstream_m = 100;
  /// Share of an approach's journeys that must have been seen over its upstream stretch, in (0, 1];
  /// default 0.9 (the rest, first seen closer to the line, get no delay).
  double coverage = 0.9;
  /// The free-flow time of a movement: its stretch cut into pieces of about `piece_m` (m, as a
  /// share of each journey's own length), over each piece this percentile of its journeys' paces
  /// (NumPy's linear percentile), in (0, 100]; default 5: the few that drive a piece unimpeded
  /// (at a signal most vehicles are held somewhere, each piece is driven freely by some).
  double free_flow_percentile = 5;
  double piece_m = 5;  ///< > 0; default 5
  /// Journeys a movement needs for its free-flow time, >= 1; default 5 (fewer: no delay for it).
  std::size_t min_journeys = 5;
  IntersectionControl control = IntersectionControl::signalized;
};

inline void validate(const DelayOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.upstream_m > 0) || !std::isfinite(o.upstream_m))
    throw make_error({"", 0, "upstream_m"}, "must be > 0", value_text(o.upstream_m));
  if (!(o.coverage > 0 && o.coverage <= 1))
    throw make_error({"", 0, "coverage"}, "must be in (0, 1]", value_text(o.coverage));
  if (!(o.free_flow_percentile > 0 && o.free_flow_percentile <= 100))
    throw make_error({"", 0, "free_flow_percentile"}, "must be in (0, 100]", value_text(o.free_flow_percentile));
  if (!(o.piece_m > 0) || !std::isfinite(o.piece_m))
    throw make_error({"", 0, "piece_m"}, "must be > 0", value_text(o.piece_m));
  if (o.min_journeys < 1) throw make_error({"", 0, "min_journeys"}, "must be >= 1", value_text(o.min_journeys));
}

/// One complete journey's delay.
struct JourneyDelay {
  std::size_t journey = 0;  ///< index into the journey set
  double start_s = 0;       ///< when it was its approach's upstream distance before the entry line
  double travel_time_s = 0, free_flow_s = std::numeric_limits<double>::quiet_NaN();
  double delay_s = std::numeric_limits<double>::quiet_NaN();  ///< travel time - free-flow time (may be < 0)
};

/// The delay of one movement (entry line -> exit line).
struct MovementDelay {
  int entry_gate = -1, exit_gate = -1;
  Movement movement = Movement::unknown;
  std::size_t vehicles = 0;                                       ///< complete journeys seen over the whole stretch
  double length_m = std::numeric_limits<double>::quiet_NaN();     ///< mean length of the stretch
  double free_flow_s = std::numeric_limits<double>::quiet_NaN();  ///< over the mean length
  double mean_delay_s = std::numeric_limits<double>::quiet_NaN();
  double p95_delay_s = std::numeric_limits<double>::quiet_NaN();
  char los = '-';
};

/// The vehicle-weighted mean delay of an approach (entry line) or of the whole intersection.
struct GroupDelay {
  int gate = -1;                                                 ///< the entry gate; -1 for the intersection
  double upstream_m = std::numeric_limits<double>::quiet_NaN();  ///< an approach's upstream stretch (m)
  std::size_t vehicles = 0;
  double mean_delay_s = std::numeric_limits<double>::quiet_NaN();
  char los = '-';
};

struct Delays {
  IntersectionControl control = IntersectionControl::signalized;
  std::vector<JourneyDelay> journeys;    ///< complete journeys with a free-flow time, in journey order
  std::vector<MovementDelay> movements;  ///< by entry, then exit gate
  std::vector<GroupDelay> approaches;    ///< by entry gate
  GroupDelay intersection;
  std::size_t movements_without_free_flow = 0;  ///< movements with fewer than min_journeys journeys
  std::size_t journeys_seen_too_late = 0;       ///< complete journeys first seen inside the upstream stretch
};

namespace detail {

/// A journey's way along its path: the distance from its first row (m, a 1-m ruler: a standing
/// vehicle's position noise adds nothing) and the time, at the ruler's points and exactly at its
/// entry and exit crossings, up to the exit; `entry` is the entry crossing's point. Empty when a
/// crossing lies outside its rows.
struct Way {
  std::vector<double> u, t;  ///< distance (m), time (s)
  std::size_t entry = 0;
  /// The time at which it had driven distance `x` (linear between the points); NaN outside.
  [[nodiscard]] double time_at(double x) const {
    if (u.empty() || x < u.front() || x > u.back()) return std::numeric_limits<double>::quiet_NaN();
    const auto k = static_cast<std::size_t>(std::lower_bound(u.begin(), u.end(), x) - u.begin());
    if (k == 0 || u[k] == u[k - 1]) return t[k];
    return t[k - 1] + (t[k] - t[k - 1]) * (x - u[k - 1]) / (u[k] - u[k - 1]);
  }
};

[[nodiscard]] inline Way journey_way(const DatasetTable& d, const VehicleRows& vr,
                                     const std::map<TrackId, std::pair<std::size_t, std::size_t>>& span_of,
                                     const Journey& j, double fps) {
  std::vector<std::size_t> rows;
  for (TrackId id : j.pieces) {
    const auto it = span_of.find(id);
    if (it == span_of.end()) continue;
    const auto [first, count] = it->second;
    for (std::size_t r = first; r < first + count; ++r)
      if (Vec2(d.local_x[vr.order[r]], d.local_y[vr.order[r]]).allFinite()) rows.push_back(vr.order[r]);
  }
  Way w;
  const auto time = [&](std::size_t i) { return static_cast<double>(d.frame[i]) / fps; };
  const auto pos = [&](std::size_t i) { return Vec2(d.local_x[i], d.local_y[i]); };
  if (rows.size() < 2 || !(time(rows.front()) < j.entry_s) || !(j.exit_s <= time(rows.back()))) return w;
  Vec2 anchor = pos(rows[0]);
  w.u.push_back(0), w.t.push_back(time(rows[0]));
  const auto add = [&](const Vec2& p, double t) {
    w.u.push_back(w.u.back() + (p - anchor).norm()), w.t.push_back(t);
    anchor = p;
  };
  bool entered = false;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double t0 = time(rows[k - 1]), t1 = time(rows[k]);
    const Vec2 p0 = pos(rows[k - 1]), p1 = pos(rows[k]);
    const auto at = [&](double t) { return Vec2(p0 + (p1 - p0) * ((t - t0) / (t1 - t0))); };
    if (!entered && j.entry_s <= t1) {
      add(at(j.entry_s), j.entry_s);
      w.entry = w.u.size() - 1, entered = true;
    }
    if (j.exit_s <= t1) {
      add(at(j.exit_s), j.exit_s);
      return w;
    }
    if ((p1 - anchor).norm() >= 1) add(p1, t1);
  }
  return {};
}

}  // namespace detail

/// Control delay of every complete journey: its travel time from `upstream_m` before its entry
/// line (along its path; per approach shortened to the distance `coverage` of its journeys were
/// seen over) to its exit crossing, less its free-flow time over the same stretch: the stretch in
/// pieces of about `piece_m`, each piece's free-flow pace the `free_flow_percentile` of the
/// movement's journeys' paces over it (a curve's slowing is free flow, a queue's is not). Means
/// per movement, approach and intersection, weighted by vehicles, with the HCM level of service
/// of `control`. O(rows + journeys x pieces log journeys); single-threaded.
/// @throws Error for invalid options.
[[nodiscard]] inline Delays control_delays(const DatasetTable& d, const JourneySet& js, const DelayOptions& o = {}) {
  validate(o);
  Delays out;
  out.control = o.control;
  const detail::VehicleRows vr = detail::vehicle_rows(d);
  const auto span_of = detail::spans_by_vehicle(d, vr);

  // each complete journey's way; the approaches' upstream stretches
  std::vector<detail::Way> way(js.journeys.size());
  std::map<int, std::vector<double>> seen;  // entry gate -> distances seen before the line
  for (std::size_t k = 0; k < js.journeys.size(); ++k) {
    const Journey& j = js.journeys[k];
    if (j.status != JourneyStatus::complete || !std::isfinite(j.travel_time_s())) continue;
    way[k] = detail::journey_way(d, vr, span_of, j, o.fps);
    seen[j.entry_gate].push_back(way[k].u.empty() ? 0.0 : way[k].u[way[k].entry]);
  }
  std::map<int, double> upstream;
  for (auto& [gate, v] : seen) upstream[gate] = std::min(o.upstream_m, percentile_linear(v, 100 * (1 - o.coverage)));

  // per movement its journeys seen over the whole stretch: (journey, start distance)
  std::map<std::pair<int, int>, std::vector<std::pair<std::size_t, double>>> by_movement;
  for (std::size_t k = 0; k < js.journeys.size(); ++k) {
    const Journey& j = js.journeys[k];
    if (j.status != JourneyStatus::complete || !std::isfinite(j.travel_time_s())) continue;
    const double u0 = way[k].u.empty() ? -1.0 : way[k].u[way[k].entry] - upstream.at(j.entry_gate);
    if (u0 < 0) {
      ++out.journeys_seen_too_late;
      continue;
    }
    by_movement[{j.entry_gate, j.exit_gate}].emplace_back(k, u0);
  }
  std::map<int, std::pair<double, std::size_t>> approach_sum;
  double all_sum = 0;
  std::size_t all_n = 0;
  for (const auto& [key, ks] : by_movement) {
    MovementDelay m;
    m.entry_gate = key.first, m.exit_gate = key.second, m.vehicles = ks.size();
    m.movement = js.journeys[ks.front().first].movement;
    if (ks.size() < o.min_journeys) {
      ++out.movements_without_free_flow;
      out.movements.push_back(m);
      continue;
    }
    // the pieces: times at equal shares of each journey's stretch; per piece the percentile pace
    double mean_len = 0;
    for (const auto& [k, u0] : ks) mean_len += (way[k].u.back() - u0) / static_cast<double>(ks.size());
    const auto pieces = static_cast<std::size_t>(std::max(1.0, std::round(mean_len / o.piece_m)));
    std::vector<std::vector<double>> pace(pieces);  // per piece, s/m of each journey
    std::vector<double> start(ks.size());
    for (std::size_t n = 0; n < ks.size(); ++n) {
      const auto& [k, u0] = ks[n];
      const detail::Way& w = way[k];
      const double len = w.u.back() - u0;
      double prev = w.time_at(u0);
      start[n] = prev;
      for (std::size_t i = 0; i < pieces; ++i) {
        const double next = i + 1 == pieces
                                ? w.t.back()
                                : w.time_at(u0 + len * static_cast<double>(i + 1) / static_cast<double>(pieces));
        pace[i].push_back((next - prev) / (len / static_cast<double>(pieces)));
        prev = next;
      }
    }
    double pace_sum = 0;  // s/m summed over the pieces
    for (const auto& p : pace) pace_sum += percentile_linear(p, o.free_flow_percentile);
    m.length_m = mean_len, m.free_flow_s = pace_sum * mean_len / static_cast<double>(pieces);
    std::vector<double> delays;
    for (std::size_t n = 0; n < ks.size(); ++n) {
      const auto& [k, u0] = ks[n];
      const double len = way[k].u.back() - u0;
      const double t = js.journeys[k].exit_s - start[n], ff = pace_sum * len / static_cast<double>(pieces);
      out.journeys.push_back({k, start[n], t, ff, t - ff});
      delays.push_back(t - ff);
    }
    double sum = 0;
    for (double v : delays) sum += v;
    m.mean_delay_s = sum / static_cast<double>(delays.size());
    m.p95_delay_s = percentile_linear(delays, 95);
    m.los = level_of_service(m.mean_delay_s, o.control);
    auto& a = approach_sum[m.entry_gate];
    a.first += sum, a.second += delays.size();
    all_sum += sum, all_n += delays.size();
    out.movements.push_back(m);
  }
  std::sort(out.journeys.begin(), out.journeys.end(),
            [](const JourneyDelay& a, const JourneyDelay& b) { return a.journey < b.journey; });
  for (const auto& [gate, sn] : approach_sum) {
    const double mean = sn.first / static_cast<double>(sn.second);
    out.approaches.push_back({gate, upstream.at(gate), sn.second, mean, level_of_service(mean, o.control)});
  }
  out.intersection.vehicles = all_n;
  if (all_n > 0) {
    out.intersection.mean_delay_s = all_sum / static_cast<double>(all_n);
    out.intersection.los = level_of_service(out.intersection.mean_delay_s, o.control);
  }
  return out;
}

}  // namespace geotrack::measures
