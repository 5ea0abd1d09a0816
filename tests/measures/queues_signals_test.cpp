// SPDX-License-Identifier: MIT
/// @file Queues and signal timings: a constructed queue whose vehicles start from rest at known
/// times with a constant acceleration (hand-computed queue lengths, green start, headways,
/// saturation headway and start-up lost time), and synthetic flights over the three scenes whose
/// queues, green starts and saturation headways must match the simulator's own truth.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "geotrack/measures.hpp"
#include "geotrack/sim/output.hpp"
#include "lane_flights.hpp"
#include "signal_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::measures;

namespace {

constexpr double kFps = 10, kAccel = 2, kLength = 4.5;

/// A vehicle standing at (x, y0) until `start_s`, then driving north at kAccel from rest, rows
/// every frame from 0 to 40 s (Local = metres, speed the exact one).
void add_starter(DatasetTable& d, TrackId id, double x, double y0, double start_s) {
  for (int f = 0; f <= 400; ++f) {
    const double t = f / kFps, u = std::max(0.0, t - start_s);
    d.vehicle_id.push_back(id), d.frame.push_back(f), d.local_x.push_back(x);
    d.local_y.push_back(y0 + kAccel / 2 * u * u);
    d.ortho_x.push_back(x * 10), d.ortho_y.push_back(-(y0 + kAccel / 2 * u * u) * 10);
    d.longitude.push_back(std::nan("")), d.latitude.push_back(std::nan(""));
    d.vehicle_class.push_back(0), d.speed_kmh.push_back(kAccel * u * 3.6), d.accel_mps2.push_back(u > 0 ? kAccel : 0);
    d.length_m.push_back(kLength), d.width_m.push_back(1.8), d.visibility.push_back(1);
  }
}

/// Time at which a vehicle standing at y0 < 0 from `start_s` reaches y = 0.
double crossing(double y0, double start_s) { return start_s + std::sqrt(-2 * y0 / kAccel); }

}  // namespace

