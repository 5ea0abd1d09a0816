// SPDX-License-Identifier: MIT
/// @file Gates and zones over a dataset's trajectories: count lines and polygons in the local CRS
/// (m), and per vehicle the ordered crossings with their sub-frame time and direction.
///
/// A line gate is a polyline; a vehicle crosses it where the straight step between two of its
/// consecutive rows (Local_X/Y, the rows in frame order) intersects a segment of it, at the
/// fraction u of the step, so the crossing frame is f_i + u (f_{i+1} - f_i) and its time
/// frame / fps. The crossing is `in` when the step goes towards the gate's inward side. A zone is
/// a simple polygon; a vehicle enters it where a step crosses the boundary from outside to inside
/// and leaves it the other way. A vehicle that stands on a gate and crosses it back and forth
/// within `debounce_s` keeps only its net crossing (the last of its crossings).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/traffic/row_order.hpp"

namespace geotrack::measures {

/// What a gate is: a count line or a zone (polygon).
enum class GateKind : std::uint8_t { line, zone };

/// What a gate means for a vehicle's journey through the site.
enum class GateRole : std::uint8_t {
  both,   ///< an inward crossing is an entry, an outward one an exit (a cordon line across a whole arm)
  entry,  ///< only entries (inward crossings) count in journeys
  exit,   ///< only exits (outward crossings) count in journeys
  none,   ///< crossings are reported, journeys ignore the gate (a screen line, a mid-block count)
};

[[nodiscard]] constexpr const char* to_string(GateKind k) noexcept { return k == GateKind::zone ? "zone" : "line"; }
[[nodiscard]] constexpr const char* to_string(GateRole r) noexcept {
  return r == GateRole::entry ? "entry" : r == GateRole::exit ? "exit" : r == GateRole::none ? "none" : "both";
}

/// One gate, in the local CRS (m; x east, y north).
struct Gate {
  std::string name;
  GateKind kind = GateKind::line;
  GateRole role = GateRole::both;
  std::string approach;      ///< approach name for turning-movement counts ('' = the gate's name)
  std::vector<Vec2> points;  ///< line: >= 2 points; zone: >= 3 (not repeated at the end)
  /// Line only: the inward side's normal. The direction that the crossing counts as `in` is the
  /// one whose step has a positive dot product with this normal (unit, or zero = not yet decided:
  /// find_crossings rejects it; resolve_inward fills it).
  Vec2 inward{0, 0};
};

/// Direction of a crossing: into the site (or into a zone) or out of it.
enum class CrossingDirection : std::uint8_t { in, out };
[[nodiscard]] constexpr const char* to_string(CrossingDirection d) noexcept {
  return d == CrossingDirection::in ? "in" : "out";
}

/// One gate crossing of one vehicle.
struct GateCrossing {
  TrackId vehicle = 0;
  std::size_t gate = 0;  ///< index into the gates
  double frame = 0;      ///< sub-frame crossing frame (linear between the two rows)
  double time_s = 0;     ///< frame / fps (s from frame 0)
  CrossingDirection direction = CrossingDirection::in;
  double speed_kmh = 0;    ///< length of the step over its duration (km/h)
  double heading_deg = 0;  ///< direction of travel (deg, counterclockwise from east, [0, 360)) over heading_baseline_m
  ClassId vehicle_class = 0;
};

struct CrossingOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0; default 29.97
  double debounce_s = 1.0;        ///< a crossing undone within this time is dropped with its undoing (s), >= 0
  /// A crossing's heading is the direction from the vehicle's position this far (m, along its
  /// path) before the crossing to this far after it (its ends where the track is shorter), so a
  /// slow start at a stop line does not make it noise; > 0, default 4.
  double heading_baseline_m = 4;
};

inline void validate(const CrossingOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.debounce_s >= 0)) throw make_error({"", 0, "debounce_s"}, "must be >= 0", value_text(o.debounce_s));
  if (!(o.heading_baseline_m > 0))
    throw make_error({"", 0, "heading_baseline_m"}, "must be > 0", value_text(o.heading_baseline_m));
}

