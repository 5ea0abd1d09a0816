// SPDX-License-Identifier: MIT
/// @file The measures stage's gates, journeys and counts: constructed scenes with hand-computed
/// answers (sub-frame crossing times, directions, zones, debouncing, identity-switch joins,
/// movements, partial journeys, the peak hour and its factor), the GeoJSON gate file and its
/// errors, and synthetic flights over the three scenes whose counts per route must equal the
/// simulator's own (gates at the lanes derived from the trajectories alone).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "geotrack/measures.hpp"
#include "geotrack/sim/output.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::measures;

namespace {

/// A dataset of straight-line vehicles: id, class, rows from frame f0 at (x0, y0) moving (vx, vy)
/// m per frame for n frames; Local = metres.
struct Builder {
  DatasetTable d;
  void add(TrackId id, ClassId cls, FrameIndex f0, int n, Vec2 p0, Vec2 v) {
    for (int k = 0; k < n; ++k) add_row(id, cls, f0 + k, p0 + v * k);
  }
  void add_row(TrackId id, ClassId cls, FrameIndex f, Vec2 p) {
    d.vehicle_id.push_back(id), d.frame.push_back(f), d.local_x.push_back(p.x()), d.local_y.push_back(p.y());
    d.ortho_x.push_back(p.x() * 10), d.ortho_y.push_back(-p.y() * 10);
    d.longitude.push_back(127 + p.x() * 1e-5), d.latitude.push_back(37 + p.y() * 1e-5);
    d.vehicle_class.push_back(cls), d.speed_kmh.push_back(36), d.accel_mps2.push_back(0);
    d.length_m.push_back(4.5), d.width_m.push_back(1.8), d.visibility.push_back(1);
  }
};

Gate line(std::string name, Vec2 a, Vec2 b, Vec2 inward = {0, 0}, GateRole role = GateRole::both) {
  Gate g;
  g.name = std::move(name), g.approach = g.name, g.points = {a, b}, g.inward = inward, g.role = role;
  return g;
}

/// Four cordon lines 20 m from the centre of a cross intersection, inward resolved from the centroid.
std::vector<Gate> cordon() {
  std::vector<Gate> g{line("W", {-20, -8}, {-20, 8}), line("E", {20, -8}, {20, 8}), line("S", {-8, -20}, {8, -20}),
                      line("N", {-8, 20}, {8, 20})};
  resolve_inward(g);
  return g;
}

}  // namespace

TEST_CASE("measures: a line crossing at its sub-frame time with its direction") {
  Builder b;
  b.add(1, 0, 0, 100, {-49.75, 0}, {1, 0});  // x = 0 at frame 49.75
  b.add(2, 0, 0, 100, {49.6, 1}, {-1, 0});   // x = 0 at frame 49.6, westward
  std::vector<Gate> g{line("G", {0, -5}, {0, 5}, {1, 0})};
  const auto cs = find_crossings(b.d, g, {.fps = 10});
  REQUIRE(cs.size() == 2);
  CHECK(cs[0].vehicle == 1);
  CHECK(cs[0].frame == doctest::Approx(49.75).epsilon(1e-12));
  CHECK(cs[0].time_s == doctest::Approx(4.975).epsilon(1e-12));
  CHECK(cs[0].direction == CrossingDirection::in);
  CHECK(cs[0].speed_kmh == doctest::Approx(36));
  CHECK(cs[0].heading_deg == doctest::Approx(0));
  CHECK(cs[1].frame == doctest::Approx(49.6).epsilon(1e-12));
  CHECK(cs[1].direction == CrossingDirection::out);
  CHECK(cs[1].heading_deg == doctest::Approx(180));
  // beside the gate's extent: no crossing
  Builder far;
  far.add(3, 0, 0, 100, {-49.75, 6}, {1, 0});
  CHECK(find_crossings(far.d, g, {.fps = 10}).empty());
}

