// SPDX-License-Identifier: MIT
// The SUMO scenario of a site (app/sumo.hpp, exports/sumo_scenario.hpp): built from 600-s flights
// over the three scenes with SUMO's own netconvert and run with sumo (skipped without them).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "geotrack/app/sumo.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "gap_flights.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

namespace {

bool have_sumo() {
  return std::system("command -v netconvert > /dev/null 2>&1 && command -v sumo > /dev/null 2>&1") == 0;
}

// the largest mean distance of a derived lane's centre line to its SUMO lane (m)
double worst_centre_distance_m(const app::SumoScenarioResult& r) {
  double worst = 0;
  for (std::size_t l = 0; l < r.lanes.lanes.size(); ++l) {
    const auto* L = r.net.lane(r.network.lane_id(l));
    REQUIRE(L != nullptr);
    double sum = 0;
    std::size_t n = 0;
    for (const Vec2& px : r.lanes.lanes[l].centre_px) {
      const auto foot = traffic::detail::project_onto(L->shape, Vec2(r.network.to_local(px) - r.network.offset_m));
      if (foot.interior) sum += foot.distance, ++n;
    }
    if (n) worst = std::max(worst, sum / static_cast<double>(n));
  }
  return worst;
}

}  // namespace

TEST_CASE(
    "sumo: the scenarios of 600-s flights over the three scenes run without teleports and match the observation") {
  if (!have_sumo()) {
    MESSAGE("GEOTRACK-SKIPPED: netconvert and sumo not installed (Debian's sumo package)");
    return;
  }
  for (const std::string scene : {"00003", "00972", "03936"}) {
    CAPTURE(scene);
    const test::Flight f = test::fly(test::scene_spec(scene, test::source_dir()), 600, 0, 11, 0.25, 0.25, 0.08, 25);
    const fs::path dir = test::binary_dir() / "tests" / "sumo" / scene;
    fs::remove_all(dir);
    fs::create_directories(dir);
    io::write_dataset(dir / "flight.csv", f.data);
    app::SumoScenarioConfig c;
    c.dataset = dir / "flight.csv", c.out_dir = dir / "scenario", c.sumo.fps = 10;
    const app::SumoScenarioResult r = app::sumo_scenario(c);
    REQUIRE(r.check);
    const auto& k = *r.check;
    MESSAGE(scene << ": " << r.network.edges.size() << " edges, " << r.network.connections.size() << " connections, "
                  << r.demand.trips.size() << " vehicles, cycle " << (r.signals ? r.signals->cycle_s : 0.0) << " s, "
                  << "FCD on lanes " << r.fcd_rows_on_lanes << " / " << r.fcd_rows << ", teleports "
                  << k.statistics.teleports << ", collisions " << k.statistics.collisions << ", arrived " << k.arrived);
    for (const auto& g : k.greens)
      MESSAGE("  green " << g.arm << ": " << g.within_1s << " / " << g.observed << " within 1 s, max "
                         << g.max_abs_error_s);
    for (const auto& m : k.movements)
      MESSAGE("  " << m.from << " -> " << m.to << ": observed " << m.observed << ", simulated " << m.simulated
                   << ", median delay " << m.median_delay_s);
    CHECK(r.network.signalised);
    CHECK(k.statistics.teleports == 0);
    CHECK(k.statistics.collisions == 0);
    CHECK(k.statistics.inserted == r.demand.trips.size());
    CHECK(k.arrived == r.demand.trips.size());
    // every green start the programme's fit kept is simulated within 1 s; the dropped ones are
    // 00972's northern approach, whose queue heads stand out of view (their starts are late)
    std::size_t off_plan = 0;
    for (const auto& g : k.greens) {
      CAPTURE(g.arm);
      CHECK(g.observed >= 4);
      CHECK(g.within_1s == g.observed - g.off_plan);
      off_plan += g.off_plan;
    }
    CHECK(off_plan <= (scene == "00972" ? 3u : 0u));
    // counts per movement within max(2, 10 %) of the observed ones, all of them within 3 %
    std::size_t obs = 0, simulated = 0;
    for (const auto& m : k.movements) {
      CAPTURE(m.from);
      CAPTURE(m.to);
      const double tol = std::max(2.0, 0.1 * static_cast<double>(m.observed));
      CHECK(std::abs(static_cast<double>(m.simulated) - static_cast<double>(m.observed)) <= tol);
      obs += m.observed, simulated += m.simulated;
    }
    CHECK(obs > 350);
    CHECK(std::abs(static_cast<double>(simulated) - static_cast<double>(obs)) <= 0.03 * static_cast<double>(obs));
    // the observed FCD of the simulated vehicles lies on the network's lanes
    CHECK(static_cast<double>(r.fcd_simulated_rows_on_lanes) >= 0.95 * static_cast<double>(r.fcd_simulated_rows));
    // one SUMO lane per derived lane, on its centre line
    std::size_t normal = 0;
    for (const auto& l : r.net.lanes) normal += !l.internal;
    CHECK(normal == r.lanes.lanes.size());
    const double worst = worst_centre_distance_m(r);
    MESSAGE(scene << ": worst mean distance of a derived centre line to its SUMO lane " << worst << " m, tau "
                  << r.demand.tau_s << " s");
    CHECK(worst < 0.6);  // 00972: 0.49 m on S_in, whose four lanes fan out (one SUMO edge has parallel lanes)
  }
}

