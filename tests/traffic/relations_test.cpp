// SPDX-License-Identifier: MIT
/// @file Heading and lane relations (traffic/heading.hpp, traffic/lane_relations.hpp) on
/// constructed scenes with known answers: constant-speed vehicles in two lanes of a rotated road,
/// a vehicle that stops and turns, one that never moves, and the degenerate inputs.
#include <doctest/doctest.h>

#include <cmath>

#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/lane_relations.hpp"

using namespace geotrack;
using namespace geotrack::traffic;

namespace {
constexpr double kFps = 30;

/// Appends one row (visible, not interpolated) at local position p.
void add_row(DatasetTable& d, TrackId id, FrameIndex k, Vec2 p, double length, double speed_mps,
             const std::string& section, std::int64_t lane) {
  d.vehicle_id.push_back(id), d.frame.push_back(k), d.timestamp.emplace_back();
  d.ortho_x.push_back(p.x()), d.ortho_y.push_back(-p.y()), d.local_x.push_back(p.x()), d.local_y.push_back(p.y());
  d.latitude.push_back(37), d.longitude.push_back(127), d.length_m.push_back(length), d.width_m.push_back(1.9);
  d.vehicle_class.push_back(0), d.speed_kmh.push_back(speed_mps * 3.6), d.accel_mps2.push_back(0);
  d.road_section.push_back(section), d.lane.push_back(lane), d.visibility.push_back(1), d.interpolated.push_back(0);
}

/// Two lanes of section "A" running at 30 deg; lane 2 lies 3.5 m to the right of lane 1.
struct TwoLaneScene {
  Vec2 u{std::cos(M_PI / 6), std::sin(M_PI / 6)};  // direction of travel
  Vec2 left{-std::sin(M_PI / 6), std::cos(M_PI / 6)};
  Vec2 origin{170000, 532000};
  struct Car {
    TrackId id;
    std::int64_t lane;
    double s0, v, length;
  };
  std::vector<Car> cars{
      {1, 1, 0, 10, 4.5}, {2, 1, 20, 8, 4.5}, {3, 2, 2, 12, 4.0}, {4, 2, 30, 12, 5.0}, {5, 2, -15, 12, 4.6}};
  DatasetTable d;
  int frames = 60;
  [[nodiscard]] Vec2 pos(const Car& c, int k) const {
    return origin + (c.s0 + c.v * k / kFps) * u - (c.lane == 2 ? 3.5 : 0.0) * left;
  }
  TwoLaneScene() {
    d.has_road = true;
    for (int k = 0; k < frames; ++k)
      for (const auto& c : cars) add_row(d, c.id, k, pos(c, k), c.length, c.v, "A", c.lane);
  }
};
}  // namespace

TEST_CASE("heading: defaults are pinned and conversions follow the documented conventions") {
  const HeadingOptions o;
  CHECK(o.fps == doctest::Approx(29.97002997));
  CHECK(o.min_rows == 3);
  CHECK(o.standstill_mps == 0.5);
  const LaneRelationOptions r;
  CHECK(r.min_speed_mps == 0.5);
  CHECK(r.min_closing_mps == 0.1);
  CHECK(heading_deg(1, 0) == 0);
  CHECK(heading_deg(0, 1) == doctest::Approx(90));
  CHECK(sumo_angle_deg(0) == doctest::Approx(90));     // east
  CHECK(sumo_angle_deg(90) == doctest::Approx(0));     // north
  CHECK(sumo_angle_deg(180) == doctest::Approx(270));  // west
  CHECK(sumo_angle_deg(-90) == doctest::Approx(180));  // south
  CHECK(positive_heading_deg(-90) == doctest::Approx(270));
  CHECK(std::isnan(sumo_angle_deg(std::nan(""))));
  CHECK_THROWS_AS(validate(HeadingOptions{.fps = 0}), Error);
  CHECK_THROWS_AS(validate(HeadingOptions{.standstill_mps = -1}), Error);
  CHECK_THROWS_AS(validate(LaneRelationOptions{.min_closing_mps = 0}), Error);
}

TEST_CASE("heading: constant velocity gives the exact velocity and heading on every row but the first") {
  TwoLaneScene sc;
  const auto m = dataset_motion(sc.d, {.fps = kFps});
  REQUIRE(m.size() == sc.d.size());
  CHECK(m.vehicles == 5);
  CHECK(m.never_moved == 0);
  for (std::size_t i = 0; i < sc.d.size(); ++i) {
    CAPTURE(i);
    CHECK(m.heading_deg[i] == doctest::Approx(30).epsilon(1e-9));  // held backwards onto the first row too
    if (sc.d.frame[i] == 0) {
      CHECK(std::isnan(m.vx_mps[i]));
      continue;
    }
    const double v = sc.cars[static_cast<std::size_t>(sc.d.vehicle_id[i] - 1)].v;
    CHECK(m.vx_mps[i] == doctest::Approx(v * sc.u.x()).epsilon(1e-9));
    CHECK(m.vy_mps[i] == doctest::Approx(v * sc.u.y()).epsilon(1e-9));
    if (sc.d.frame[i] >= 2) CHECK(std::abs(m.ax_mps2[i]) < 1e-6);
  }
}