TEST_CASE("measures: a vehicle standing on a gate crosses it once (debounce)") {
  Builder b;
  FrameIndex f = 0;
  for (double x : {-3.0, -2.0, -1.0, -0.1, 0.1, -0.1, 0.1, -0.05, 0.2, 1.0, 2.0}) b.add_row(1, 0, f++, {x, 0});
  std::vector<Gate> g{line("G", {0, -5}, {0, 5}, {1, 0})};
  const auto cs = find_crossings(b.d, g, {.fps = 10, .debounce_s = 1.0});
  REQUIRE(cs.size() == 1);
  CHECK(cs[0].direction == CrossingDirection::in);
  CHECK(cs[0].frame == doctest::Approx(7.2));  // the last crossing, when it finally drove on
  CHECK(find_crossings(b.d, g, {.fps = 10, .debounce_s = 0}).size() == 5);
}

TEST_CASE("measures: a zone is entered and left at its boundary") {
  Builder b;
  b.add(1, 0, 0, 60, {-30.5, 0}, {1, 0});  // enters x = -10 at frame 20.5, leaves x = 10 at 40.5
  Gate z;
  z.name = "box", z.kind = GateKind::zone, z.points = {{-10, -10}, {10, -10}, {10, 10}, {-10, 10}};
  const auto cs = find_crossings(b.d, {z}, {.fps = 10});
  REQUIRE(cs.size() == 2);
  CHECK(cs[0].direction == CrossingDirection::in);
  CHECK(cs[0].frame == doctest::Approx(20.5));
  CHECK(cs[1].direction == CrossingDirection::out);
  CHECK(cs[1].frame == doctest::Approx(40.5));
  Gate bow = z;
  bow.points = {{-10, -10}, {10, 10}, {10, -10}, {-4, 10}};
  CHECK_THROWS_WITH_AS(validate(bow), doctest::Contains("intersects itself"), Error);
}

TEST_CASE("measures: journeys through a cross intersection have their movements and partial ones are counted") {
  Builder b;
  // 1: W -> E through; 2: W -> N left (counterclockwise); 3: S -> E right; 4: E -> E U-turn
  b.add(1, 0, 0, 60, {-30, -2}, {1, 0});
  for (int k = 0; k < 30; ++k) b.add_row(2, 0, k, {-30.0 + k, -2});
  for (int k = 1; k <= 30; ++k) b.add_row(2, 0, 29 + k, {-1.0, -2.0 + k});
  for (int k = 0; k < 30; ++k) b.add_row(3, 1, k, {2, -30.0 + k});
  for (int k = 1; k <= 30; ++k) b.add_row(3, 1, 29 + k, {2.0 + k, -1});
  for (int k = 0; k < 27; ++k) b.add_row(4, 0, k, {30.0 - k, 2});
  for (int k = 0; k < 27; ++k) b.add_row(4, 0, 27 + k, {4.0 + k, -2});
  b.add(5, 0, 0, 15, {-30, -2}, {1, 0});   // enters W, the recording of it ends inside: entry_only
  b.add(6, 0, 0, 20, {5, -2}, {1, 0});     // starts inside, leaves E: exit_only
  b.add(7, 0, 0, 20, {-60, -40}, {1, 0});  // never near a gate: no_gate
  const auto g = cordon();
  const auto cs = find_crossings(b.d, g, {.fps = 10});
  const auto js = build_journeys(b.d, g, cs, {.fps = 10, .join_pieces = false});
  REQUIRE(js.journeys.size() == 7);
  const auto& j = js.journeys;
  CHECK(j[0].status == JourneyStatus::complete);
  CHECK(g[static_cast<std::size_t>(j[0].entry_gate)].name == "W");
  CHECK(g[static_cast<std::size_t>(j[0].exit_gate)].name == "E");
  CHECK(j[0].movement == Movement::through);
  CHECK(j[0].entry_s == doctest::Approx(1.0));  // x = -20 at frame 10
  CHECK(j[0].travel_time_s() == doctest::Approx(4.0));
  CHECK(j[1].movement == Movement::left);
  CHECK(g[static_cast<std::size_t>(j[1].exit_gate)].name == "N");
  CHECK(j[1].turn_deg == doctest::Approx(90));
  CHECK(j[2].movement == Movement::right);
  CHECK(j[2].vehicle_class == 1);
  CHECK(j[3].movement == Movement::u_turn);
  CHECK(j[3].entry_gate == j[3].exit_gate);
  CHECK(j[4].status == JourneyStatus::entry_only);
  CHECK(j[5].status == JourneyStatus::exit_only);
  CHECK(j[6].status == JourneyStatus::no_gate);
  const Counts c = count_journeys(js, {.bin_s = 3});  // entries at 1.0 s, the exit-only one at 1.5 s
  CHECK(c.complete == 4);
  CHECK(c.entry_only == 1);
  CHECK(c.exit_only == 1);
  CHECK(c.no_gate == 1);
  std::size_t total = 0, bus_pcu_cells = 0;
  for (const CountCell& k : c.cells) {
    total += k.vehicles;
    if (k.vehicle_class != 1) continue;
    CHECK(k.pcu == doctest::Approx(2.0));
    ++bus_pcu_cells;
  }
  CHECK(total == 6);  // every journey that crossed a gate, partial ones included
  CHECK(bus_pcu_cells == 1);
  CHECK(c.heavy_share == doctest::Approx(0.25));
  CHECK_FALSE(c.peak.found);  // 3 s intervals do not tile an hour into a recording this short
  const std::string od = format_od_matrix(c, g);
  CHECK(od.find("W,0,1,0,1,1,3\n") != std::string::npos);  // to W, E, S, N, not seen leaving, total
  CHECK(od.find("(not seen entering),0,1,0,0,0,1\n") != std::string::npos);
  const std::string tm = format_turning_table(c, g);
  CHECK(tm.rfind("Start_s,End_s,E u_turn,S right,W through,W left,Total,Peak_Hour\n", 0) == 0);
}

