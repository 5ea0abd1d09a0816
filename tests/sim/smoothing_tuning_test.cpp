// SPDX-License-Identifier: MIT
/// @file Smoothing-filter tuning against a probe vehicle (metrics/smoothing_tuning.hpp) on a
/// synthetic flight over a real Songdo scene: the probe is a vehicle's truth (position, true
/// speed); the "measured" trajectory is the same vehicle seen through the simulated detector
/// (the paper's 2.2 px centre error, correlated in time) and mapped to the local CRS exactly.
#include <doctest/doctest.h>

#include <map>

#include "geotrack/metrics/smoothing_tuning.hpp"
#include "geotrack/sim.hpp"
#include "geotrack/sim/detector.hpp"
#include "geotrack/sim/georef.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

struct ProbeCase {
  std::vector<FrameIndex> frame;
  std::vector<double> x, y;    // measured (m)
  std::vector<double> tx, ty;  // true (m)
  std::vector<Vec2> ref;
  std::vector<double> ref_kmh;
  double fps = 0;
};

/// The moving vehicle with the most visible truth rows, measured through the simulated detector.
ProbeCase probe_case() {
  static const sim::Scene scene = sim::load_scene(test::data_path("songdo-scenes/00003.jpg"),
                                                  test::data_path("songdo-scenes/00003.txt"), {.inpaint_downscale = 4});
  sim::FlightOptions o;
  o.seconds = 12, o.frame_w = 1280, o.frame_h = 720, o.warmup_s = 30, o.seed = 7;
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  std::map<TrackId, std::size_t> visible_rows;
  std::map<TrackId, double> speed_sum;
  for (const auto& f : plan.frames)
    for (const auto& r : f)
      if (r.in_truth && sim::visible_4px(r.box, o.frame_w, o.frame_h))
        ++visible_rows[r.id], speed_sum[r.id] += r.speed_mps;
  TrackId best = 0;
  std::size_t most = 0;
  for (const auto& [id, n] : visible_rows)
    if (n > most && speed_sum[id] / static_cast<double>(n) > 3) most = n, best = id;
  REQUIRE(most > 100);
  sim::DetectorOptions d;
  d.miss_prob = 0, d.false_positives_per_frame = 0, d.class_confusion_prob = 0;
  sim::SimulatedDetector det(d, 99, o.frame_w, o.frame_h, o.fps);
  const sim::LocalProjection proj;
  ProbeCase c;
  c.fps = o.fps;
  for (std::size_t k = 0; k < plan.frame_count(); ++k)
    for (const auto& r : plan.frames[k]) {
      if (r.id != best || !r.in_truth || !sim::visible_4px(r.box, o.frame_w, o.frame_h)) continue;
      const auto boxes = det.detect({{r.clipped, r.class_id, r.visible_fraction, r.id}});
      REQUIRE(boxes.size() == 1);
      const auto scene_px = apply(plan.frame_from_scene[k].inverse(), Vec2(boxes[0].box.cx, boxes[0].box.cy));
      REQUIRE(scene_px);
      const Vec2 m = proj.forward(plan.affine.lonlat(scene_px.point));
      const Vec2 t = proj.forward(plan.affine.lonlat(r.scene_px));
      c.frame.push_back(static_cast<FrameIndex>(k));
      c.x.push_back(m.x()), c.y.push_back(m.y()), c.tx.push_back(t.x()), c.ty.push_back(t.y());
      c.ref.push_back(t), c.ref_kmh.push_back(r.speed_mps * 3.6);
    }
  return c;
}

/// Planned once per run (the flight takes seconds).
const ProbeCase& cached() {
  static const ProbeCase c = probe_case();
  return c;
}

}  // namespace

TEST_CASE("smoothing tuning: the grid against a synthetic probe vehicle") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto& c = cached();
  metrics::TuningGrid g;
  g.sigmas = {1, 2, 4, 8, 14, 20, 30};
  g.windows = {5, 15, 31, 61};
  g.orders = {1, 2, 3};
  g.kinematics.fps = c.fps;
  const auto r = metrics::tune_smoothing(c.frame, c.x, c.y, c.ref, c.ref_kmh, g);
  REQUIRE(r.status == Status::ok);
  REQUIRE(r.rows.size() == 7 + 4 * 3);
  // The dataset keeps raw positions: d_P does not depend on the speed smoother.
  for (const auto& row : r.rows) CHECK(row.mean_d_p_m == doctest::Approx(r.rows[0].mean_d_p_m));
  CHECK(r.rows[0].mean_d_p_m < 0.15);  // the detector's centre error (~6 cm) plus the box-centre offset
  // The best setting is the minimum of the table, and smoothing beats (almost) none.
  for (const auto& row : r.rows) CHECK(r.rows[r.best_abs_dv].mean_abs_dv_kmh <= row.mean_abs_dv_kmh);
  const auto& raw = r.rows[0];  // Gaussian sigma 1
  CHECK(r.rows[r.best_abs_dv].mean_abs_dv_kmh < 0.8 * raw.mean_abs_dv_kmh);
  CHECK(r.rows[r.best_abs_dv].setting.label() != raw.setting.label());
  MESSAGE("probe: ", c.frame.size(), " rows; sigma 1: ", raw.mean_abs_dv_kmh, " km/h; best ",
          r.rows[r.best_abs_dv].setting.label(), ": ", r.rows[r.best_abs_dv].mean_abs_dv_kmh, " km/h; d_P ",
          raw.mean_d_p_m, " m");

  // Smoothing the positions too changes d_P.
  g.smooth_positions = true;
  const auto p = metrics::tune_smoothing(c.frame, c.x, c.y, c.ref, c.ref_kmh, g);
  CHECK(p.rows[4].mean_d_p_m != doctest::Approx(r.rows[4].mean_d_p_m));
  for (const auto& row : p.rows) CHECK(p.rows[p.best_d_p].mean_d_p_m <= row.mean_d_p_m);
}

TEST_CASE("smoothing tuning: the truth as the measurement is almost exact") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto& c = cached();
  metrics::TuningGrid g;
  g.sigmas = {14};
  g.windows = {15};
  g.orders = {2};
  g.kinematics.fps = c.fps;
  const auto r = metrics::tune_smoothing(c.frame, c.tx, c.ty, c.ref, c.ref_kmh, g);
  REQUIRE(r.rows.size() == 2);
  for (const auto& row : r.rows) {
    CHECK(row.mean_d_p_m < 1e-6);
    CHECK(row.mean_abs_dv_kmh < 1.0);  // the speed between frames vs the instantaneous speed
  }
  g.orders = {15};  // order >= window: not a valid pair, left out
  CHECK(metrics::tune_smoothing(c.frame, c.tx, c.ty, c.ref, c.ref_kmh, g).rows.size() == 1);
  std::vector<FrameIndex> bad = c.frame;
  bad[3] = bad[2];
  CHECK_THROWS_AS((void)metrics::tune_smoothing(bad, c.tx, c.ty, c.ref, c.ref_kmh, g), Error);
}
