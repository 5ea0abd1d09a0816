// SPDX-License-Identifier: MIT
/// @file Gap acceptance: the gaps each minor-stream driver rejected and accepted on a constructed
/// sequence by hand, and on synthetic flights with a two-way stop (each minor-stream driver's
/// critical gap drawn from a log-normal by the simulator): every driver's own critical gap lies
/// between its largest rejected and its accepted gap, and the maximum-likelihood estimate recovers
/// the distribution's mean within its standard error.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "geotrack/measures/gaps.hpp"
#include "error_of.hpp"
#include "geotrack/core/rng.hpp"
#include "gap_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::measures;
using test::entry_line;
using test::gap_flight;
using test::GapFlight;
using test::zone_gate;

TEST_CASE("gaps: rejected and accepted gaps lags queued drivers and the follow-up time by hand") {
  // gates: 0 Z (the conflict zone), 1 MAJ, 2 MIN; major passages of Z at 10, 13, 15, 21, 30, 31, 40 s
  const std::vector<Gate> gates = {zone_gate("Z", {0, 0}, 2), entry_line("MAJ", {-30, 0}, {1, 0}),
                                   entry_line("MIN", {0, -30}, {0, 1})};
  JourneySet js;
  std::vector<GateCrossing> xs;
  std::vector<VehicleStop> stops;
  TrackId id = 1;
  for (const double t : {10.0, 13.0, 15.0, 21.0, 30.0, 31.0, 40.0}) {
    Journey j;
    j.pieces = {id}, j.entry_gate = 1;
    js.journeys.push_back(j);
    xs.push_back({id, 0, t * 10, t, CrossingDirection::in, 36, 0, 0});
    ++id;
  }
  // minor drivers: (arrival, passage): 100 stops at 11.5 and goes at 16 (lag 1.5 and gap 2
  // rejected, 6 accepted); 101 queued behind it (stopped at 12), goes at 18.5: a follow-up of
  // 2.5 s; 102 stops at 22, goes at 23 (accepts the lag of 8 s); 103 stops at 29 and goes at 32
  // (lag 1 and gap 1 rejected, 9 accepted); 104 never stops
  const std::vector<std::array<double, 2>> minor = {{11.5, 16}, {12, 18.5}, {22, 23}, {29, 32}};
  for (std::size_t k = 0; k < minor.size(); ++k) {
    const TrackId v = 100 + static_cast<TrackId>(k);
    Journey j;
    j.pieces = {v}, j.entry_gate = 2;
    js.journeys.push_back(j);
    xs.push_back({v, 0, minor[k][1] * 10, minor[k][1], CrossingDirection::in, 10, 90, 0});
    stops.push_back({v, minor[k][0], minor[k][1] - 1, {0, -5}, false, false});
  }
  Journey j104;
  j104.pieces = {104}, j104.entry_gate = 2;
  js.journeys.push_back(j104);
  xs.push_back({104, 0, 250, 25, CrossingDirection::in, 30, 90, 0});
  const GapAcceptance g =
      gap_acceptance(gates, xs, js, stops, {.conflict_gate = "Z", .major_entries = {"MAJ"}, .minor_entries = {"MIN"}});
  CHECK(g.major_passages_s.size() == 7);
  CHECK(g.not_stopped == 1);
  REQUIRE(g.drivers.size() == 4);
  const GapDriver &a = g.drivers[0], &b = g.drivers[1], &c = g.drivers[2], &d = g.drivers[3];
  CHECK(a.rejected_s == std::vector<double>{1.5, 2.0});
  CHECK(a.accepted_s == doctest::Approx(6));
  CHECK(a.used);
  CHECK(b.queued);
  CHECK(!b.used);
  CHECK(c.accepted_lag);
  CHECK(c.accepted_s == doctest::Approx(8));
  CHECK(c.used);  // rejected nothing: F(8) alone
  CHECK(d.rejected_s == std::vector<double>{1.0, 1.0});
  CHECK(d.accepted_s == doctest::Approx(9));
  CHECK(g.follow_ups == 1);
  CHECK(g.follow_up_s == doctest::Approx(2.5));
  CHECK(std::isfinite(g.mean_s));
  CHECK(g.used == 3);  // a, c (r = 0) and d
  GapOptions o{.conflict_gate = "Z", .major_entries = {"MAJ"}, .minor_entries = {"MIN"}, .include_unrejected = false};
  CHECK(gap_acceptance(gates, xs, js, stops, o).used == 2);
  o.conflict_gate = "X";
  CHECK(test::error_of([&] { (void)gap_acceptance(gates, xs, js, stops, o); }).find("conflict_gate") !=
        std::string::npos);
}

