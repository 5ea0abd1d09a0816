// SPDX-License-Identifier: MIT
/// @file The gap-acceptance flights of the tests: a two-way stop on one of the three scenes (the
/// minor route yields to the major one, each minor driver with its own critical gap), its conflict
/// zone and entry lines; one definition for the measures' and the program's tests.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/measures/gates.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

namespace geotrack::test {

inline measures::Gate zone_gate(const std::string& name, Vec2 c, double half) {
  measures::Gate g;
  g.name = name, g.kind = measures::GateKind::zone, g.role = measures::GateRole::none;
  g.points = {c + Vec2(-half, -half), c + Vec2(half, -half), c + Vec2(half, half), c + Vec2(-half, half)};
  return g;
}

inline measures::Gate entry_line(const std::string& name, Vec2 p, Vec2 along) {
  measures::Gate g;
  g.name = name, g.role = measures::GateRole::entry;
  const Vec2 n(-along.y(), along.x());
  g.points = {p - 6 * n, p + 6 * n}, g.inward = along;
  return g;
}

/// A flight over `scene` with a two-way stop: the most perpendicular crossing of two routes with
/// 60 m before the crossing on both, the major route at 700 veh/h, the minor one at 200 veh/h
/// yielding to it (its stop line 4 m before the crossing), no signals, no other traffic.
struct GapFlight {
  Flight flight;
  std::vector<measures::Gate> gates;       ///< Z (4 x 4 m around the crossing), MAJ and MIN entry lines
  std::map<TrackId, double> critical_gap;  ///< the minor-stream drivers' own
};

inline GapFlight gap_flight(const std::string& scene, std::uint32_t seed, double seconds) {
  GapFlight g;
  g.flight.spec = scene_spec(scene, source_dir());
  sim::Layout layout = sim::build_layout(g.flight.spec);
  sim::FlightOptions fo = flight_options(seconds, 0, seed);
  fo.parked = 0;
  const double gsd = fo.traffic.gsd_m_per_px;
  int minor = -1, major = -1;
  double best = 1e9;
  sim::PathCrossing at;
  for (std::size_t i = 0; i < layout.routes.size(); ++i)
    for (std::size_t j = 0; j < layout.routes.size(); ++j) {
      if (i == j) continue;
      const auto &a = layout.routes[i].path, &b = layout.routes[j].path;
      const auto c = sim::first_crossing(a, b);
      if (!c || c->s_a_px * gsd < 60 || c->s_b_px * gsd < 60 || (a.length() - c->s_a_px) * gsd < 30 ||
          (b.length() - c->s_b_px) * gsd < 30 || std::abs(c->angle_deg - 90) >= best)
        continue;
      best = std::abs(c->angle_deg - 90), minor = static_cast<int>(i), major = static_cast<int>(j), at = *c;
    }
  if (minor < 0) throw Error("no two routes of " + scene + " cross for a two-way stop");
  for (auto& r : layout.routes) r.signal_group = -1, r.flow_veh_per_h = 0;
  auto& mi = layout.routes[static_cast<std::size_t>(minor)];
  auto& ma = layout.routes[static_cast<std::size_t>(major)];
  ma.flow_veh_per_h = 700, mi.flow_veh_per_h = 200;
  mi.yield_to = {major}, mi.stop_s_px = at.s_a_px - 4 / gsd;
  g.flight.plan = sim::plan_flight(blank_scene(g.flight.spec), layout, fo);
  g.flight.data = noisy_dataset(g.flight.plan, seed, 0, 0.08);
  const auto local = [&](const Vec2& px) { return Vec2(px.x() * gsd, -px.y() * gsd); };
  const auto dir = [&](const sim::Path& p, double s) {
    return (local(p.point(s + 1 / gsd)) - local(p.point(s))).normalized();
  };
  g.gates = {zone_gate("Z", local(at.point), 2),
             entry_line("MAJ", local(ma.path.point(at.s_b_px - 40 / gsd)), dir(ma.path, at.s_b_px - 40 / gsd)),
             entry_line("MIN", local(mi.path.point(at.s_a_px - 30 / gsd)), dir(mi.path, at.s_a_px - 30 / gsd))};
  for (const auto& f : g.flight.plan.frames)
    for (const auto& r : f)
      if (r.in_truth && std::isfinite(r.critical_gap_s)) g.critical_gap[r.id] = r.critical_gap_s;
  return g;
}

}  // namespace geotrack::test
