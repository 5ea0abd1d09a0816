// SPDX-License-Identifier: MIT
/// @file The standstill detector (traffic/standstill.hpp) on every vehicle of a synthetic flight over
/// a real Songdo scene seen through the simulated detector (the paper's 2.2 px centre error,
/// correlated in time), against the simulator's own speeds.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <string>

#include "geotrack/sim.hpp"
#include "geotrack/sim/detector.hpp"
#include "geotrack/sim/georef.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/standstill.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
struct Track {
  std::vector<FrameIndex> frame;
  std::vector<double> x, y, v;  // measured x, y (m), true speed (m/s)
};
}  // namespace

TEST_CASE("standstill: every vehicle of a synthetic flight through the simulated detector") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const sim::Scene scene = sim::load_scene(test::data_path("songdo-scenes/00003.jpg"),
                                           test::data_path("songdo-scenes/00003.txt"), {.inpaint_downscale = 4});
  sim::FlightOptions o;
  o.seconds = 40, o.frame_w = 3840, o.frame_h = 2160, o.warmup_s = 60, o.seed = 11;
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  sim::DetectorOptions dopt;
  dopt.miss_prob = 0, dopt.false_positives_per_frame = 0, dopt.class_confusion_prob = 0;
  sim::SimulatedDetector det(dopt, 99, o.frame_w, o.frame_h, o.fps);
  const sim::LocalProjection proj;
  std::map<TrackId, Track> tracks;
  for (std::size_t k = 0; k < plan.frame_count(); ++k)
    for (const auto& r : plan.frames[k]) {
      if (!r.in_truth || !sim::visible_4px(r.box, o.frame_w, o.frame_h)) continue;
      const auto boxes = det.detect({{r.clipped, r.class_id, r.visible_fraction, r.id}});
      if (boxes.size() != 1) continue;
      const auto px = apply(plan.frame_from_scene[k].inverse(), Vec2(boxes[0].box.cx, boxes[0].box.cy));
      if (!px) continue;
      const Vec2 m = proj.forward(plan.affine.lonlat(px.point));
      Track& t = tracks[r.id];
      t.frame.push_back(static_cast<FrameIndex>(k)), t.x.push_back(m.x()), t.y.push_back(m.y());
      t.v.push_back(r.speed_mps);
    }
  const traffic::smoothing::Gaussian g;  // the paper's sigma
  struct Bin {
    std::size_t rows = 0, zeroed = 0;
    double err = 0, err0 = 0;  // sum of (measured - true) km/h without / with the detector
    double abs_err = 0, abs_err0 = 0;
  };
  Bin standing, creeping, slow, moving;  // true 0, (0, 2), [2, 10), >= 10 km/h
  for (const auto& [id, t] : tracks) {
    if (t.frame.size() < 15) continue;
    const auto kin = traffic::track_kinematics(t.frame, t.x, t.y, g, {.fps = o.fps});
    const auto st = traffic::standing_rows(t.frame, t.x, t.y, o.fps);
    for (std::size_t i = 0; i < t.frame.size(); ++i) {
      if (!std::isfinite(kin.speed_mps[i])) continue;
      const double truth = t.v[i] * 3.6, raw = kin.speed_mps[i] * 3.6, zeroed = st[i] ? 0.0 : raw;
      Bin& b = truth == 0 ? standing : truth < 2 ? creeping : truth < 10 ? slow : moving;
      ++b.rows, b.zeroed += st[i];
      b.err += raw - truth, b.err0 += zeroed - truth;
      b.abs_err += std::abs(raw - truth), b.abs_err0 += std::abs(zeroed - truth);
    }
  }
  const auto mean = [](double s, std::size_t n) { return n ? s / static_cast<double>(n) : 0.0; };
  for (const auto& [name, b] : {std::pair<std::string, const Bin&>{"standing", standing},
                                {"creeping", creeping},
                                {"slow", slow},
                                {"moving", moving}})
    MESSAGE(name << ": " << b.rows << " rows, " << b.zeroed << " read 0; mean error " << mean(b.err, b.rows) << " -> "
                 << mean(b.err0, b.rows) << " km/h, mean |error| " << mean(b.abs_err, b.rows) << " -> "
                 << mean(b.abs_err0, b.rows));
  REQUIRE(standing.rows > 5000);
  REQUIRE(moving.rows > 5000);
  CHECK(mean(standing.err, standing.rows) > 1.5);  // the bias it removes
  CHECK(std::abs(mean(standing.err0, standing.rows)) < 0.3);
  CHECK(moving.zeroed == 0);  // nothing at >= 10 km/h reads 0
  CHECK(mean(slow.abs_err0, slow.rows) <= mean(slow.abs_err, slow.rows) + 0.2);
}
