// SPDX-License-Identifier: MIT
/// @file Journeys, turning-movement counts and origin-destination matrices from gate crossings.
///
/// A journey is one vehicle's passage through the site: its entry (the first inward crossing of a
/// line gate with role both/entry, or the first zone it enters) and its exit (the last outward
/// crossing of a line gate with role both/exit, or the last zone it enters, after the entry and
/// not the entry itself). A track broken by an identity switch is joined first: a piece that ends
/// and another that starts at most `join_gap_s` later, within `join_distance_m` of where the first
/// one's last velocity puts it, heading alike, are one vehicle (a one-to-one minimum-distance
/// assignment over all such pairs). Counts bin journeys by their entry time (exit time for a
/// journey seen only leaving); vehicles seen only entering or only leaving are counted as such.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "geotrack/core/lapjv.hpp"
#include "geotrack/measures/gates.hpp"
#include "geotrack/measures/stops.hpp"

namespace geotrack::measures {

/// Turning movement of a journey, by the change of heading between entry and exit.
enum class Movement : std::uint8_t { through, left, right, u_turn, unknown };
[[nodiscard]] constexpr const char* to_string(Movement m) noexcept {
  return m == Movement::through  ? "through"
         : m == Movement::left   ? "left"
         : m == Movement::right  ? "right"
         : m == Movement::u_turn ? "u_turn"
                                 : "unknown";
}

/// How much of a journey the data shows.
enum class JourneyStatus : std::uint8_t {
  complete,    ///< entry and exit seen
  entry_only,  ///< entered, not seen leaving (left the view elsewhere, or the recording ended)
  exit_only,   ///< seen leaving, not entering (already inside when the view or recording began)
  no_gate,     ///< crossed no gate that journeys use (parked, or drove outside the gates)
};
[[nodiscard]] constexpr const char* to_string(JourneyStatus s) noexcept {
  return s == JourneyStatus::complete     ? "complete"
         : s == JourneyStatus::entry_only ? "entry_only"
         : s == JourneyStatus::exit_only  ? "exit_only"
                                          : "no_gate";
}

/// What decides a journey's movement.
enum class MovementRule : std::uint8_t {
  gates,  ///< the angle from the entry line's inward normal to the exit line's outward one (the legs' geometry; zones:
          ///< headings)
  headings,  ///< the vehicle's own change of heading between its entry and exit crossings
};

[[nodiscard]] constexpr const char* to_string(MovementRule r) noexcept {
  return r == MovementRule::headings ? "headings" : "gates";
}

struct JourneyOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0; default 29.97
  double straight_deg = 45;       ///< |heading change| up to this is through (deg), in (0, 90); default 45
  double u_turn_deg = 135;        ///< |heading change| from this is a U-turn (deg), in (90, 180); default 135
  MovementRule movement_rule = MovementRule::gates;  ///< default gates: one movement per pair of legs
  bool join_pieces = true;                           ///< join tracks broken by identity switches; default true
  double join_gap_s = 2.0;       ///< longest gap between two pieces of one vehicle (s), > 0; default 2
  double join_distance_m = 4.0;  ///< largest miss of the predicted position (m), > 0; default 4
  double join_heading_deg = 45;  ///< largest heading difference of moving pieces (deg); default 45
};

inline void validate(const JourneyOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.straight_deg > 0 && o.straight_deg < 90))
    throw make_error({"", 0, "straight_deg"}, "must be in (0, 90)", value_text(o.straight_deg));
  if (!(o.u_turn_deg > 90 && o.u_turn_deg < 180))
    throw make_error({"", 0, "u_turn_deg"}, "must be in (90, 180)", value_text(o.u_turn_deg));
  if (!(o.join_gap_s > 0)) throw make_error({"", 0, "join_gap_s"}, "must be > 0", value_text(o.join_gap_s));
  if (!(o.join_distance_m > 0))
    throw make_error({"", 0, "join_distance_m"}, "must be > 0", value_text(o.join_distance_m));
  if (!(o.join_heading_deg > 0 && o.join_heading_deg <= 180))
    throw make_error({"", 0, "join_heading_deg"}, "must be in (0, 180]", value_text(o.join_heading_deg));
}