TEST_CASE("measures: a track broken by an identity switch is joined and counted once") {
  Builder b;
  b.add(1, 0, 0, 25, {-30, -2}, {1, 0});  // frames 0..24, to x = -6
  b.add(9, 0, 35, 25, {5, -2}, {1, 0});   // 1 s later, where the first piece's speed puts it (x = 5)
  b.add(4, 0, 30, 30, {-30, 2}, {1, 0});  // another vehicle starting near in time, far in space
  const auto g = cordon();
  const auto cs = find_crossings(b.d, g, {.fps = 10});
  const auto js = build_journeys(b.d, g, cs, {.fps = 10});
  CHECK(js.joins == 1);
  REQUIRE(js.journeys.size() == 2);
  CHECK(js.journeys[0].pieces == std::vector<TrackId>{1, 9});
  CHECK(js.journeys[0].status == JourneyStatus::complete);
  CHECK(js.journeys[0].movement == Movement::through);
  const auto apart = build_journeys(b.d, g, cs, {.fps = 10, .join_pieces = false});
  CHECK(apart.journeys.size() == 3);
  CHECK(apart.journeys[0].status == JourneyStatus::entry_only);
}

TEST_CASE("measures: the peak hour and its factor over 15-minute intervals") {
  JourneySet js;
  // per 15-min interval: 10, 20, 30, 40, 15 complete journeys (one truck in the third interval)
  const int per[] = {10, 20, 30, 40, 15};
  TrackId id = 1;
  for (int k = 0; k < 5; ++k)
    for (int v = 0; v < per[k]; ++v) {
      Journey j;
      j.pieces = {id++}, j.status = JourneyStatus::complete, j.entry_gate = 0, j.exit_gate = 1;
      j.movement = Movement::through, j.entry_s = 900.0 * k + 10 + v;
      j.vehicle_class = (k == 2 && v == 0) ? 2 : 0;
      js.journeys.push_back(j);
    }
  const Counts c = count_journeys(js);
  CHECK(c.intervals == 5);
  REQUIRE(c.peak.found);
  CHECK(c.peak.first_interval == 1);  // 20 + 30 + 40 + 15 = 105 > 10 + 20 + 30 + 40
  CHECK(c.peak.vehicles == 105);
  CHECK(c.peak.peak_hour_factor == doctest::Approx(105.0 / (4 * 40)));
  CHECK(c.peak.heavy_share == doctest::Approx(1.0 / 105));
  CHECK(c.peak.pcu == doctest::Approx(106));
  CHECK_THROWS_AS(count_journeys(js, {.bin_s = 0}), Error);
}