TEST_CASE(
    "heading: held while standing still then follows the new direction and is NaN for a vehicle that never moved") {
  DatasetTable d;
  Vec2 p(0, 0);
  FrameIndex k = 0;
  for (int i = 0; i < 60; ++i, ++k) add_row(d, 7, k, p, 4.5, 10, "", kNoLane), p.x() += 10 / kFps;  // east
  for (int i = 0; i < 150; ++i, ++k) add_row(d, 7, k, p, 4.5, 0, "", kNoLane);                      // stop
  for (int i = 0; i < 60; ++i, ++k) p.y() += 10 / kFps, add_row(d, 7, k, p, 4.5, 10, "", kNoLane);  // north
  for (int i = 0; i < 30; ++i) add_row(d, 8, i, Vec2(50, 50), 4.5, 0, "", kNoLane);                 // parked
  const auto m = dataset_motion(d, {.fps = kFps});
  CHECK(m.vehicles == 2);
  CHECK(m.never_moved == 1);
  CHECK(m.heading_deg[10] == 0);
  CHECK(m.heading_deg[60 + 75] == 0);  // middle of the stop: held from the eastward motion
  CHECK(std::hypot(m.vx_mps[135], m.vy_mps[135]) < 0.01);
  CHECK(m.heading_deg[269] == doctest::Approx(90));  // far from the turn: exactly north
  for (std::size_t i = 270; i < d.size(); ++i) CHECK(std::isnan(m.heading_deg[i]));
  // unusable rows (not visible) take the held heading and have no velocity
  d.visibility[20] = 0;
  const auto m2 = dataset_motion(d, {.fps = kFps});
  CHECK(std::isnan(m2.vx_mps[20]));
  CHECK(m2.heading_deg[20] == 0);
}

TEST_CASE("lane relations: preceding and following vehicles and neighbours with DHW / THW / TTC on a two-lane road") {
  TwoLaneScene sc;
  const auto m = dataset_motion(sc.d, {.fps = kFps});
  const auto r = lane_relations(sc.d, m);
  REQUIRE(r.status == Status::ok);
  REQUIRE(r.lanes.size() == 2);
  CHECK(r.lanes[0].direction.x() == doctest::Approx(sc.u.x()));
  CHECK(r.lanes[0].right == 1);  // lane 2 is on the right of lane 1
  CHECK(r.lanes[0].left == -1);
  CHECK(r.lanes[1].left == 0);
  for (std::size_t i = 0; i < sc.d.size(); ++i) {
    const double t = static_cast<double>(sc.d.frame[i]) / kFps;
    CAPTURE(i);
    switch (sc.d.vehicle_id[i]) {
      case 1: {
        CHECK(r.preceding[i] == 2);
        CHECK(r.following[i] == 0);
        const double dhw = (20 + 8 * t) - (10 * t) - 4.5;
        CHECK(r.dhw_m[i] == doctest::Approx(dhw).epsilon(1e-9));
        CHECK(r.thw_s[i] == doctest::Approx(dhw / 10).epsilon(1e-9));
        CHECK(r.ttc_s[i] == doctest::Approx(dhw / 2).epsilon(1e-9));
        CHECK(r.speed_along_mps[i] == doctest::Approx(10));
        CHECK(r.preceding_speed_mps[i] == doctest::Approx(8));
        CHECK(r.left_preceding[i] + r.left_alongside[i] + r.left_following[i] == 0);
        // right lane: car 3 (s = 2 + 12 t, length 4) overlaps car 1 until its rear passes car 1's front
        const double front1 = 10 * t + 2.25, rear3 = 2 + 12 * t - 2.0;
        CHECK(r.right_alongside[i] == (rear3 < front1 ? 3 : 0));
        CHECK(r.right_preceding[i] == (rear3 < front1 ? 4 : 3));
        CHECK(r.right_following[i] == 5);
        break;
      }
      case 2:
        CHECK(r.preceding[i] == 0);
        CHECK(r.following[i] == 1);
        CHECK(std::isnan(r.dhw_m[i]));
        CHECK(std::isnan(r.thw_s[i]));
        CHECK(std::isnan(r.ttc_s[i]));
        break;
      case 3: {
        CHECK(r.preceding[i] == 4);
        CHECK(r.following[i] == 5);
        const double dhw = 28 - 4.5;
        CHECK(r.dhw_m[i] == doctest::Approx(dhw).epsilon(1e-9));
        CHECK(r.thw_s[i] == doctest::Approx(dhw / 12).epsilon(1e-9));
        CHECK(std::isnan(r.ttc_s[i]));  // same speed: not closing
        CHECK(r.right_preceding[i] + r.right_alongside[i] + r.right_following[i] == 0);
        CHECK((r.left_alongside[i] == 1 || r.left_following[i] == 1));
        break;
      }
      case 5:
        CHECK(r.preceding[i] == 3);
        CHECK(r.dhw_m[i] == doctest::Approx(17 - 4.3).epsilon(1e-9));
        break;
      default:
        break;
    }
  }
}

TEST_CASE("lane relations: degenerate inputs are outcomes with a status") {
  DatasetTable empty;
  CHECK(lane_relations(empty, dataset_motion(empty)).status == Status::empty_input);
  CHECK(dataset_motion(empty).status == Status::empty_input);
  TwoLaneScene sc;
  sc.d.has_road = false;
  const auto m = dataset_motion(sc.d, {.fps = kFps});
  const auto r = lane_relations(sc.d, m);
  CHECK(r.status == Status::not_available);
  CHECK(r.preceding.size() == sc.d.size());
  CHECK(r.preceding[5] == 0);
  DatasetMotion wrong;
  CHECK_THROWS_AS((void)lane_relations(sc.d, wrong), Error);
  // a row without a lane, a lane whose vehicles never moved: no relations, no crash
  sc.d.has_road = true;
  sc.d.lane[0] = kNoLane;
  sc.d.road_section[1] = "";
  const auto r2 = lane_relations(sc.d, dataset_motion(sc.d, {.fps = kFps}));
  CHECK(r2.lane_key[0] == -1);
  CHECK(r2.preceding[0] == 0);
  CHECK(r2.preceding[2] == 4);  // car 3, frame 0, unaffected
}