TEST_CASE("queues and signals: a constructed queue's lengths green start headways and saturation") {
  // lane A (x = -2): six vehicles 7 m apart, starting 1 s after each other from t = 20 s;
  // lane B (x = +2): three, starting at 20.5, 21.5 and 22.5 s
  DatasetTable d;
  std::vector<std::pair<double, double>> a, b;  // (y0, start)
  for (int k = 0; k < 6; ++k) a.push_back({-(3.0 + 7 * k), 20.0 + k});
  for (int k = 0; k < 3; ++k) b.push_back({-(3.0 + 7 * k), 20.5 + k});
  TrackId id = 1;
  for (const auto& [y0, t] : a) add_starter(d, id++, -2, y0, t);
  for (const auto& [y0, t] : b) add_starter(d, id++, 2, y0, t);
  Gate g;
  g.name = g.approach = "S", g.points = {{-8, 0}, {8, 0}}, g.inward = {0, 1};
  const std::vector<Gate> gates{g};
  const auto cs = find_crossings(d, gates, {.fps = kFps});
  const auto js = build_journeys(d, gates, cs, {.fps = kFps});
  const auto stops = find_stops(d, {.fps = kFps});
  REQUIRE(cs.size() == 9);

  const Queues q = queue_lengths(d, gates, js, stops, {.fps = kFps, .step_s = 0.5});
  REQUIRE(q.approaches.size() == 1);
  const auto sample = [&](double t) {
    const auto it = std::find_if(q.samples.begin(), q.samples.end(),
                                 [&](const QueueSample& s) { return std::abs(s.time_s - t) < 1e-9; });
    REQUIRE(it != q.samples.end());
    return *it;
  };
  // before the green: all nine, the back at lane A's sixth vehicle's rear
  CHECK(sample(10).vehicles == 9);
  CHECK(sample(10).back_m == doctest::Approx(38 + kLength / 2));
  // at 22.5 s: a vehicle leaves the queue when it exceeds 10 km/h, 1.39 s after it starts:
  // A1, A2 and B1 have left, A3..A6, B2 and B3 stand
  CHECK(sample(22.5).vehicles == 6);
  CHECK(sample(22.5).back_m == doctest::Approx(38 + kLength / 2));
  // at 26 s only A6 (started at 25) stands
  CHECK(sample(26).vehicles == 1);
  CHECK(sample(30).vehicles == 0);
  CHECK(sample(30).back_m == 0);
  CHECK(q.approaches[0].max_vehicles == 9);
  CHECK(q.approaches[0].max_back_m == doctest::Approx(40.25));

  const SignalTimings st = signal_timings(d, gates, cs, js, stops, {.fps = kFps}, {});
  REQUIRE(st.greens.size() == 1);
  // constant acceleration from rest: the extrapolated start of motion is exact (to the rows'
  // linear interpolation)
  CHECK(st.greens[0].start_s == doctest::Approx(20).epsilon(0.002));
  CHECK(st.greens[0].queued == 9);
  REQUIRE(st.lanes.size() == 2);
  CHECK(st.lanes[0].offset_m == doctest::Approx(6));  // x = -2 is 6 m from the gate's first point
  CHECK(st.lanes[1].offset_m == doctest::Approx(10));
  REQUIRE(st.discharges.size() == 9);
  std::vector<double> want_a, want_b;
  double prev = 20;
  for (const auto& [y0, t] : a) want_a.push_back(crossing(y0, t) - prev), prev = crossing(y0, t);
  prev = 20;
  for (const auto& [y0, t] : b) want_b.push_back(crossing(y0, t) - prev), prev = crossing(y0, t);
  for (const Discharge& x : st.discharges) {
    CAPTURE(x.vehicle);
    const auto& want = x.lane == 0 ? want_a : want_b;
    REQUIRE(x.position >= 1);
    CHECK(x.headway_s == doctest::Approx(want[static_cast<std::size_t>(x.position - 1)]).epsilon(0.01));
    const auto& starts = x.lane == 0 ? a : b;
    CHECK(x.start_of_motion_s ==
          doctest::Approx(starts[static_cast<std::size_t>(x.position - 1)].second).epsilon(0.002));
  }
  // saturation from the 5th queued vehicle: lane A's headways 5 and 6; its lost time the first
  // four's excess over it; lane B has no saturated headway
  const double hs = (want_a[4] + want_a[5]) / 2;
  CHECK(st.lanes[0].saturated_headways == 2);
  CHECK(st.lanes[0].saturation_headway_s == doctest::Approx(hs).epsilon(0.01));
  CHECK(st.lanes[0].saturation_flow_vph == doctest::Approx(3600 / hs).epsilon(0.01));
  CHECK(st.lanes[0].startup_lost_time_s ==
        doctest::Approx(want_a[0] + want_a[1] + want_a[2] + want_a[3] - 4 * hs).epsilon(0.01));
  CHECK(st.lanes[1].saturated_headways == 0);
  CHECK(std::isnan(st.lanes[1].saturation_headway_s));
  // the tables carry them
  CHECK(format_saturation(st, gates).find("S,S,0,6.00,1,2,") != std::string::npos);
  CHECK(format_queues(q, gates).find("10.000,S,S,9,40.25,") != std::string::npos);
  // spillback 30 m upstream: the back stands at 40.25 m until A6 leaves, 1.39 s after 25 s
  const Queues spill = queue_lengths(d, gates, js, stops, {.fps = kFps, .step_s = 0.5, .spillback_m = 30});
  double at_limit = 0;
  for (const QueueSample& s : spill.samples) at_limit += s.back_m >= 30 && s.vehicles > 0 ? 0.5 : 0.0;
  CHECK(spill.approaches[0].spillback_s == doctest::Approx(at_limit));
  CHECK(spill.approaches[0].spillback_s == doctest::Approx(26.5));  // samples 0, 0.5, .., 26
  CHECK(spill.samples[20].spillback);
  // every vehicle is seen from its place in the queue: the median of 3, 3, 10, 10, 17, 17, 24, 31, 38
  CHECK(spill.approaches[0].observed_m == doctest::Approx(17));
}