/// One vehicle's journey through the site.
struct Journey {
  std::vector<TrackId> pieces;  ///< the dataset's Vehicle_IDs that make it, in time order (first = its ID)
  ClassId vehicle_class = 0;    ///< the class of its longest piece
  JourneyStatus status = JourneyStatus::no_gate;
  int entry_gate = -1, exit_gate = -1;  ///< indices into the gates, -1 = not seen
  double entry_s = std::numeric_limits<double>::quiet_NaN(), exit_s = std::numeric_limits<double>::quiet_NaN();
  Movement movement = Movement::unknown;  ///< complete journeys only
  /// The vehicle's own heading change between its entry and exit (deg, counterclockwise +).
  double turn_deg = std::numeric_limits<double>::quiet_NaN();
  double first_s = 0, last_s = 0;  ///< time span of its rows (s)
  std::size_t stops = 0;           ///< its stops (attach_stops; standing at its first row is not one)
  double stopped_s = 0;            ///< time it stood, at its first row included (s)
  [[nodiscard]] double travel_time_s() const noexcept { return exit_s - entry_s; }
};

/// Journeys and what building them decided.
struct JourneySet {
  std::vector<Journey> journeys;
  std::size_t joins = 0;  ///< pieces attached to an earlier piece (identity switches repaired)
};

namespace detail {

/// Heading change b - a in (-180, 180] (deg).
[[nodiscard]] inline double turn_between(double a_deg, double b_deg) noexcept {
  double t = std::fmod(b_deg - a_deg, 360.0);
  if (t <= -180) t += 360;
  if (t > 180) t -= 360;
  return t;
}

[[nodiscard]] inline Movement classify(double turn_deg, const JourneyOptions& o) noexcept {
  const double a = std::abs(turn_deg);
  if (a <= o.straight_deg) return Movement::through;
  if (a >= o.u_turn_deg) return Movement::u_turn;
  return turn_deg > 0 ? Movement::left : Movement::right;
}

/// One piece's ends: frame, position and velocity (m/s) over its last (first) second.
struct PieceEnds {
  TrackId id = 0;
  ClassId cls = 0;
  std::size_t rows = 0;
  double f0 = 0, f1 = 0;
  Vec2 p0{0, 0}, p1{0, 0}, v0{0, 0}, v1{0, 0};
};

/// The pieces' chains: union of pieces joined one-to-one by predicted-position distance.
[[nodiscard]] inline std::vector<std::vector<std::size_t>> join_pieces(const std::vector<PieceEnds>& p,
                                                                       const JourneyOptions& o, std::size_t& joins) {
  std::vector<Edge> edges;
  std::vector<std::size_t> by_start(p.size());
  std::iota(by_start.begin(), by_start.end(), std::size_t{0});
  std::sort(by_start.begin(), by_start.end(), [&](std::size_t a, std::size_t b) { return p[a].f0 < p[b].f0; });
  const double gap_f = o.join_gap_s * o.fps, cos_max = std::cos(o.join_heading_deg * std::numbers::pi / 180);
  if (o.join_pieces)
    for (std::size_t a = 0; a < p.size(); ++a) {
      auto it = std::upper_bound(by_start.begin(), by_start.end(), p[a].f1,
                                 [&](double f, std::size_t k) { return f < p[k].f0; });
      for (; it != by_start.end() && p[*it].f0 - p[a].f1 <= gap_f; ++it) {
        const std::size_t b = *it;
        const double dt = (p[b].f0 - p[a].f1) / o.fps;
        const double miss = (p[a].p1 + p[a].v1 * dt - p[b].p0).norm();
        if (!(miss <= o.join_distance_m)) continue;
        const double va = p[a].v1.norm(), vb = p[b].v0.norm();
        if (va > 1 && vb > 1 && p[a].v1.dot(p[b].v0) < cos_max * va * vb) continue;
        edges.push_back({static_cast<int>(a), static_cast<int>(b), miss});
      }
    }
  MatchResult m;
  SparseAssigner().solve(static_cast<int>(p.size()), static_cast<int>(p.size()), edges, o.join_distance_m + 1, m);
  std::vector<int> next(p.size(), -1), has_prev(p.size(), 0);
  for (const auto& [a, b] : m.matches) next[static_cast<std::size_t>(a)] = b, has_prev[static_cast<std::size_t>(b)] = 1;
  joins = m.matches.size();
  std::vector<std::vector<std::size_t>> chains;
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (has_prev[a]) continue;
    std::vector<std::size_t> c;
    for (int k = static_cast<int>(a); k >= 0; k = next[static_cast<std::size_t>(k)])
      c.push_back(static_cast<std::size_t>(k));
    chains.push_back(std::move(c));
  }
  return chains;
}

}  // namespace detail

