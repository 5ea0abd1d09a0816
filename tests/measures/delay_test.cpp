// SPDX-License-Identifier: MIT
/// @file Control delay and level of service: hand-computed journeys (free-flow percentile, delays,
/// means, LOS thresholds of both controls) and synthetic flights over the three scenes whose
/// journey delays must match the simulator's own, the integral of 1 - v / v_free over the same
/// time span.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "geotrack/measures.hpp"
#include "geotrack/sim/output.hpp"
#include "lane_flights.hpp"
#include "signal_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::measures;

namespace {

constexpr double kFps = 10;

/// A vehicle driving along x = 0 in direction `dir` (+1 north, -1 south) at `v` m/s from y0 at t0
/// to y1, standing `stand_s` at `stop_y` on the way (NaN: no stop); rows every frame.
void add_driver(DatasetTable& d, TrackId id, double t0, double y0, double y1, double v, double stop_y = std::nan(""),
                double stand_s = 0) {
  const double dir = y1 > y0 ? 1 : -1;
  const double reach_stop = std::isnan(stop_y) ? 1e9 : (stop_y - y0) * dir / v;
  const double total = std::abs(y1 - y0) / v + (std::isnan(stop_y) ? 0 : stand_s);
  for (int f = static_cast<int>(std::ceil(t0 * kFps)); f / kFps <= t0 + total; ++f) {
    const double t = f / kFps - t0;
    const bool standing = t >= reach_stop && t < reach_stop + stand_s;
    const double moving = t < reach_stop ? t : std::max(reach_stop, t - stand_s);
    d.vehicle_id.push_back(id), d.frame.push_back(f), d.local_x.push_back(0),
        d.local_y.push_back(y0 + dir * v * moving);
    d.ortho_x.push_back(0), d.ortho_y.push_back(0), d.longitude.push_back(std::nan("")),
        d.latitude.push_back(std::nan(""));
    d.vehicle_class.push_back(0), d.speed_kmh.push_back(standing ? 0 : v * 3.6), d.accel_mps2.push_back(0);
    d.length_m.push_back(4.5), d.width_m.push_back(1.8), d.visibility.push_back(1);
  }
}

}  // namespace

TEST_CASE("delay: hand-computed free-flow times delays means and levels of service") {
  // the entry line A at y = 0 (inward north) and the exit line B at y = 30 (inward south):
  // northbound vehicles enter at A and leave at B, southbound ones the other way
  Gate a, b;
  a.name = a.approach = "A", a.points = {{-10, 0}, {10, 0}}, a.inward = {0, 1};
  b.name = b.approach = "B", b.points = {{-10, 30}, {10, 30}}, b.inward = {0, -1};
  const std::vector<Gate> gates{a, b};
  DatasetTable d;
  // six unimpeded northbound drivers from y = -120 at 13 .. 10.5 m/s, two that stand 20 s at
  // y = -10 (10 m/s), one first seen at y = -50; two southbound drivers
  const std::vector<double> speeds{13, 12.5, 12, 11.5, 11, 10.5};
  for (std::size_t k = 0; k < speeds.size(); ++k)
    add_driver(d, static_cast<TrackId>(k + 1), 20.0 * k, -120, 60, speeds[k]);
  add_driver(d, 7, 130, -120, 60, 10, -10, 20);
  add_driver(d, 8, 170, -120, 60, 10, -10, 20);
  add_driver(d, 9, 210, -50, 60, 10);
  add_driver(d, 10, 5, 150, -130, 12);
  add_driver(d, 11, 25, 150, -130, 12);
  const auto cs = find_crossings(d, gates, {.fps = kFps});
  JourneySet js = build_journeys(d, gates, cs, {.fps = kFps});
  attach_stops(js, find_stops(d, {.fps = kFps}));
  REQUIRE(js.journeys.size() == 11);

  const Delays x = control_delays(d, js, {.fps = kFps});
  // the stretch from 100 m before A to B: 130 m, each piece's free pace the 5th percentile of
  // the eight journeys' (1/13, 1/12.5, .., 1/10.5 s/m and the stoppers' 1/10 or more; linear)
  std::vector<double> free;
  for (double v : speeds) free.push_back(130 / v);
  const double ff = 130 * (1 / 13.0 + 0.35 * (1 / 12.5 - 1 / 13.0));
  REQUIRE(x.movements.size() == 2);
  const MovementDelay& m = x.movements[0];
  CHECK(m.entry_gate == 0);
  CHECK(m.vehicles == 8);
  CHECK(m.length_m == doctest::Approx(130));
  CHECK(m.free_flow_s == doctest::Approx(ff).epsilon(1e-6));
  double sum = 0;
  for (double t : free) sum += t - ff;
  sum += 2 * (13 + 20 - ff);
  CHECK(m.mean_delay_s == doctest::Approx(sum / 8).epsilon(1e-6));
  CHECK(m.los == level_of_service(sum / 8, IntersectionControl::signalized));
  CHECK(x.journeys_seen_too_late == 1);  // vehicle 9, first seen 50 m before A
  CHECK(x.movements[1].vehicles == 2);
  CHECK(std::isnan(x.movements[1].mean_delay_s));
  CHECK(x.movements_without_free_flow == 1);
  REQUIRE(x.journeys.size() == 8);
  CHECK(x.journeys[6].delay_s == doctest::Approx(33 - ff).epsilon(1e-6));
  CHECK(x.journeys[6].start_s == doctest::Approx(130 + 2.0).epsilon(1e-9));  // at y = -100
  CHECK(x.journeys[0].delay_s < 0);  // the fastest, faster than the 5th percentile
  REQUIRE(x.approaches.size() == 1);
  CHECK(x.approaches[0].upstream_m == doctest::Approx(100));
  CHECK(x.approaches[0].mean_delay_s == doctest::Approx(sum / 8).epsilon(1e-6));
  CHECK(x.intersection.vehicles == 8);
  // the tables carry them
  CHECK(format_delay_summary(x, gates).find("movement,A,A,B,through,8,130.00,") != std::string::npos);
  CHECK(format_delays(x, js, gates).find("\n7,car,A,A,B,through,") != std::string::npos);

  // HCM thresholds: signalised 10/20/35/55/80 s, unsignalised 10/15/25/35/50 s (upper bounds inclusive)
  const auto sig = [](double v) { return level_of_service(v, IntersectionControl::signalized); };
  const auto uns = [](double v) { return level_of_service(v, IntersectionControl::unsignalized); };
  CHECK(std::string{sig(0), sig(10), sig(10.1), sig(20), sig(35), sig(55), sig(80), sig(80.1)} == "AABBCDEF");
  CHECK(std::string{uns(10), uns(15), uns(15.1), uns(25), uns(35), uns(50), uns(50.1)} == "ABCCDEF");
  CHECK(sig(std::nan("")) == '-');
  CHECK_THROWS_WITH_AS(validate(DelayOptions{.free_flow_percentile = 0}), doctest::Contains("free_flow_percentile"),
                       Error);
  CHECK_THROWS_WITH_AS(validate(DelayOptions{.coverage = 0}), doctest::Contains("coverage"), Error);
  CHECK_THROWS_WITH_AS(validate(DelayOptions{.min_journeys = 0}), doctest::Contains("min_journeys"), Error);
  CHECK_THROWS_WITH_AS(validate(DelayOptions{.piece_m = 0}), doctest::Contains("piece_m"), Error);
}