TEST_CASE("queues and signals: a vehicle still queued when the recording ends joins the approach ahead of it") {
  // one vehicle drives north at 5 m/s from y = -80 m and stands at y = -40 m from 8 s to the end
  // (30 s) without crossing the line at y = 0; a parked one stands beside it throughout
  DatasetTable d;
  for (int f = 0; f <= 300; ++f)
    for (TrackId id : {1, 2}) {
      const double t = f / kFps, y = id == 1 ? -80 + 5 * std::min(t, 8.0) : -60.0;
      d.vehicle_id.push_back(id), d.frame.push_back(f), d.local_x.push_back(id == 1 ? -2 : -6);
      d.local_y.push_back(y), d.ortho_x.push_back(0), d.ortho_y.push_back(0);
      d.longitude.push_back(std::nan("")), d.latitude.push_back(std::nan(""));
      d.vehicle_class.push_back(0), d.speed_kmh.push_back(id == 1 && t < 8 ? 18 : 0), d.accel_mps2.push_back(0);
      d.length_m.push_back(kLength), d.width_m.push_back(1.8), d.visibility.push_back(1);
    }
  Gate g;
  g.name = g.approach = "S", g.points = {{-8, 0}, {8, 0}}, g.inward = {0, 1};
  const std::vector<Gate> gates{g};
  const auto cs = find_crossings(d, gates, {.fps = kFps});
  REQUIRE(cs.empty());
  JourneySet js = build_journeys(d, gates, cs, {.fps = kFps});
  // an approach is a gate that some journey enters: here one from an earlier vehicle
  js.journeys.push_back({.pieces = {99}, .entry_gate = 0, .entry_s = 1});
  const auto stops = find_stops(d, {.fps = kFps});
  const Queues q = queue_lengths(d, gates, js, stops, {.fps = kFps});
  REQUIRE(q.approaches.size() == 1);
  CHECK(q.samples[20].vehicles == 1);  // the parked one is in no queue
  CHECK(q.samples[20].back_m == doctest::Approx(40 + kLength / 2));
  CHECK(q.samples[5].vehicles == 0);  // still driving
  // the line is 40 m ahead of it: beyond max_ahead_m it joins no approach
  CHECK(queue_lengths(d, gates, js, stops, {.fps = kFps, .max_ahead_m = 30}).samples[20].vehicles == 0);
}

TEST_CASE("queues and signals: bad options are errors naming the field") {
  CHECK_THROWS_WITH_AS(validate(QueueOptions{.step_s = 0}), doctest::Contains("step_s"), Error);
  CHECK_THROWS_WITH_AS(validate(QueueOptions{.max_ahead_m = 0}), doctest::Contains("max_ahead_m"), Error);
  CHECK_THROWS_WITH_AS(validate(QueueOptions{.spillback_m = -1}), doctest::Contains("spillback_m"), Error);
  CHECK_THROWS_WITH_AS(validate(SignalOptions{.first_saturated = 1}), doctest::Contains("first_saturated"), Error);
  CHECK_THROWS_WITH_AS(validate(SignalOptions{.near_m = 4, .far_m = 1}), doctest::Contains("near_m"), Error);
}