TEST_CASE("measures: a GeoJSON gate file in WGS84 reads into the local CRS and back") {
  Builder b;
  b.add(1, 0, 0, 100, {-49.75, 0}, {1, 0});
  b.add(2, 0, 0, 5, {-60, 30}, {0, 1});  // off the gates: the fit needs rows off one line
  const std::string text = R"({"type":"FeatureCollection","features":[
    {"type":"Feature","properties":{"name":"mid","role":"entry","inward":"right"},
     "geometry":{"type":"LineString","coordinates":[[127.0,36.99995],[127.0,37.00005]]}},
    {"type":"Feature","properties":{"name":"box"},
     "geometry":{"type":"Polygon","coordinates":[[[126.9999,36.9999],[127.0001,36.9999],[127.0001,37.0001],[126.9999,37.0001],[126.9999,36.9999]]]}}]})";
  const auto g = parse_gates(text, b.d, GateCoordinates::automatic, "gates.geojson");
  REQUIRE(g.size() == 2);
  CHECK(g[0].points[0].x() == doctest::Approx(0).epsilon(1e-6));
  CHECK(g[0].points[0].y() == doctest::Approx(-5).epsilon(1e-6));
  CHECK(g[0].inward.x() == doctest::Approx(1));  // right of a northward line: east
  CHECK(g[0].role == GateRole::entry);
  CHECK(g[1].kind == GateKind::zone);
  CHECK(g[1].points.size() == 4);
  const auto cs = find_crossings(b.d, g, {.fps = 10});
  REQUIRE(cs.size() == 3);
  CHECK(cs[1].frame == doctest::Approx(49.75).epsilon(1e-6));
  const auto back = parse_gates(format_gates_geojson(g, b.d), b.d);
  REQUIRE(back.size() == 2);
  CHECK((back[0].points[1] - g[0].points[1]).norm() < 1e-3);
  CHECK(back[0].inward.dot(g[0].inward) == doctest::Approx(1));
  // local coordinates are taken as metres
  const auto local = parse_gates(
      R"({"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"LineString","coordinates":[[0,-5],[0,5]]}}]})",
      b.d);
  CHECK(local[0].points[1].y() == doctest::Approx(5));
  CHECK(local[0].name == "gate1");
}

TEST_CASE("measures: bad gate files name the file and the feature and the field") {
  Builder b;
  b.add(1, 0, 0, 10, {0, 0}, {1, 0});
  b.add(2, 0, 0, 5, {-60, 30}, {0, 1});
  const auto fails = [&](const std::string& features, const std::string& what) {
    const std::string text = R"({"type":"FeatureCollection","features":[)" + features + "]}";
    CHECK_THROWS_WITH_AS(parse_gates(text, b.d, GateCoordinates::local, "g.geojson"), doctest::Contains(what.c_str()),
                         Error);
  };
  fails(R"({"type":"Feature","geometry":{"type":"Point","coordinates":[0,0]}})", "feature 1 geometry.type");
  fails(R"({"type":"Feature","geometry":{"type":"LineString","coordinates":[[0,0]]}})", "at least 2 positions");
  fails(R"({"type":"Feature","properties":{"inward":"right"},"geometry":{"type":"LineString"}})",
        "at least 2 positions");
  fails(R"({"type":"Feature","properties":{"role":"in"},"geometry":{"type":"LineString","coordinates":[[0,0],[1,1]]}})",
        "properties.role");
  fails(R"({"type":"Feature","geometry":{"type":"LineString","coordinates":[[0,0],[1,1]]}},
           {"type":"Feature","geometry":{"type":"Polygon","coordinates":[[[0,0],[2,2],[2,0],[0,2],[0,0]]]}})",
        "feature 2 geometry");
  fails(R"({"type":"Feature","geometry":{"type":"LineString","coordinates":[[0,"a"],[1,1]]}})", "coordinates");
  fails("", "no gate");
  CHECK_THROWS_WITH_AS(parse_gates("[1,2", b.d, GateCoordinates::local, "g.geojson"), doctest::Contains("g.geojson"),
                       Error);
}

