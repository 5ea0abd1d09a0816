// SPDX-License-Identifier: MIT
/// @file Traffic conflicts on constructed scenes with hand-computed answers: a crossing and a
/// merge at a stated PET, a rear end closing at a stated speed, and their decoys (a PET just above
/// the threshold, paths crossing 10 s apart, a creeping queue, vehicles side by side).
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "geotrack/measures/conflicts.hpp"
#include "geotrack/measures/gate_file.hpp"
#include "geotrack/measures/tables.hpp"
#include "geotrack/traffic/heading.hpp"
#include "error_of.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::measures;

namespace {

constexpr double kFps = 30;

/// A vehicle of 4.5 x 1.8 m on the straight line from `start` along `heading_deg` at `speed`
/// (m/s), frames f0..f1 (30 frames/s), at `start` on frame f0.
void drive(DatasetTable& d, TrackId id, Vec2 start, double heading_deg, double speed, FrameIndex f0, FrameIndex f1,
           double length = 4.5) {
  const double h = heading_deg * M_PI / 180;
  const Vec2 u(std::cos(h), std::sin(h));
  for (FrameIndex f = f0; f <= f1; ++f) {
    const Vec2 p = start + u * speed * static_cast<double>(f - f0) / kFps;
    d.vehicle_id.push_back(id), d.frame.push_back(f), d.local_x.push_back(p.x()), d.local_y.push_back(p.y());
    d.ortho_x.push_back(p.x() * 10), d.ortho_y.push_back(-p.y() * 10);
    d.longitude.push_back(127 + p.x() * 1e-5), d.latitude.push_back(37 + p.y() * 1e-5);
    d.speed_kmh.push_back(speed * 3.6), d.accel_mps2.push_back(0), d.vehicle_class.push_back(0);
    d.length_m.push_back(length), d.width_m.push_back(1.8), d.visibility.push_back(1);
  }
}

/// Vehicle 1 east along y = 0 at 10 m/s, at the origin at t = 5 s; vehicle 2 along `heading_deg`
/// at 10 m/s through the origin at t = 5 + lag_s. Both 4.5 m long: PET = lag - 0.45 s.
DatasetTable crossing(double heading_deg, double lag_s) {
  DatasetTable d;
  drive(d, 1, {-50, 0}, 0, 10, 0, 300);
  const double h = heading_deg * M_PI / 180;
  const double t0 = 5 + lag_s - 5;  // vehicle 2 starts 50 m before the origin, 5 s ahead of its passage
  const auto f0 = static_cast<FrameIndex>(std::lround(t0 * kFps));
  const double lead = 50 + 10 * (t0 - static_cast<double>(f0) / kFps);  // exact start for the rounded frame
  drive(d, 2, -lead * Vec2(std::cos(h), std::sin(h)), heading_deg, 10, f0, f0 + 300);
  return d;
}

ConflictOptions options() { return {.fps = kFps}; }

}  // namespace

TEST_CASE("conflicts: a right-angle crossing has the PET of its lag less the two half lengths") {
  const Conflicts cs = find_conflicts(crossing(90, 1.35), options());
  REQUIRE(cs.list.size() == 1);
  const Conflict& c = cs.list[0];
  CHECK(c.vehicle_a == 1);
  CHECK(c.vehicle_b == 2);
  CHECK(c.pet_s == doctest::Approx(0.9).epsilon(1e-9));
  CHECK(c.start_s == doctest::Approx(5.225).epsilon(1e-9));  // the rear of 1 leaves the origin
  CHECK(c.end_s == doctest::Approx(6.125).epsilon(1e-9));    // the front of 2 reaches it
  CHECK(c.time_s == c.end_s);
  CHECK(std::isnan(c.min_ttc_s));  // at constant velocities the rectangles never touch
  CHECK(c.type == ConflictType::crossing);
  CHECK(c.severity == ConflictSeverity::medium);
  CHECK(c.angle_deg == doctest::Approx(90).epsilon(1e-9));
  CHECK(c.position_m.norm() < 1e-9);
  CHECK(c.speed_a_kmh == doctest::Approx(36));
}

TEST_CASE("conflicts: paths crossing at 60 degrees are a lane change and a PET of 0.3 s is severe") {
  const Conflicts cs = find_conflicts(crossing(60, 0.75), options());
  REQUIRE(cs.list.size() == 1);
  CHECK(cs.list[0].pet_s == doctest::Approx(0.3).epsilon(1e-9));
  CHECK(cs.list[0].type == ConflictType::lane_change);
  CHECK(cs.list[0].severity == ConflictSeverity::high);
}

TEST_CASE("conflicts: a PET just above the threshold and paths crossing 10 s apart are no conflict") {
  for (const double lag : {1.5 + 0.45 + 0.05, 10.0}) {
    CAPTURE(lag);
    const Conflicts cs = find_conflicts(crossing(90, lag), options());
    CHECK(cs.list.empty());
  }
  // the same first one with a threshold above its PET
  ConflictOptions o = options();
  o.pet_s = 1.6;
  REQUIRE(find_conflicts(crossing(90, 1.5 + 0.45 + 0.05), o).list.size() == 1);
  CHECK(find_conflicts(crossing(90, 1.5 + 0.45 + 0.05), o).list[0].pet_s == doctest::Approx(1.55).epsilon(1e-9));
}