namespace detail {

[[nodiscard]] inline double cross2(const Vec2& a, const Vec2& b) noexcept { return a.x() * b.y() - a.y() * b.x(); }

/// Intersection of segments p0->p1 and q0->q1: fraction t on p in [0, 1) and u on q in [0, 1];
/// false when parallel or apart. Half-open on p so that a point exactly on the gate is counted
/// once over two consecutive steps.
[[nodiscard]] inline bool intersect(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1, double& t,
                                    double& u) noexcept {
  const Vec2 r = p1 - p0, s = q1 - q0;
  const double den = cross2(r, s);
  if (den == 0) return false;
  const Vec2 qp = q0 - p0;
  t = cross2(qp, s) / den;
  u = cross2(qp, r) / den;
  return t >= 0 && t < 1 && u >= 0 && u <= 1;
}

/// Whether segments ab and cd properly intersect (shared endpoints and touching are not).
[[nodiscard]] inline bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) noexcept {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a), d3 = cross2(d - c, a - c),
               d4 = cross2(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

/// Even-odd point in polygon.
[[nodiscard]] inline bool inside(const std::vector<Vec2>& poly, const Vec2& p) noexcept {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

/// Rows of each vehicle in frame order: (first row index into `order`, count) per vehicle.
struct VehicleRows {
  std::vector<std::size_t> order;  ///< row indices grouped by vehicle, frames ascending
  std::vector<std::pair<std::size_t, std::size_t>> spans;
};
[[nodiscard]] inline VehicleRows vehicle_rows(const DatasetTable& d) {
  VehicleRows v;
  v.order = traffic::detail::id_frame_order(d.vehicle_id, d.frame);
  for (std::size_t i = 0; i < v.order.size();) {
    std::size_t j = i;
    while (j < v.order.size() && d.vehicle_id[v.order[j]] == d.vehicle_id[v.order[i]]) ++j;
    v.spans.emplace_back(i, j - i);
    i = j;
  }
  return v;
}

/// Each vehicle's span in `vr`: Vehicle_ID -> (first index into `vr.order`, count).
[[nodiscard]] inline std::map<TrackId, std::pair<std::size_t, std::size_t>> spans_by_vehicle(const DatasetTable& d,
                                                                                             const VehicleRows& vr) {
  std::map<TrackId, std::pair<std::size_t, std::size_t>> out;
  for (const auto& sp : vr.spans) out.emplace(d.vehicle_id[vr.order[sp.first]], sp);
  return out;
}

}  // namespace detail

/// Checks a gate's geometry: finite points, a line of >= 2 distinct points, a zone of 3 to 10000
/// points that is a simple polygon (no self-intersection) with a non-zero area, a unit inward normal on a
/// line. @throws Error naming the gate.
inline void validate(const Gate& g) {
  const auto bad = [&](const std::string& why) { return make_error({"", 0, "gate"}, why, g.name); };
  for (const Vec2& p : g.points)
    if (!p.allFinite()) throw bad("has a coordinate that is not a finite number");
  if (g.kind == GateKind::line) {
    if (g.points.size() < 2) throw bad("a line gate needs at least 2 points");
    double len = 0;
    for (std::size_t i = 1; i < g.points.size(); ++i) len += (g.points[i] - g.points[i - 1]).norm();
    if (!(len > 0)) throw bad("a line gate has zero length");
    if (std::abs(g.inward.norm() - 1) > 1e-9) throw bad("a line gate has no inward side");
    return;
  }
  const std::size_t n = g.points.size();
  if (n < 3) throw bad("a zone needs at least 3 points");
  if (n > 10000) throw bad("a zone has more than 10000 points (simplify it)");
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (detail::segments_cross(g.points[i], g.points[(i + 1) % n], g.points[j], g.points[(j + 1) % n]))
        throw bad("a zone's boundary intersects itself (edges " + std::to_string(i + 1) + " and " +
                  std::to_string(j + 1) + ")");
  double area2 = 0;
  for (std::size_t i = 0; i < n; ++i) area2 += detail::cross2(g.points[i], g.points[(i + 1) % n]);
  if (!(std::abs(area2) > 0)) throw bad("a zone has zero area");
}

/// Fills the inward normal of every line gate that has none: the normal of its first-to-last
/// chord on the side of the centroid of all gates' midpoints (the site's inside), so that a set
/// of lines drawn across the arms of an intersection counts arrivals as `in`. A single line gate
/// without a normal gets the left-hand normal of its direction (x east, y north).
inline void resolve_inward(std::vector<Gate>& gates) {
  Vec2 c(0, 0);
  std::size_t n = 0;
  for (const Gate& g : gates)
    if (!g.points.empty()) c += (g.points.front() + g.points.back()) / 2, ++n;
  if (n > 0) c /= static_cast<double>(n);
  for (Gate& g : gates) {
    if (g.kind != GateKind::line || g.points.size() < 2 || g.inward.norm() > 0) continue;
    const Vec2 chord = g.points.back() - g.points.front();
    if (!(chord.norm() > 0)) continue;
    Vec2 normal = Vec2(-chord.y(), chord.x()).normalized();
    const Vec2 mid = (g.points.front() + g.points.back()) / 2;
    if (gates.size() > 1 && normal.dot(c - mid) < 0) normal = -normal;
    g.inward = normal;
  }
}

/// Every vehicle's gate crossings, ordered by vehicle, then time. Rows without a finite
/// Local_X/Y are skipped.
/// @throws Error for invalid options or gates (naming the gate).
[[nodiscard]] inline std::vector<GateCrossing> find_crossings(const DatasetTable& d, const std::vector<Gate>& gates,
                                                              const CrossingOptions& o = {}) {
  validate(o);
  for (const Gate& g : gates) validate(g);
  std::vector<GateCrossing> out;
  const detail::VehicleRows vr = detail::vehicle_rows(d);
  std::vector<GateCrossing> mine;
  struct Hit {
    double t;
    std::size_t gate;
  };
  std::vector<Hit> hits;
  std::vector<Vec2> pos;
  std::vector<double> frm, arc;
  std::vector<std::size_t> row;
  for (const auto& [first, count] : vr.spans) {
    mine.clear(), pos.clear(), frm.clear(), arc.clear(), row.clear();
    for (std::size_t k = first; k < first + count; ++k) {
      const std::size_t i = vr.order[k];
      const Vec2 p(d.local_x[i], d.local_y[i]);
      if (!p.allFinite()) continue;
      arc.push_back(pos.empty() ? 0.0 : arc.back() + (p - pos.back()).norm());
      pos.push_back(p), frm.push_back(static_cast<double>(d.frame[i])), row.push_back(i);
    }
    // the point at arc length a along the vehicle's path (clamped to its ends)
    const auto at = [&](double a) {
      if (a <= 0) return pos.front();
      if (a >= arc.back()) return pos.back();
      const std::size_t k = static_cast<std::size_t>(std::upper_bound(arc.begin(), arc.end(), a) - arc.begin());
      const double seg = arc[k] - arc[k - 1];
      return Vec2(pos[k - 1] + (pos[k] - pos[k - 1]) * (seg > 0 ? (a - arc[k - 1]) / seg : 0.0));
    };
    for (std::size_t k = 1; k < pos.size(); ++k) {
      const Vec2 p0 = pos[k - 1], p1 = pos[k];
      const double f0 = frm[k - 1], f1 = frm[k];
      const Vec2 step = p1 - p0;
      if (!(step.norm() > 0 && f1 > f0)) continue;
      for (std::size_t g = 0; g < gates.size(); ++g) {
        const Gate& gate = gates[g];
        const std::size_t m = gate.points.size();
        const std::size_t segs = gate.kind == GateKind::line ? m - 1 : m;
        hits.clear();
        for (std::size_t s = 0; s < segs; ++s) {
          double t = 0, u = 0;
          if (detail::intersect(p0, p1, gate.points[s], gate.points[(s + 1) % m], t, u)) hits.push_back({t, s});
        }
        std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
        bool in_zone = gate.kind == GateKind::zone && detail::inside(gate.points, p0);
        for (const Hit& h : hits) {
          GateCrossing c;
          c.vehicle = d.vehicle_id[row[k]], c.gate = g, c.vehicle_class = d.vehicle_class[row[k]];
          c.frame = f0 + h.t * (f1 - f0), c.time_s = c.frame / o.fps;
          c.speed_kmh = step.norm() / ((f1 - f0) / o.fps) * 3.6;
          const double a = arc[k - 1] + h.t * step.norm();
          Vec2 dir = at(a + o.heading_baseline_m) - at(a - o.heading_baseline_m);
          if (!(dir.norm() > 0)) dir = step;
          const double deg = std::atan2(dir.y(), dir.x()) * 180 / std::numbers::pi;
          c.heading_deg = deg < 0 ? deg + 360 : deg;
          if (gate.kind == GateKind::line) {
            c.direction = step.dot(gate.inward) > 0 ? CrossingDirection::in : CrossingDirection::out;
          } else {
            c.direction = in_zone ? CrossingDirection::out : CrossingDirection::in;
            in_zone = !in_zone;
          }
          mine.push_back(c);
        }
      }
    }
    std::stable_sort(mine.begin(), mine.end(),
                     [](const GateCrossing& a, const GateCrossing& b) { return a.frame < b.frame; });
    // debounce: a crossing undone (same gate, other direction) within debounce_s cancels out
    std::vector<GateCrossing> kept;
    for (const GateCrossing& c : mine) {
      auto last = std::find_if(kept.rbegin(), kept.rend(), [&](const GateCrossing& k) { return k.gate == c.gate; });
      if (last != kept.rend() && last->direction != c.direction && c.time_s - last->time_s <= o.debounce_s) {
        kept.erase(std::next(last).base());
        continue;
      }
      kept.push_back(c);
    }
    out.insert(out.end(), kept.begin(), kept.end());
  }
  return out;
}

}  // namespace geotrack::measures
