// SPDX-License-Identifier: MIT
/// @file Layout files of synthetic flights (sim/layout_file.hpp): the built-in 00003 layout as a
/// file builds the same paths, the file round-trips, errors name the line, the shipped layouts of
/// 00972 and 03936 build and turn the way their movements say, a layout derived from the lanes'
/// segmentation and a flight's truth recovers the directions and routes, and the camera a flight
/// was rendered with (sim/camera_log.hpp) decomposes back into its height and yaw.
#include <doctest/doctest.h>

#include <fstream>
#include <map>
#include <set>

#include "geotrack/geo/telemetry.hpp"
#include "geotrack/sim/camera_log.hpp"
#include "geotrack/sim/flight.hpp"
#include "geotrack/sim/layout_file.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("layout file: the built-in 00003 layout as lanes and routes builds the same paths") {
  const sim::Layout a = sim::songdo_00003_layout();
  const sim::Layout b = sim::build_layout(sim::songdo_00003_spec());
  REQUIRE(a.routes.size() == b.routes.size());
  CHECK(a.signal_groups == b.signal_groups);
  CHECK(a.parking.size() == b.parking.size());
  for (std::size_t r = 0; r < a.routes.size(); ++r) {
    const auto& x = a.routes[r];
    const auto& y = b.routes[r];
    CAPTURE(x.path.name());
    CHECK(x.path.name() == y.path.name());
    CHECK(x.movement == y.movement);
    CHECK(x.signal_group == y.signal_group);
    CHECK(x.flow_veh_per_h == y.flow_veh_per_h);
    CHECK(x.stop_s_px == doctest::Approx(y.stop_s_px));
    REQUIRE(x.path.samples().size() == y.path.samples().size());
    double worst = 0;
    for (std::size_t i = 0; i < x.path.samples().size(); ++i)
      worst = std::max(worst, (x.path.samples()[i] - y.path.samples()[i]).norm());
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("layout file: written and read back it is the same layout") {
  test::TempDir dir;
  const sim::LayoutSpec s = sim::songdo_00003_spec();
  sim::write_layout(dir / "00003.layout", s);
  const sim::LayoutSpec r = sim::read_layout(dir / "00003.layout");
  CHECK(r.scene == "00003");
  CHECK(r.signal_groups == 4);
  CHECK(r.gsd_m_per_px == 0.05);
  REQUIRE(r.lanes.size() == s.lanes.size());
  REQUIRE(r.routes.size() == s.routes.size());
  REQUIRE(r.parking.size() == s.parking.size());
  for (std::size_t i = 0; i < s.lanes.size(); ++i)
    for (std::size_t k = 0; k < s.lanes[i].points.size(); ++k)
      CHECK((r.lanes[i].points[k] - s.lanes[i].points[k]).norm() < 1e-2);
  for (std::size_t i = 0; i < s.routes.size(); ++i) {
    CHECK(r.routes[i].from == s.routes[i].from);
    CHECK(r.routes[i].to == s.routes[i].to);
    CHECK(r.routes[i].movement == s.routes[i].movement);
  }
  CHECK(sim::format_layout(r) == sim::format_layout(s));
}

TEST_CASE("layout file: errors name the file and line and field") {
  test::TempDir dir;
  auto expect = [&](const std::string& text, const std::string& part) {
    std::ofstream(dir / "x.layout") << text;
    try {
      (void)sim::read_layout(dir / "x.layout");
      FAIL("no error for " << text);
    } catch (const Error& e) {
      CAPTURE(e.what());
      CHECK(std::string(e.what()).find(part) != std::string::npos);
    }
  };
  const std::string head = "geotrack-layout 1\nscene s 100 100\nlane a 10 0,0 50,0\n";
  expect("hello\n", "not a geotrack layout file");
  expect(head + "route r a b straight 0 100\n", "x.layout:4: field 'to': unknown lane (value 'b')");
  expect(head + "lane b -3 0,0 1,1\nroute r a b straight 0 100\n", "x.layout:4: field 'width_px'");
  expect(head + "lane b 3 1,1 1,1\nroute r a b straight 0 100\n", "two distinct points");
  expect(head + "route r a - sideways 0 100\n", "field 'movement'");
  expect(head + "route r a - straight 0 abc\n", "field 'flow'");
  expect(head + "roundabout 1\n", "unknown keyword");
  expect(head, "no route");
  expect(head + "signal_groups 1\nroute r a - straight 3 100\n", "signal_groups");
}

TEST_CASE("layout file: the shipped layouts of 00972 and 03936 build and turn the way their movements say") {
  for (const char* name : {"00972", "03936"}) {
    const auto path = test::source_dir() / "examples/data/layouts" / (std::string(name) + ".layout");
    const sim::LayoutSpec s = sim::read_layout(path);
    CAPTURE(name);
    CHECK(s.scene == name);
    CHECK(s.routes.size() == 16);
    const sim::Layout l = sim::build_layout(s);
    std::set<int> groups;
    for (const auto& r : l.routes) {
      CAPTURE(r.path.name());
      groups.insert(r.signal_group);
      // heading change from entry to exit: left turns negative (image axes), right positive
      const double dh = std::remainder(r.path.heading(r.path.length()) - r.path.heading(0), 2 * M_PI) * 180 / M_PI;
      if (r.movement == sim::Movement::left) CHECK(dh < -45);
      if (r.movement == sim::Movement::right) CHECK(dh > 45);
      if (r.movement == sim::Movement::straight) CHECK(std::abs(dh) < 30);
      // the stop line is inside the image
      const Vec2 stop = r.path.point(r.stop_s_px);
      CHECK(stop.x() >= -1);
      CHECK(stop.x() <= 3841);
      CHECK(stop.y() >= -1);
      CHECK(stop.y() <= 2161);
    }
    CHECK(groups.size() == 4);
  }
}

namespace {
/// The built-in 00003 layout as a segmentation (each lane listed against its direction) and the
/// layout derived from it with a 40-s flight's truth.
struct Derived {
  sim::LayoutSpec spec;
  traffic::RoadSegmentation seg;
  sim::DerivedLayout dl;
};
Derived derive_00003() {
  Derived out;
  const auto scene_path = test::source_dir() / "examples/data/00003.jpg";
  const sim::LayoutSpec spec = sim::songdo_00003_spec();
  const sim::Scene scene = sim::load_scene(scene_path, test::source_dir() / "examples/data/00003.txt");
  sim::FlightOptions fo;
  fo.seconds = 40, fo.frame_w = 960, fo.frame_h = 540, fo.vehicles = 120, fo.warmup_s = 20;
  const sim::FlightPlan plan = sim::plan_flight(scene, sim::build_layout(spec), fo);
  traffic::DatasetTable d;
  for (const auto& f : plan.frames)
    for (const auto& r : f) {
      if (!r.in_truth) continue;
      d.vehicle_id.push_back(r.id), d.frame.push_back(r.frame);
      d.ortho_x.push_back(r.scene_px.x()), d.ortho_y.push_back(r.scene_px.y());
    }
  traffic::RoadSegmentation seg = sim::layout_to_segmentation(spec);
  for (auto& p : seg.lanes) std::swap(p.corners[0], p.corners[1]), std::swap(p.corners[2], p.corners[3]);
  out.dl = sim::layout_from_segmentation(seg, &d, {.fps = fo.fps});
  out.spec = spec, out.seg = seg;
  return out;
}
}  // namespace

TEST_CASE("layout: derived from the lanes' segmentation it has the lanes and widths and runs") {
  GEOTRACK_REQUIRE_FILE((test::source_dir() / "examples/data/00003.jpg").string());
  const Derived x = derive_00003();
  REQUIRE(x.dl.status == Status::ok);
  REQUIRE(x.dl.spec.lanes.size() == x.spec.lanes.size());
  for (std::size_t i = 0; i < x.spec.lanes.size(); ++i) CHECK(x.dl.spec.lanes[i].width_px == doctest::Approx(60));
  const sim::Layout built = sim::build_layout(x.dl.spec);  // and it runs
  CHECK(built.routes.size() == x.dl.spec.routes.size());
  // without a dataset: one unsignalised route per lane
  const sim::DerivedLayout bare = sim::layout_from_segmentation(x.seg, nullptr);
  CHECK(bare.spec.routes.size() == x.spec.lanes.size());
  CHECK(bare.spec.routes[0].signal_group < 0);
  CHECK(sim::layout_from_segmentation({}, nullptr).status == Status::empty_input);
}

// What the derivation achieves today, held as a floor (docs/synthetic.md, "Known limitations"): with
// the dataset 24 of the 28 lanes have an observed direction (the other 4 carry no vehicle far
// enough), and 7 of the 15 true routes are recovered among the routes it proposes (vehicles leave
// the frame before their exit lane is matched, so it also proposes routes the layout does not have).
TEST_CASE("layout: derived with a flight's truth it recovers the observed directions and part of the routes") {
  GEOTRACK_REQUIRE_FILE((test::source_dir() / "examples/data/00003.jpg").string());
  const Derived x = derive_00003();
  const auto& spec = x.spec;
  const auto& dl = x.dl;
  REQUIRE(dl.status == Status::ok);
  CHECK(dl.directions_observed >= 24);
  std::size_t right = 0;
  for (std::size_t i = 0; i < spec.lanes.size(); ++i) {
    const Vec2 a = spec.lanes[i].points.back() - spec.lanes[i].points.front();
    const Vec2 b = dl.spec.lanes[i].points.back() - dl.spec.lanes[i].points.front();
    const double cos_ab = a.normalized().dot(b.normalized());
    CAPTURE(spec.lanes[i].name);
    CHECK(std::abs(cos_ab) > 0.999);  // the lane's axis always; its direction when observed
    right += cos_ab > 0.999 ? 1 : 0;
  }
  CHECK(right >= dl.directions_observed);
  std::set<std::pair<std::string, std::string>> truth;
  std::map<std::pair<std::string, std::string>, sim::Movement> moves;
  for (const auto& r : spec.routes)
    truth.insert({r.from + ":1", r.to + ":1"}), moves[{r.from + ":1", r.to + ":1"}] = r.movement;
  std::size_t found = 0;
  for (const auto& r : dl.spec.routes) {
    const auto k = std::make_pair(r.from, r.to);
    if (!truth.count(k)) continue;
    CAPTURE(r.name);
    ++found;
    CHECK(r.movement == moves[k]);
  }
  MESSAGE(found << " of " << spec.routes.size() << " routes recovered (" << dl.spec.routes.size() << " proposed) from "
                << dl.vehicles_used << " vehicles");
  CHECK(found >= 7);
  CHECK(dl.spec.signal_groups == 4);
}

TEST_CASE(
    "camera log: the rendered camera decomposes into its height and yaw and the telemetry tier places the truth") {
  const auto scene_path = test::source_dir() / "examples/data/00003.jpg";
  GEOTRACK_REQUIRE_FILE(scene_path.string());
  const sim::Scene scene = sim::load_scene(scene_path, test::source_dir() / "examples/data/00003.txt");
  sim::FlightOptions fo;
  fo.seconds = 3, fo.vehicles = 20, fo.warmup_s = 20;
  const sim::FlightPlan plan = sim::plan_flight(scene, sim::songdo_00003_layout(), fo);
  const geo::CameraModel cam = geo::camera_by_name("mavic3");
  const auto truth = sim::camera_truth(plan, cam);
  REQUIRE(truth.size() == plan.frame_count());
  const double f_px = cam.focal_px(cam.default_focal_mm(), fo.frame_w);
  for (std::size_t k : {std::size_t{0}, plan.frame_count() / 2, plan.frame_count() - 1}) {
    const auto& p = plan.poses[k];
    const double gsd_frame = fo.traffic.gsd_m_per_px / (p.scale * fo.drone.view_zoom * fo.frame_w / plan.scene_w);
    CAPTURE(k);
    CHECK(truth[k].height_m == doctest::Approx(f_px * gsd_frame).epsilon(0.005));
    CHECK(truth[k].yaw_deg == doctest::Approx(-p.rotation_deg).epsilon(0.02).scale(1));
    CHECK(truth[k].tilt_deg < 1.0);
    CHECK(truth[k].residual_px < 1.0);
  }
  const io::FlightLog log = sim::synthetic_flight_log(plan, cam, truth);
  CHECK(*log[0].focal_len == doctest::Approx(24));
  CHECK(*log[0].gb_pitch == -90);
  // the log's camera over the truth: positions within a few decimetres (the unlogged tilt)
  const geo::TelemetryInputs in = geo::telemetry_inputs(log, 0, fo.frame_w, fo.frame_h);
  REQUIRE(in.status == Status::ok);
  CHECK(in.camera.name == "mavic3");
  const geo::TelemetryTier t = geo::telemetry_tier(in.pose, geo::epsg5186());
  REQUIRE(t.frame == geo::LocalFrame::crs);
  const sim::LocalProjection proj;
  double worst = 0;
  for (const auto& r : plan.frames[0]) {
    const auto m = apply(plan.frame_from_scene[0], r.scene_px);
    if (!m || m.point.x() < 0 || m.point.y() < 0 || m.point.x() > fo.frame_w || m.point.y() > fo.frame_h) continue;
    const Vec2 want = proj.forward(plan.affine.lonlat(r.scene_px));
    worst = std::max(worst, (t.georeferencer.georeference(m.point).local - want).norm());
  }
  MESSAGE("telemetry tier on the synthetic log: worst position error " << worst << " m");
  CHECK(worst < 1.5);
}
