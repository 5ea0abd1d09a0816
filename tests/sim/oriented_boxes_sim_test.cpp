// SPDX-License-Identifier: MIT
/// @file Oriented boxes on a synthetic flight against the simulator's truth: tracks built from
/// the true (clipped) boxes, stabilised by the true homographies, dimensions from the azimuth
/// filter; the heading of the stabilised trajectory against the true direction of travel
/// (mapped into the reference frame) and the oriented box's corners in the original frame
/// against the true vehicle rectangle. The mean angular error is printed.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>

#include "geotrack/sim.hpp"
#include "geotrack/traffic/dimensions.hpp"
#include "geotrack/traffic/oriented_boxes.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("oriented boxes on a synthetic flight: heading and corners against the truth") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const sim::Scene scene = sim::load_scene(test::data_path("songdo-scenes/00003.jpg"),
                                           test::data_path("songdo-scenes/00003.txt"), {.inpaint_downscale = 4});
  sim::FlightOptions o;
  o.seconds = 20, o.frame_w = 960, o.frame_h = 540, o.seed = 5, o.warmup_s = 40;
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  // The frame's scale relative to the scene (reference frame 0) for the gsd and the headings.
  const Homography F0 = plan.frame_from_scene[0];
  TrackTable t;
  std::vector<const sim::TruthRow*> truth;
  for (std::size_t k = 0; k < plan.frames.size(); ++k)
    for (const auto& r : plan.frames[k]) {
      if (!r.in_truth || r.parked) continue;
      const auto s = map_box(plan.ref_from_cur(k), r.clipped);
      if (!s) continue;
      t.push_back({static_cast<FrameIndex>(k), r.id, r.clipped, s.box, r.class_id, 0.9, NAN, NAN, false});
      truth.push_back(&r);
    }
  REQUIRE(t.size() > 2000);
  const Eigen::Matrix2d A = (F0 / F0(2, 2)).topLeftCorner<2, 2>();
  const double zoom = std::sqrt(std::abs(A.determinant()));
  traffic::AzimuthFilterEstimator::Options dims;
  dims.gsd_m_per_px = o.traffic.gsd_m_per_px / zoom;
  dims.visibility.frame_width_px = o.frame_w, dims.visibility.frame_height_px = o.frame_h;
  traffic::estimate_dimensions(t, traffic::AzimuthFilterEstimator(dims));
  const auto ob = traffic::oriented_boxes(t);
  REQUIRE(ob.status == Status::ok);
  double sum = 0, corner_sum = 0, len_sum = 0;
  std::size_t n = 0, within5 = 0, nc = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const sim::TruthRow& r = *truth[i];
    if (r.speed_mps < 3 || !std::isfinite(ob.heading_rad[i])) continue;
    const Vec2 d = A * Vec2(std::cos(r.heading_rad), std::sin(r.heading_rad));  // true direction, reference frame
    const double err = std::abs(std::remainder(ob.heading_rad[i] - std::atan2(d.y(), d.x()), 2 * M_PI));
    sum += err, ++n, within5 += err < 5 * M_PI / 180;
    // Corners in the original frame vs the true rectangle (visible vehicles only, with dimensions).
    if (r.visible_fraction < 1 || !std::isfinite(t.length_px[i])) continue;
    const auto q =
        traffic::to_original_frame(ob.stabilized[i], plan.ref_from_cur(static_cast<std::size_t>(t.frame[i])));
    REQUIRE(q);
    const double lpx = r.length_m / o.traffic.gsd_m_per_px, wpx = r.width_m / o.traffic.gsd_m_per_px;
    const auto tc = sim::vehicle_corners(r.scene_px, r.heading_rad, lpx, wpx);
    const Homography& Fk = plan.frame_from_scene[static_cast<std::size_t>(t.frame[i])];
    double e = 0;  // each corner to the nearest true corner (the two orders of corners differ)
    for (const Vec2& c : q.corners) {
      double best = 1e300;
      for (const Vec2& p : tc) best = std::min(best, (c - apply(Fk, p).point).norm());
      e += best / 4;
    }
    corner_sum += e, len_sum += lpx * zoom, ++nc;
  }
  REQUIRE(n > 1000);
  const double mean_deg = sum / static_cast<double>(n) * 180 / M_PI;
  std::printf(
      "oriented boxes, synthetic flight: mean heading error %.2f deg over %zu moving rows (%.1f %% within 5 deg); "
      "mean corner error %.2f px for vehicles %.1f px long (%zu rows)\n",
      mean_deg, n, 100.0 * static_cast<double>(within5) / static_cast<double>(n), corner_sum / static_cast<double>(nc),
      len_sum / static_cast<double>(nc), nc);
  CHECK(mean_deg < 3.0);
  CHECK(static_cast<double>(within5) >= 0.95 * static_cast<double>(n));
  REQUIRE(nc > 500);
  CHECK(corner_sum / static_cast<double>(nc) < 0.15 * len_sum / static_cast<double>(nc));
}
