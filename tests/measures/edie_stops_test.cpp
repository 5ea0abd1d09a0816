// SPDX-License-Identifier: MIT
/// @file Edie's generalised flow, density and space-mean speed on constructed traffic with
/// hand-computed values (a steady stream, a standing vehicle, two lanes of one section), their
/// robustness on a synthetic flight (noisy positions against exact ones), and the stop detector's
/// hysteresis.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "geotrack/measures/edie.hpp"
#include "geotrack/measures/stops.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::measures;

namespace {

void add_row(DatasetTable& d, TrackId id, FrameIndex f, Vec2 p, double kmh = 36) {
  d.vehicle_id.push_back(id), d.frame.push_back(f), d.local_x.push_back(p.x()), d.local_y.push_back(p.y());
  d.ortho_x.push_back(p.x() * 10), d.ortho_y.push_back(-p.y() * 10), d.speed_kmh.push_back(kmh);
  d.vehicle_class.push_back(0);
}

EdieRegion lane(std::string name, std::string section, double y) {
  EdieRegion r;
  r.name = std::move(name), r.section = std::move(section), r.centre_m = {{0, y}, {50, y}, {100, y}};
  r.half_width_m = 1.6, r.s0_m = 0, r.s1_m = 100;
  return r;
}

/// A steady stream on the lane at y: a vehicle every 2 s from x = -20 at 10 m/s (1 m per frame at
/// 10 frames/s) until frame 5000, over 600 s.
void stream(DatasetTable& d, TrackId first_id, double y) {
  TrackId id = first_id;
  for (FrameIndex f0 = 0; f0 <= 5000; f0 += 20, ++id)
    for (int k = 0; k <= 140; ++k) add_row(d, id, f0 + k, {-20.0 + k, y});
}

}  // namespace

TEST_CASE("edie: a steady stream has the flow density and speed of its headway and speed") {
  DatasetTable d;
  stream(d, 1, 0);
  add_row(d, 99999, 5999, {-500, -500});  // the recording runs to 600 s
  const auto cells = edie(d, {lane("L", "S", 0)}, {.fps = 10, .bin_s = 60});
  REQUIRE(cells.size() == 10);
  for (std::size_t k = 1; k <= 7; ++k) {
    CAPTURE(k);
    CHECK(cells[k].flow_veh_h() == doctest::Approx(1800).epsilon(1e-9));    // 0.5 veh/s
    CHECK(cells[k].density_veh_km() == doctest::Approx(50).epsilon(1e-9));  // 5 vehicles on 100 m
    CHECK(cells[k].speed_kmh() == doctest::Approx(36).epsilon(1e-9));
    CHECK(cells[k].vehicles >= 30);
  }
  CHECK(cells[9].time_s == 0);  // the stream has drained
  CHECK(std::isnan(cells[9].speed_kmh()));
}

TEST_CASE("edie: a standing vehicle adds density and no flow and sections sum their lanes") {
  DatasetTable d;
  for (FrameIndex f = 0; f < 600; ++f) add_row(d, 1, f, {50 + 0.01 * std::sin(f), 0.02 * std::cos(f)}, 1.5);
  const auto one = edie(d, {lane("L", "S", 0)}, {.fps = 10, .bin_s = 60});
  REQUIRE(one.size() == 1);
  CHECK(one[0].density_veh_km() == doctest::Approx(10 * 59.9 / 60));  // 1 vehicle on 100 m, 599 steps
  CHECK(std::abs(one[0].flow_veh_h()) < 0.1);
  DatasetTable two;
  stream(two, 1, 0);
  stream(two, 10000, 3.2);
  add_row(two, 99999, 5999, {-500, -500});
  const std::vector<EdieRegion> both{lane("L1", "S", 0), lane("L2", "S", 3.2)};
  const auto sec = section_cells(both, edie(two, both, {.fps = 10, .bin_s = 60}));
  REQUIRE(sec.size() == 10);
  CHECK(sec[3].name == "S");
  CHECK(sec[3].flow_veh_h() == doctest::Approx(3600).epsilon(1e-9));  // two lanes over the section's 100 m
  CHECK(sec[3].density_veh_km() == doctest::Approx(100).epsilon(1e-9));
  CHECK(sec[3].speed_kmh() == doctest::Approx(36).epsilon(1e-9));
  CHECK_THROWS_AS(edie(two, {lane("L", "S", 0)}, {.fps = 10, .bin_s = 0}), Error);
}