/// Builds every vehicle's journey from the dataset and its gate crossings (find_crossings on
/// the same gates). Journeys are ordered by their first piece's Vehicle_ID.
/// @throws Error for invalid options.
[[nodiscard]] inline JourneySet build_journeys(const DatasetTable& d, const std::vector<Gate>& gates,
                                               const std::vector<GateCrossing>& crossings,
                                               const JourneyOptions& o = {}) {
  validate(o);
  const detail::VehicleRows vr = detail::vehicle_rows(d);
  std::vector<detail::PieceEnds> pieces;
  pieces.reserve(vr.spans.size());
  const auto velocity = [&](std::size_t from, std::size_t to) {  // rows vr.order[from] -> vr.order[to]
    const std::size_t a = vr.order[from], b = vr.order[to];
    const double dt = static_cast<double>(d.frame[b] - d.frame[a]) / o.fps;
    const Vec2 v = (Vec2(d.local_x[b], d.local_y[b]) - Vec2(d.local_x[a], d.local_y[a])) / dt;
    return dt > 0 && v.allFinite() ? v : Vec2(0, 0);
  };
  for (const auto& [first, count] : vr.spans) {
    detail::PieceEnds e;
    std::size_t lo = first, hi = first + count - 1;  // the finite rows' range
    while (lo < hi && !std::isfinite(d.local_x[vr.order[lo]] + d.local_y[vr.order[lo]])) ++lo;
    while (hi > lo && !std::isfinite(d.local_x[vr.order[hi]] + d.local_y[vr.order[hi]])) --hi;
    const std::size_t a = vr.order[lo], b = vr.order[hi];
    e.id = d.vehicle_id[a], e.cls = d.vehicle_class[a], e.rows = count;
    e.f0 = static_cast<double>(d.frame[vr.order[first]]),
    e.f1 = static_cast<double>(d.frame[vr.order[first + count - 1]]);
    e.p0 = Vec2(d.local_x[a], d.local_y[a]), e.p1 = Vec2(d.local_x[b], d.local_y[b]);
    const auto second = static_cast<FrameIndex>(std::ceil(o.fps));
    std::size_t k = lo;
    while (k < hi && d.frame[vr.order[k]] - d.frame[a] < second) ++k;
    e.v0 = velocity(lo, k);
    k = hi;
    while (k > lo && d.frame[b] - d.frame[vr.order[k]] < second) --k;
    e.v1 = velocity(k, hi);
    if (!e.p0.allFinite() || !e.p1.allFinite()) e.f1 = -1e300;  // no position: never joined
    pieces.push_back(e);
  }
  JourneySet out;
  const auto chains = detail::join_pieces(pieces, o, out.joins);
  // crossings per vehicle id (crossings are grouped by vehicle, in time order)
  std::map<TrackId, std::pair<std::size_t, std::size_t>> range;
  for (std::size_t i = 0; i < crossings.size();) {
    std::size_t j = i;
    while (j < crossings.size() && crossings[j].vehicle == crossings[i].vehicle) ++j;
    range[crossings[i].vehicle] = {i, j};
    i = j;
  }
  const auto entry_capable = [&](const GateCrossing& c) {
    const Gate& g = gates[c.gate];
    return c.direction == CrossingDirection::in && (g.role == GateRole::both || g.role == GateRole::entry);
  };
  const auto exit_capable = [&](const GateCrossing& c) {
    const Gate& g = gates[c.gate];
    const bool role = g.role == GateRole::both || g.role == GateRole::exit;
    return role &&
           (g.kind == GateKind::zone ? c.direction == CrossingDirection::in : c.direction == CrossingDirection::out);
  };
  std::vector<const GateCrossing*> mine;
  for (const auto& chain : chains) {
    Journey j;
    std::size_t longest = 0;
    mine.clear();
    for (std::size_t k : chain) {
      j.pieces.push_back(pieces[k].id);
      if (pieces[k].rows > longest) longest = pieces[k].rows, j.vehicle_class = pieces[k].cls;
      if (auto it = range.find(pieces[k].id); it != range.end())
        for (std::size_t c = it->second.first; c < it->second.second; ++c) mine.push_back(&crossings[c]);
    }
    j.first_s = pieces[chain.front()].f0 / o.fps, j.last_s = pieces[chain.back()].f1 / o.fps;
    std::stable_sort(mine.begin(), mine.end(),
                     [](const GateCrossing* a, const GateCrossing* b) { return a->frame < b->frame; });
    const GateCrossing *entry = nullptr, *exit = nullptr;
    for (const GateCrossing* c : mine)
      if (entry_capable(*c)) {
        entry = c;
        break;
      }
    for (auto it = mine.rbegin(); it != mine.rend(); ++it)
      if (exit_capable(**it) && *it != entry && (!entry || (*it)->frame > entry->frame)) {
        exit = *it;
        break;
      }
    if (entry) j.entry_gate = static_cast<int>(entry->gate), j.entry_s = entry->time_s;
    if (exit) j.exit_gate = static_cast<int>(exit->gate), j.exit_s = exit->time_s;
    j.status = entry && exit ? JourneyStatus::complete
               : entry       ? JourneyStatus::entry_only
               : exit        ? JourneyStatus::exit_only
                             : JourneyStatus::no_gate;
    if (entry && exit) {
      j.turn_deg = detail::turn_between(entry->heading_deg, exit->heading_deg);
      const Gate &ge = gates[entry->gate], &gx = gates[exit->gate];
      double turn = j.turn_deg;
      if (o.movement_rule == MovementRule::gates && ge.kind == GateKind::line && gx.kind == GateKind::line) {
        const auto deg = [](const Vec2& v) { return std::atan2(v.y(), v.x()) * 180 / std::numbers::pi; };
        turn = entry->gate == exit->gate ? 180.0 : detail::turn_between(deg(ge.inward), deg(Vec2(-gx.inward)));
      }
      j.movement = detail::classify(turn, o);
    }
    out.journeys.push_back(std::move(j));
  }
  std::sort(out.journeys.begin(), out.journeys.end(),
            [](const Journey& a, const Journey& b) { return a.pieces.front() < b.pieces.front(); });
  return out;
}