TEST_CASE("capacity: the cycle from green starts with a missed green and v/c by hand") {
  // greens every 60 s, the one at 180 s without a queue, starts off by up to 0.4 s
  std::size_t used = 0;
  CHECK(cycle_from_greens({0.2, 60.0, 119.6, 240.4, 300.0}, &used) == doctest::Approx(59.85));
  CHECK(used == 4);
  CHECK(std::isnan(cycle_from_greens({5})));
  // one approach (gate 0, two lanes, one of them measured at 1800 veh/h), 12 entries in 600 s
  std::vector<Gate> gates(2);
  gates[0].name = "S", gates[1].name = "N";
  JourneySet js;
  js.journeys.resize(14);
  for (std::size_t k = 0; k < 14; ++k) js.journeys[k].entry_gate = k < 12 ? 0 : 1;
  SignalTimings st;
  for (double t : {10.0, 100.0, 190.0, 280.0}) st.greens.push_back({0, t, 3, t + 8});
  st.lanes.push_back({0, 0, 1.0, 4, 10, 2.0, 0.05, 1800, 2.1});
  st.lanes.push_back({0, 1, 4.5, 2, 0});
  const auto caps = approach_capacities(gates, js, st, 600, {.timings = {{"S", 30}}});
  REQUIRE(caps.size() == 1);  // gate 1 has no green
  const ApproachCapacity& a = caps[0];
  CHECK(a.entries == 12);
  CHECK(a.volume_vph == doctest::Approx(72));
  CHECK(a.lanes == 2);
  CHECK(a.saturation_flow_vph == doctest::Approx(3600));  // the unmeasured lane takes the measured one's
  CHECK(a.cycle_s == doctest::Approx(90));
  CHECK(a.capacity_vph == doctest::Approx(3600.0 * 30 / 90));
  CHECK(a.v_c == doctest::Approx(72.0 / 1200));
  const auto given =
      approach_capacities(gates, js, st, 600, {.timings = {{"S", 30, 120}}, .saturation_flow_vph = 1900});
  CHECK(given[0].cycle_given);
  CHECK(given[0].capacity_vph == doctest::Approx(2 * 1900.0 * 30 / 120));
  CHECK(std::isnan(approach_capacities(gates, js, st, 600)[0].v_c));  // no timing: no capacity
  CHECK_THROWS_WITH((void)approach_capacities(gates, js, st, 600, {.timings = {{"W", 30}}}),
                    doctest::Contains("no gate has this name"));
  CHECK_THROWS_WITH((void)approach_capacities(gates, js, st, 600, {.timings = {{"S", 100}}}),
                    doctest::Contains("longer than the measured cycle"));
  CHECK_THROWS_WITH((void)approach_capacities(gates, js, st, 600, {.timings = {{"S", 30, 20}}}),
                    doctest::Contains("cycle must be >= the effective green"));
  CHECK_THROWS_WITH((void)approach_capacities(gates, js, st, 0), doctest::Contains("recording_s"));
}