TEST_CASE("sumo: a two-way stop without signals becomes a priority junction that runs") {
  if (!have_sumo()) {
    MESSAGE("GEOTRACK-SKIPPED: netconvert and sumo not installed (Debian's sumo package)");
    return;
  }
  const test::GapFlight g = test::gap_flight("03936", 5, 600);
  const fs::path dir = test::binary_dir() / "tests" / "sumo" / "two_way_stop";
  fs::remove_all(dir);
  fs::create_directories(dir);
  io::write_dataset(dir / "flight.csv", g.flight.data);
  app::SumoScenarioConfig c;
  c.dataset = dir / "flight.csv", c.out_dir = dir / "scenario", c.sumo.fps = 10;
  const app::SumoScenarioResult r = app::sumo_scenario(c);
  REQUIRE(r.check);
  const auto& k = *r.check;
  MESSAGE(r.network.edges.size() << " edges, " << r.network.connections.size() << " connections, "
                                 << r.demand.trips.size() << " vehicles, teleports " << k.statistics.teleports
                                 << ", collisions " << k.statistics.collisions);
  for (const auto& n : r.notes) MESSAGE(n);
  CHECK(!r.network.signalised);
  CHECK(!r.signals);
  CHECK(r.network.connections.size() >= 2);
  CHECK(k.statistics.teleports == 0);
  CHECK(k.statistics.collisions == 0);
  CHECK(k.arrived == r.demand.trips.size());
  CHECK(read_file(r.files.nodes).find("type=\"priority\"") != std::string::npos);
  // fixed signals asked for where too few greens were measured: an error naming the reason
  c.sumo.signals = exports::SumoSignals::fixed_time, c.out_dir = dir / "fixed";
  CHECK_THROWS_WITH_AS((void)app::sumo_scenario(c), doctest::Contains("fewer than two approaches have measured greens"),
                       Error);
}

TEST_CASE("sumo: a left-hand-traffic site (the 00003 flight mirrored) runs on a lefthand network") {
  if (!have_sumo()) {
    MESSAGE("GEOTRACK-SKIPPED: netconvert and sumo not installed (Debian's sumo package)");
    return;
  }
  test::Flight f = test::fly(test::scene_spec("00003", test::source_dir()), 600, 0, 11, 0.25, 0.25, 0.08, 25);
  for (std::size_t i = 0; i < f.data.size(); ++i)  // mirrored east-west: vehicles keep to the left
    f.data.local_x[i] = -f.data.local_x[i], f.data.ortho_x[i] = f.spec.width_px - f.data.ortho_x[i];
  const fs::path dir = test::binary_dir() / "tests" / "sumo" / "left_hand";
  fs::remove_all(dir);
  fs::create_directories(dir);
  io::write_dataset(dir / "flight.csv", f.data);
  app::SumoScenarioConfig c;
  c.dataset = dir / "flight.csv", c.out_dir = dir / "scenario", c.sumo.fps = 10;
  c.lanes.right_hand_traffic = c.sumo.right_hand_traffic = false;
  const app::SumoScenarioResult r = app::sumo_scenario(c);
  REQUIRE(r.check);
  const auto& k = *r.check;
  CHECK(r.network.signalised);
  CHECK(k.statistics.teleports == 0);
  CHECK(k.statistics.collisions == 0);
  CHECK(k.arrived == r.demand.trips.size());
  CHECK(read_file(r.files.net).find("lefthand=\"true\"") != std::string::npos);
  const double worst = worst_centre_distance_m(r);
  MESSAGE("left-hand traffic: worst mean distance of a derived centre line to its SUMO lane " << worst << " m");
  CHECK(worst < 0.6);
}