/// Fills each journey's stops and standing time from find_stops on the same dataset (all its
/// pieces').
inline void attach_stops(JourneySet& js, const std::vector<VehicleStop>& stops) {
  std::map<TrackId, std::pair<std::size_t, double>> per;
  for (const VehicleStop& s : stops) {
    auto& [n, t] = per[s.vehicle];
    n += !s.at_start, t += s.duration_s();
  }
  for (Journey& j : js.journeys) {
    j.stops = 0, j.stopped_s = 0;
    for (TrackId id : j.pieces)
      if (auto it = per.find(id); it != per.end()) j.stops += it->second.first, j.stopped_s += it->second.second;
  }
}

/// Passenger-car-unit weights per dataset class (0 car, 1 bus, 2 truck, 3 motorcycle); other
/// classes weigh 1.
struct PcuWeights {
  std::array<double, 4> weight{1.0, 2.0, 2.0, 1.0};  ///< default: HCM E_T = 2 for heavy vehicles, motorcycles as cars
  [[nodiscard]] double operator()(ClassId c) const noexcept {
    return c >= 0 && c < 4 ? weight[static_cast<std::size_t>(c)] : 1.0;
  }
};

struct CountOptions {
  double bin_s = 900;                          ///< count interval (s), > 0; default 900 (15 min)
  double origin_s = 0;                         ///< start of the first interval (s from frame 0); default 0
  PcuWeights pcu;                              ///< passenger car units
  bool heavy[4] = {false, true, true, false};  ///< classes counted as heavy vehicles (bus, truck)
};

inline void validate(const CountOptions& o) {
  if (!(o.bin_s > 0) || !std::isfinite(o.bin_s)) throw make_error({"", 0, "bin_s"}, "must be > 0", value_text(o.bin_s));
  if (!std::isfinite(o.origin_s)) throw make_error({"", 0, "origin_s"}, "must be finite", value_text(o.origin_s));
  for (double w : o.pcu.weight)
    if (!(w >= 0) || !std::isfinite(w)) throw make_error({"", 0, "pcu"}, "weights must be >= 0", value_text(w));
}

/// One cell of a count table: interval x entry x exit x movement x class.
struct CountCell {
  std::size_t interval = 0;             ///< index: [origin + i bin, origin + (i + 1) bin)
  int entry_gate = -1, exit_gate = -1;  ///< -1: not seen (partial journeys)
  Movement movement = Movement::unknown;
  ClassId vehicle_class = 0;
  std::size_t vehicles = 0;
  double pcu = 0;
};

/// The peak hour of a count (the consecutive intervals spanning 60 min with the most vehicles).
struct PeakHour {
  bool found = false;              ///< false when the intervals do not tile an hour or the recording is shorter
  std::size_t first_interval = 0;  ///< the peak hour's first interval
  std::size_t intervals = 0;       ///< intervals in an hour (3600 / bin_s)
  std::size_t vehicles = 0;        ///< complete journeys in the peak hour
  double pcu = 0;
  double peak_hour_factor = std::numeric_limits<double>::quiet_NaN();  ///< V_hour / (n x V_max interval)
  double heavy_share = std::numeric_limits<double>::quiet_NaN();       ///< heavy vehicles / all in the peak hour
};