TEST_CASE("edie: on a synthetic flight the noisy positions give the exact positions' flow and speed") {
  const sim::LayoutSpec spec = sim::read_layout(test::source_dir() / "examples/data/layouts/03936.layout");
  const test::Flight noisy = test::fly(spec, 600, 0, 11);
  const test::Flight exact = test::fly(spec, 600, 0, 11, 0.25, 0.0, 0.0);
  const auto regions = regions_from_lanes(traffic::derive_lanes(noisy.data, {}), noisy.data);
  REQUIRE(regions.size() >= 20);
  const EdieOptions o{.fps = 10, .bin_s = 120};
  const auto a = section_cells(regions, edie(noisy.data, regions, o));
  const auto b = section_cells(regions, edie(exact.data, regions, o));
  REQUIRE(a.size() == b.size());
  std::vector<double> flow, density, speed;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (b[i].flow_veh_h() < 100) continue;
    flow.push_back(std::abs(a[i].flow_veh_h() / b[i].flow_veh_h() - 1));
    density.push_back(std::abs(a[i].density_veh_km() / b[i].density_veh_km() - 1));
    speed.push_back(std::abs(a[i].speed_kmh() / b[i].speed_kmh() - 1));
  }
  REQUIRE(flow.size() > 40);
  for (auto* v : {&flow, &density, &speed}) std::sort(v->begin(), v->end());
  MESSAGE(flow.size() << " section x 2-min cells, relative difference noisy vs exact positions (median / worst): flow "
                      << flow[flow.size() / 2] << " / " << flow.back() << ", density " << density[density.size() / 2]
                      << " / " << density.back() << ", speed " << speed[speed.size() / 2] << " / " << speed.back());
  // the worst cells hold a queue standing across a lane's end, where noise moves a standing vehicle
  // in and out of the stretch
  CHECK(flow[flow.size() / 2] < 0.01);
  CHECK(density[density.size() / 2] < 0.01);
  CHECK(speed[speed.size() / 2] < 0.01);
  CHECK(flow.back() < 0.05);
  CHECK(density.back() < 0.08);
  CHECK(speed.back() < 0.08);
}

TEST_CASE("stops: hysteresis keeps a creeping queue one stop and standstills at the ends are flagged") {
  DatasetTable d;
  const auto vehicle = [&](TrackId id, std::initializer_list<double> kmh) {
    FrameIndex f = 0;
    for (double v : kmh) add_row(d, id, f, {static_cast<double>(f), 0}, v), ++f;
  };
  vehicle(1, {30, 20, 8, 4, 3, 2, 6, 8, 12, 30});  // stops at 3 s, creeps (6, 8 < 10), goes at 8 s
  vehicle(2, {0, 0, 0, 20, 30});                   // standing at its first row
  vehicle(3, {30, 2, 2});                          // still standing at its last row
  vehicle(4, {30, 4, 20, 30});                     // a 1 s standstill
  const auto s = find_stops(d, {.fps = 1, .stop_kmh = 5, .go_kmh = 10, .min_stop_s = 1});
  REQUIRE(s.size() == 4);
  CHECK(s[0].vehicle == 1);
  CHECK(s[0].start_s == 3);
  CHECK(s[0].end_s == 8);
  CHECK(s[0].position_m.x() == 3);
  CHECK_FALSE(s[0].at_start);
  CHECK(s[1].at_start);
  CHECK(s[1].end_s == 3);
  CHECK(s[2].at_end);
  CHECK(s[2].start_s == 1);
  CHECK(s[3].duration_s() == 1);
  CHECK(find_stops(d, {.fps = 1, .min_stop_s = 2}).size() == 3);
  CHECK_THROWS_AS(find_stops(d, {.stop_kmh = 10, .go_kmh = 5}), Error);
}