TEST_CASE("gaps: the estimator recovers a log-normal critical gap from simulated decisions") {
  // drivers with log-normal critical gaps facing exponential gaps (mean 5 s): each rejects gaps
  // shorter than its critical gap and takes the first longer one
  Rng rng(7);
  const double mu = std::log(4.0), sigma = 0.25;
  const std::vector<Gate> gates = {zone_gate("Z", {0, 0}, 2), entry_line("MAJ", {-30, 0}, {1, 0}),
                                   entry_line("MIN", {0, -30}, {0, 1})};
  JourneySet js;
  std::vector<GateCrossing> xs;
  std::vector<VehicleStop> stops;
  double t = 0;
  TrackId id = 1, minor_id = 100000;
  for (int driver = 0; driver < 400; ++driver) {
    const double tc = std::exp(mu + sigma * rng.normal(0, 1));
    const double arrival = t + 0.5;
    double last = arrival;
    while (true) {
      const double gap = -5 * std::log(1 - rng.uniform01());
      const double next = last + gap;
      if (gap >= tc) {  // goes 1 s into the gap
        Journey m;
        m.pieces = {minor_id}, m.entry_gate = 2;
        js.journeys.push_back(m);
        xs.push_back({minor_id, 0, 0, last + 1, CrossingDirection::in, 10, 90, 0});
        stops.push_back({minor_id, arrival, last + 0.5, {0, -5}, false, false});
        ++minor_id;
      }
      Journey j;
      j.pieces = {id++}, j.entry_gate = 1;
      js.journeys.push_back(j);
      xs.push_back({j.pieces[0], 0, 0, next, CrossingDirection::in, 36, 0, 0});
      last = next;
      if (gap >= tc) break;
    }
    t = last + 1;  // the next driver arrives after this one left
  }
  const GapAcceptance g =
      gap_acceptance(gates, xs, js, stops, {.conflict_gate = "Z", .major_entries = {"MAJ"}, .minor_entries = {"MIN"}});
  const double true_mean = std::exp(mu + sigma * sigma / 2);
  MESSAGE("drivers " << g.used << ": mean critical gap " << g.mean_s << " +- " << g.mean_se_s << " s (true "
                     << true_mean << "), sigma " << g.sigma << " (true " << sigma << ")");
  CHECK(g.used > 200);
  CHECK(std::abs(g.mean_s - true_mean) <= 2 * g.mean_se_s);
  CHECK(g.mean_se_s < 0.15);
  CHECK(std::abs(g.sigma - sigma) < 0.1);
  // drivers who rejected a gap only: the quick deciders are missing, the estimate is biased up
  const GapAcceptance only = gap_acceptance(
      gates, xs, js, stops,
      {.conflict_gate = "Z", .major_entries = {"MAJ"}, .minor_entries = {"MIN"}, .include_unrejected = false});
  MESSAGE("rejecters only: " << only.used << " drivers, mean " << only.mean_s << " +- " << only.mean_se_s << " s");
  CHECK(only.mean_s > true_mean + 2 * only.mean_se_s);
}

TEST_CASE(
    "gaps: on two-way stops of the three scenes each driver's critical gap lies between its gaps and the mean is "
    "recovered") {
  for (const std::string scene : {"00003", "00972", "03936"}) {
    CAPTURE(scene);
    const GapFlight g = gap_flight(scene, 3, 3600);
    const auto& d = g.flight.data;
    const auto xs = find_crossings(d, g.gates, {.fps = 10});  // the entry lines (journeys)
    const JourneySet js = build_journeys(d, g.gates, xs, {.fps = 10});
    const auto stops = find_stops(d, {.fps = 10});
    const GapAcceptance r = gap_acceptance(
        d, g.gates, js, stops, {.conflict_gate = "Z", .major_entries = {"MAJ"}, .minor_entries = {"MIN"}}, 10);
    std::size_t between = 0, used = 0;
    for (const GapDriver& x : r.drivers) {
      if (!x.used) continue;
      ++used;
      const double tc = g.critical_gap.at(x.vehicle);
      const double rej = x.largest_rejected_s();
      between += rej < tc && tc <= x.accepted_s;
    }
    const double true_mean = 4.5 * std::exp(0.2 * 0.2 / 2);
    MESSAGE(scene << ": " << r.drivers.size() << " minor drivers stopped (" << r.not_stopped << " did not), " << used
                  << " used, " << between << " with their critical gap between their largest rejected and "
                  << "their accepted gap; mean critical gap " << r.mean_s << " +- " << r.mean_se_s << " s (true "
                  << true_mean << "), sigma " << r.sigma << "; follow-up " << r.follow_up_s << " s over "
                  << r.follow_ups);
    CHECK(used > 80);
    // the simulator's drivers judge a gap by the approaching vehicle's current speed: a few take
    // one that turns out shorter than their critical gap, or let a longer one pass
    CHECK(between >= used * 90 / 100);
    CHECK(std::abs(r.mean_s - true_mean) <= 2 * r.mean_se_s);
  }
}