/// A count: its cells (sorted by interval, entry, exit, movement, class), its extent and peak hour.
struct Counts {
  std::vector<CountCell> cells;
  std::size_t intervals = 0;  ///< intervals spanned by the journeys
  double bin_s = 900, origin_s = 0;
  PeakHour peak;
  std::size_t complete = 0, entry_only = 0, exit_only = 0, no_gate = 0;
  double heavy_share = std::numeric_limits<double>::quiet_NaN();  ///< over all complete journeys
};

/// Counts the journeys per interval, entry gate, exit gate, movement and class (complete journeys
/// by entry time; entry-only by entry time; exit-only by exit time).
/// @throws Error for invalid options.
[[nodiscard]] inline Counts count_journeys(const JourneySet& js, const CountOptions& o = {}) {
  validate(o);
  Counts c;
  c.bin_s = o.bin_s, c.origin_s = o.origin_s;
  std::map<std::tuple<std::size_t, int, int, int, int>, CountCell> cells;
  std::vector<std::size_t> per_interval;
  std::vector<std::size_t> heavy_per_interval;
  std::size_t heavy = 0;
  for (const Journey& j : js.journeys) {
    switch (j.status) {
      case JourneyStatus::complete:
        ++c.complete;
        break;
      case JourneyStatus::entry_only:
        ++c.entry_only;
        break;
      case JourneyStatus::exit_only:
        ++c.exit_only;
        break;
      case JourneyStatus::no_gate:
        ++c.no_gate;
        continue;
    }
    const double t = j.status == JourneyStatus::exit_only ? j.exit_s : j.entry_s;
    if (!(t >= o.origin_s)) continue;  // before the first interval
    const auto k = static_cast<std::size_t>(std::floor((t - o.origin_s) / o.bin_s));
    CountCell& cell =
        cells[{k, j.entry_gate, j.exit_gate, static_cast<int>(j.movement), static_cast<int>(j.vehicle_class)}];
    cell.interval = k, cell.entry_gate = j.entry_gate, cell.exit_gate = j.exit_gate;
    cell.movement = j.movement, cell.vehicle_class = j.vehicle_class;
    ++cell.vehicles, cell.pcu += o.pcu(j.vehicle_class);
    c.intervals = std::max(c.intervals, k + 1);
    if (j.status == JourneyStatus::complete) {
      if (per_interval.size() <= k) per_interval.resize(k + 1, 0), heavy_per_interval.resize(k + 1, 0);
      const bool hv = j.vehicle_class >= 0 && j.vehicle_class < 4 && o.heavy[j.vehicle_class];
      ++per_interval[k], heavy_per_interval[k] += hv, heavy += hv;
    }
  }
  for (auto& [key, cell] : cells) c.cells.push_back(cell);
  if (c.complete > 0) c.heavy_share = static_cast<double>(heavy) / static_cast<double>(c.complete);
  // peak hour: 3600 / bin_s consecutive intervals, when that is a whole number
  const double n = 3600 / o.bin_s;
  const auto hour = static_cast<std::size_t>(std::llround(n));
  per_interval.resize(c.intervals, 0), heavy_per_interval.resize(c.intervals, 0);
  if (hour >= 1 && std::abs(n - static_cast<double>(hour)) < 1e-9 && c.intervals >= hour) {
    std::size_t best = 0, best_at = 0;
    for (std::size_t s = 0; s + hour <= c.intervals; ++s) {
      std::size_t v = 0;
      for (std::size_t k = s; k < s + hour; ++k) v += per_interval[k];
      if (v > best) best = v, best_at = s;
    }
    PeakHour& p = c.peak;
    p.found = true, p.first_interval = best_at, p.intervals = hour, p.vehicles = best;
    std::size_t vmax = 0, hv = 0;
    for (std::size_t k = best_at; k < best_at + hour; ++k)
      vmax = std::max(vmax, per_interval[k]), hv += heavy_per_interval[k];
    for (const CountCell& cell : c.cells)
      if (cell.interval >= best_at && cell.interval < best_at + hour && cell.entry_gate >= 0 && cell.exit_gate >= 0)
        p.pcu += cell.pcu;
    if (vmax > 0)
      p.peak_hour_factor = static_cast<double>(best) / (static_cast<double>(hour) * static_cast<double>(vmax));
    if (best > 0) p.heavy_share = static_cast<double>(hv) / static_cast<double>(best);
  }
  return c;
}

}  // namespace geotrack::measures