TEST_CASE("queues and signals: flights over the three scenes match the simulator's queues greens and headways") {
  for (const std::string scene : {"00003", "00972", "03936"}) {
    CAPTURE(scene);
    const test::SignalFlight& sf = test::signal_flight(scene);
    const test::Flight& f = sf.flight;
    const auto& gates = sf.gates;
    const auto& cs = sf.crossings;
    const auto& js = sf.journeys;
    const auto& stops = sf.stops;
    REQUIRE(gates.size() == 4);
    const Queues q = queue_lengths(f.data, gates, js, stops, {.fps = 10});
    const SignalTimings st = signal_timings(f.data, gates, cs, js, stops, {.fps = 10});

    // each entry gate's signal group: that of most of its discharged vehicles' routes
    std::map<TrackId, int> route_of;
    for (const auto& t : sim::truth_journeys(f.plan)) route_of[t.id] = t.route;
    std::map<int, std::map<int, std::size_t>> votes;
    for (const Discharge& x : st.discharges)
      ++votes[x.gate][f.plan.routes[static_cast<std::size_t>(route_of.at(x.vehicle))].signal_group];
    std::map<int, int> group_of;
    for (const auto& [gate, v] : votes)
      group_of[gate] =
          std::max_element(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second < b.second; })->first;
    REQUIRE(group_of.size() == 4);

    // the simulator measures from the stop line, the queue from the entry line: their distance
    // along the approach (the derived line lies inside the intersection where the stop line is
    // at the frame's edge)
    const double gsd = f.plan.options.traffic.gsd_m_per_px;
    std::map<int, double> line_offset, edge_m;  // and the stop line's distance to the frame's edge
    const sim::Layout layout = sim::build_layout(f.spec);
    for (const auto& [gate, group] : group_of) {
      const Gate& g = gates[static_cast<std::size_t>(gate)];
      for (const auto& rt : layout.routes) {
        if (rt.signal_group != group) continue;
        const Vec2 px = rt.path.point(rt.stop_s_px), stop(px.x() * gsd, -px.y() * gsd);
        const double dist = traffic::detail::project_onto(g.points, stop).distance;
        line_offset[gate] = (g.points.front() - stop).dot(g.inward) > 0 ? dist : -dist;
        edge_m[gate] = std::min({px.x(), 3840 - px.x(), px.y(), 2160 - px.y()}) * gsd;
        break;
      }
    }

    // green starts: each within 0.5 s of the simulator's and every green found, on the approaches
    // whose stop line is in view (00972's northern one is 3.5 m from the frame's edge: its queue
    // stands out of view)
    const auto greens = sim::truth_greens(f.plan);
    double worst_green = 0;
    std::size_t found = 0, expected = 0;
    for (const GreenStart& g : st.greens) {
      if (edge_m.at(g.gate) < 5) continue;
      double best = 1e9;
      for (const auto& t : greens)
        if (t.group == group_of.at(g.gate) && std::abs(g.start_s - t.start_s) < std::abs(best))
          best = g.start_s - t.start_s;
      worst_green = std::max(worst_green, std::abs(best));
      ++found;
    }
    for (const auto& [gate, group] : group_of)
      if (edge_m.at(gate) >= 5)
        for (const auto& t : greens) expected += t.group == group && t.start_s > 0 && t.start_s < 580;
    MESSAGE(scene << ": " << found << " greens found (" << expected << " in the simulator's plan), worst start error "
                  << worst_green << " s");
    CHECK(worst_green <= 0.5);
    CHECK(found == expected);

    // saturation headways per lane against the truth's own stop-line passages of the same vehicles
    std::map<TrackId, double> truth_cross;
    for (const auto& t : sim::truth_journeys(f.plan))
      if (!std::isnan(t.stop_line_frame)) truth_cross[t.id] = t.stop_line_frame / 10;
    // the mean of the truth's headways of a lane's saturated discharges (NaN without one)
    const auto truth_saturation_headway = [&](const LaneSaturation& l) {
      std::vector<double> h;
      std::map<std::size_t, std::vector<const Discharge*>> by_green;
      for (const Discharge& x : st.discharges)
        if (x.gate == l.gate && x.lane == l.lane) by_green[x.green].push_back(&x);
      for (const auto& [g, xs] : by_green)
        for (std::size_t k = 1; k < xs.size(); ++k)
          if (xs[k]->position >= 5 && truth_cross.count(xs[k]->vehicle) && truth_cross.count(xs[k - 1]->vehicle))
            h.push_back(truth_cross.at(xs[k]->vehicle) - truth_cross.at(xs[k - 1]->vehicle));
      double mean = 0;
      for (double v : h) mean += v / static_cast<double>(h.size());
      return h.empty() ? std::numeric_limits<double>::quiet_NaN() : mean;
    };
    std::size_t lanes_compared = 0;
    double worst_hs = 0;
    for (const LaneSaturation& l : st.lanes) {
      if (l.saturated_headways < 8) continue;
      const double mean = truth_saturation_headway(l);
      ++lanes_compared;
      worst_hs = std::max(worst_hs, std::abs(mean - l.saturation_headway_s));
    }
    MESSAGE(scene << ": " << lanes_compared << " lanes with >= 8 saturated headways, worst saturation-headway error "
                  << worst_hs << " s");
    CHECK(lanes_compared >= 3);
    CHECK(worst_hs <= 0.1);

    // capacity: the cycle measured from the green starts against the plan's; with the plan's green
    // given, v/c against the simulator's own: its stop-line passages per hour over the capacity of
    // the same lanes from the truth's saturated headways of the same discharges (per lane, the
    // mean of the measured lanes for a lane without one, as the estimator does)
    const double cycle = f.plan.signals.cycle_s(), green = f.plan.signals.green_s;
    CapacityOptions copt;
    for (const auto& [gate, group] : group_of)
      copt.timings.push_back({gates[static_cast<std::size_t>(gate)].name, green});
    const auto caps = approach_capacities(gates, js, st, 600, copt);
    double worst_cycle = 0, worst_vc = 0;
    std::size_t vc_compared = 0;
    for (const ApproachCapacity& a : caps) {
      if (edge_m.at(a.gate) < 5) continue;
      worst_cycle = std::max(worst_cycle, std::abs(a.cycle_s - cycle));
      if (!std::isfinite(a.v_c)) continue;  // no lane with saturated headways
      CHECK(a.capacity_vph == doctest::Approx(a.saturation_flow_vph * green / a.cycle_s));
      std::size_t passed = 0;
      for (const auto& t : sim::truth_journeys(f.plan))
        passed += !std::isnan(t.stop_line_frame) &&
                  f.plan.routes[static_cast<std::size_t>(t.route)].signal_group == group_of.at(a.gate);
      double flow_sum = 0;
      std::size_t measured = 0;
      for (const LaneSaturation& l : st.lanes) {
        if (l.gate != a.gate || l.saturated_headways == 0) continue;
        const double mean = truth_saturation_headway(l);
        if (std::isnan(mean)) continue;
        flow_sum += 3600 / mean, ++measured;
      }
      REQUIRE(measured > 0);
      const double truth_capacity =
          flow_sum / static_cast<double>(measured) * static_cast<double>(a.lanes) * green / cycle;
      const double truth_vc = static_cast<double>(passed) * 3600 / 600 / truth_capacity;
      CHECK(a.entries == passed);
      worst_vc = std::max(worst_vc, std::abs(a.v_c - truth_vc) / truth_vc);
      ++vc_compared;
    }
    MESSAGE(scene << ": cycle " << cycle << " s, worst measured cycle error " << worst_cycle << " s; v/c on "
                  << vc_compared << " approaches, worst relative error " << worst_vc);
    CHECK(worst_cycle <= 0.3);
    CHECK(vc_compared >= 2);
    CHECK(worst_vc <= 0.05);

    // queues: every second within 1 vehicle and 5 m of the simulator's (99 % and 95 % of the samples)
    const auto tq = sim::truth_queues(f.plan);
    const auto n_groups = static_cast<std::size_t>(f.plan.signals.groups);
    std::size_t samples = 0, vehicles_ok = 0, back_ok = 0;
    double err_v = 0, err_b = 0;
    for (const QueueSample& s : q.samples) {
      const auto frame = static_cast<std::size_t>(std::lround(s.time_s * 10));
      const sim::TruthQueue& t = tq[frame * n_groups + static_cast<std::size_t>(group_of.at(s.gate))];
      ++samples;
      const double dv = std::abs(static_cast<double>(s.vehicles) - static_cast<double>(t.vehicles));
      const double db = std::abs(s.back_m - (t.vehicles > 0 ? t.back_m + line_offset.at(s.gate) : 0.0));
      vehicles_ok += dv <= 1, back_ok += db <= 5, err_v += dv, err_b += db;
    }
    MESSAGE(scene << ": queue samples " << samples << ", within 1 vehicle " << vehicles_ok << ", within 5 m " << back_ok
                  << ", mean errors " << err_v / static_cast<double>(samples) << " veh, "
                  << err_b / static_cast<double>(samples) << " m");
    CHECK(vehicles_ok >= samples * 99 / 100);
    CHECK(back_ok >= samples * 95 / 100);
  }
}