TEST_CASE("delay: flights over the three scenes match the simulator's delay of every journey") {
  for (const std::string scene : {"00003", "00972", "03936"}) {
    CAPTURE(scene);
    const test::SignalFlight& sf = test::signal_flight(scene);
    const test::Flight& f = sf.flight;
    const JourneySet& js = sf.journeys;
    const Delays x = control_delays(f.data, js, {.fps = 10});
    REQUIRE(!x.journeys.empty());
    std::size_t within = 0;
    std::vector<double> err;
    double worst_mean = 0, truth_all = 0, measured_all = 0;
    for (const MovementDelay& m : x.movements) {
      if (!std::isfinite(m.mean_delay_s)) continue;
      double truth_sum = 0, measured_sum = 0;
      std::size_t n = 0;
      for (const JourneyDelay& d : x.journeys) {
        const Journey& j = js.journeys[d.journey];
        if (j.entry_gate != m.entry_gate || j.exit_gate != m.exit_gate) continue;
        const double truth = sim::truth_delay_s(f.plan, j.pieces.front(), d.start_s, j.exit_s);
        REQUIRE(std::isfinite(truth));
        err.push_back(d.delay_s - truth);
        within += std::abs(d.delay_s - truth) <= 2;
        truth_sum += truth, measured_sum += d.delay_s, ++n;
      }
      worst_mean = std::max(worst_mean, std::abs(measured_sum - truth_sum) / static_cast<double>(n));
      truth_all += truth_sum, measured_all += measured_sum;
    }
    std::sort(err.begin(), err.end());
    const double n = static_cast<double>(err.size());
    MESSAGE(scene << ": " << err.size() << " journeys, " << x.movements.size() << " movements ("
                  << x.movements_without_free_flow << " without a free-flow time); within 2 s of the simulator's delay "
                  << within << "; error median " << err[err.size() / 2] << " s, 5th-95th percentile "
                  << err[static_cast<std::size_t>(0.05 * n)] << " / " << err[static_cast<std::size_t>(0.95 * n)]
                  << " s; worst movement mean error " << worst_mean << " s; intersection mean delay "
                  << measured_all / n << " s (truth " << truth_all / n << " s), LOS "
                  << std::string(1, x.intersection.los));
    // the simulator's truth is against each driver's desired speed, which its drivers seldom reach
    // even far from the signal (they follow at the IDM's 1.4-s headway); the measure sees only
    // the fastest of them: the intersection's mean within 2.5 s and its level of service the same
    const double truth_mean = truth_all / n, measured_mean = measured_all / n;
    CHECK(std::abs(measured_mean - truth_mean) <= 2.5);
    CHECK(x.intersection.los == level_of_service(truth_mean, IntersectionControl::signalized));
    CHECK(worst_mean <= 4.5);
    CHECK(within >= err.size() * 40 / 100);
  }
}