TEST_CASE("conflicts: a follower closing at 10 m/s has the TTC of its gap over the closing speed") {
  // leader from x = 30 at 2 m/s, follower from 0 at 12 m/s, both 4.5 m: gap 25.5 - 10 t; the
  // follower's rows end at t = 2 s (gap 5.5 m)
  DatasetTable d;
  drive(d, 7, {30, 0}, 0, 2, 0, 150);
  drive(d, 8, {0, 0}, 0, 12, 0, 60);
  const Conflicts cs = find_conflicts(d, options());
  REQUIRE(cs.list.size() == 1);
  const Conflict& c = cs.list[0];
  CHECK(c.vehicle_a == 8);  // the follower closes on the leader
  CHECK(c.vehicle_b == 7);
  CHECK(c.type == ConflictType::rear_end);
  CHECK(c.min_ttc_s == doctest::Approx(0.55).epsilon(1e-9));
  CHECK(c.time_s == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(c.start_s == doctest::Approx(32 / kFps).epsilon(1e-12));  // gap <= 15 m from t = 1.05 s
  CHECK(c.end_s == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(c.max_drac_mps2 == doctest::Approx(100 / (2 * 5.5)).epsilon(1e-9));
  CHECK(std::isnan(c.pet_s));
  CHECK(c.severity == ConflictSeverity::medium);
  CHECK(c.position_m.y() == doctest::Approx(0));

  ConflictOptions o = options();
  o.min_closing_mps = 10.5;  // closing at 10 m/s: not a conflict any more
  CHECK(find_conflicts(d, o).list.empty());
}

TEST_CASE("conflicts: a creeping queue and vehicles side by side are no conflict") {
  DatasetTable d;
  drive(d, 1, {10, 0}, 0, 0.5, 0, 300);  // a queue creeping at 0.5 m/s ...
  drive(d, 2, {0, 0}, 0, 1.5, 0, 150);   // ... closed on at 1 m/s (below 2 m/s)
  drive(d, 3, {0, 3.5}, 0, 12, 0, 300);  // two lanes side by side at the same speed
  drive(d, 4, {-8, 7.0}, 0, 12, 0, 300);
  const Conflicts cs = find_conflicts(d, options());
  CHECK(cs.list.empty());
  CHECK(cs.path_crossings == 0);
}

TEST_CASE("conflicts: the events of a pair a little apart are one conflict") {
  // the follower closes on the leader twice: its rows 0..39 predict contact at 2.55 s; rows
  // 100..130, 20 m behind again at 3.33 s, below the TTC threshold from 3.83 s. 1.28 s apart: two
  // conflicts with the merge gap of 1 s, one with 1.5 s. The motion is given (the follower's
  // velocity exactly 12 m/s east), as a tracker's jump would not be.
  DatasetTable d;
  drive(d, 7, {30, 0}, 0, 2, 0, 150);
  drive(d, 8, {0, 0}, 0, 12, 0, 39);
  drive(d, 8, {36.0 + 2.0 / 3 - 4.5 - 20, 0}, 0, 12, 100, 130);
  traffic::DatasetMotion m = traffic::dataset_motion(d, {.fps = kFps});
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.vehicle_id[i] == 8) m.vx_mps[i] = 12, m.vy_mps[i] = 0, m.heading_deg[i] = 0;
  const Conflicts two = find_conflicts(d, m, options());
  REQUIRE(two.list.size() == 2);
  CHECK(two.list[0].min_ttc_s == doctest::Approx((25.5 - 13) / 10).epsilon(1e-9));  // frame 39
  CHECK(two.list[1].start_s == doctest::Approx(115 / kFps).epsilon(1e-12));
  ConflictOptions o = options();
  o.merge_gap_s = 1.5;
  const Conflicts one = find_conflicts(d, m, o);
  REQUIRE(one.list.size() == 1);
  CHECK(one.list[0].start_s == doctest::Approx(32 / kFps).epsilon(1e-12));
  CHECK(one.list[0].end_s == doctest::Approx(130 / kFps).epsilon(1e-12));
}

TEST_CASE("conflicts: the CSV and the GeoJSON carry every conflict") {
  const DatasetTable d = crossing(90, 1.35);
  const Conflicts cs = find_conflicts(d, options());
  const std::string csv = format_conflicts(cs);
  CHECK(csv.rfind("Conflict,Type,Severity,Vehicle_A", 0) == 0);
  CHECK(csv.find("\n1,crossing,medium,1,car,2,car,6.125,5.225,6.125,,,0.900,90.0,36.0,36.0,") != std::string::npos);
  const auto j = nlohmann::json::parse(format_conflicts_geojson(cs, site_frame(d)));
  REQUIRE(j["features"].size() == 1);
  CHECK(j["features"][0]["geometry"]["coordinates"][0].get<double>() == doctest::Approx(127).epsilon(1e-12));
  CHECK(j["features"][0]["properties"]["pet_s"].get<double>() == doctest::Approx(0.9));
  CHECK(j["features"][0]["properties"]["min_ttc_s"].is_null());
}

TEST_CASE("conflicts: invalid options name the field") {
  const DatasetTable d = crossing(90, 1.45);
  ConflictOptions o = options();
  o.ttc_s = 0;
  CHECK(test::error_of([&] { (void)find_conflicts(d, o); }).find("ttc_s") != std::string::npos);
  o = options();
  o.rear_end_deg = 90, o.crossing_deg = 60;
  CHECK(test::error_of([&] { (void)find_conflicts(d, o); }).find("rear_end_deg") != std::string::npos);
  o = options();
  o.medium_s = 0.2;
  CHECK(test::error_of([&] { (void)find_conflicts(d, o); }).find("high_s") != std::string::npos);
}