TEST_CASE("measures: counts per route equal the simulator's on flights over the three scenes") {
  for (const std::string scene : {"00003", "00972", "03936"})
    for (const bool detector : {false, true}) {
      CAPTURE(scene);
      CAPTURE(detector);
      test::Flight f = test::fly(test::scene_spec(scene, test::source_dir()), 600, 0, 11);
      // the per-row noise of the other flights, or the simulated detector's (correlated, misses)
      if (detector) f.data = test::detector_dataset(f.plan, 11);
      const auto lanes = traffic::derive_lanes(f.data, {});
      const auto gates = gates_from_lanes(lanes, f.data);
      REQUIRE(gates.size() == 4);
      const auto cs = find_crossings(f.data, gates, {.fps = 10});
      const auto js = build_journeys(f.data, gates, cs, {.fps = 10});
      std::map<TrackId, const Journey*> by_id;
      for (const Journey& j : js.journeys) by_id[j.pieces.front()] = &j;
      // truth: vehicles that passed their stop line and drove on out of the scene before the end
      const auto truth = sim::truth_journeys(f.plan);
      const auto last_frame = static_cast<FrameIndex>(f.plan.frame_count() - 1);
      std::map<int, std::map<std::pair<int, int>, std::size_t>> route_cells;  // route -> (entry, exit) -> n
      std::size_t considered = 0, movement_agrees = 0;
      std::vector<double> dt;
      for (const auto& t : truth) {
        if (std::isnan(t.stop_line_frame) || t.last_frame >= last_frame - 30 || t.first_frame == 0) continue;
        ++considered;
        const auto it = by_id.find(t.id);
        REQUIRE(it != by_id.end());
        const Journey& j = *it->second;
        ++route_cells[t.route][{j.entry_gate, j.exit_gate}];
        const sim::Movement m = f.plan.routes[static_cast<std::size_t>(t.route)].movement;
        const Movement want = m == sim::Movement::left    ? Movement::left
                              : m == sim::Movement::right ? Movement::right
                                                          : Movement::through;
        movement_agrees += j.status == JourneyStatus::complete && j.movement == want;
        if (j.status == JourneyStatus::complete) dt.push_back(j.entry_s - t.stop_line_frame / 10);
      }
      REQUIRE(considered > 100);
      // each route falls in one (entry, exit) cell of the measured OD; routes that share a cell
      // (parallel lanes of one movement) share their movement
      std::map<std::pair<int, int>, sim::Movement> cell_movement;
      std::size_t in_route_cell = 0, complete_in_cell = 0;
      for (const auto& [route, cells] : route_cells) {
        const auto best = std::max_element(cells.begin(), cells.end(),
                                           [](const auto& a, const auto& b) { return a.second < b.second; });
        in_route_cell += best->second;
        if (best->first.first < 0 || best->first.second < 0) continue;
        complete_in_cell += best->second;
        const sim::Movement m = f.plan.routes[static_cast<std::size_t>(route)].movement;
        const auto [it, fresh] = cell_movement.try_emplace(best->first, m);
        CHECK(it->second == m);
      }
      MESSAGE(scene << std::string(detector ? " (detector noise)" : " (row noise)") << ": " << considered
                    << " vehicles through the intersection, " << in_route_cell << " in their route's OD cell, "
                    << complete_in_cell << " of them complete, " << movement_agrees << " with the route's movement");
      CHECK(in_route_cell == considered);
      CHECK(complete_in_cell == considered);
      CHECK(movement_agrees == considered);
      // the entry line lies at the derived stop line, the true one a little downstream: the measured
      // entry precedes the truth's stop-line passage by a fraction of a second
      std::sort(dt.begin(), dt.end());
      MESSAGE(scene << std::string(detector ? " (detector noise)" : " (row noise)")
                    << ": entry minus the truth's stop-line passage, median " << dt[dt.size() / 2] << " s");
      CHECK(dt[dt.size() / 2] <= 0.5);
      CHECK(dt[dt.size() / 2] >= -2.0);
    }
}
