// SPDX-License-Identifier: MIT
/// @file Heading and lane relations (traffic/heading.hpp, traffic/lane_relations.hpp) on a
/// synthetic flight against its truth: the simulator knows each vehicle's route and arc length,
/// so the true preceding vehicle, DHW, THW, TTC and the neighbours in the adjacent lanes follow
/// from the plan; geotrack computes them from the dataset columns alone (positions, lengths,
/// Road_Section / Lane_Number).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "geotrack/sim.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/lane_relations.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

/// Inbound arm and lane of each route of the 00003 layout (docs/synthetic.md, "Lanes of scene
/// 00003": left turns from lane 1, straight from lanes 2-3, right turns from the outermost lane).
std::pair<std::string, std::int64_t> inbound_lane(const std::string& route) {
  const std::string arm = route.substr(0, 2);
  if (route.find("left") != std::string::npos) return {arm, 1};
  if (route.find("straight-") != std::string::npos) return {arm, std::stoll(route.substr(route.rfind('-') + 1))};
  return {arm, arm == "EB" ? 4 : arm == "WB" ? 3 : 5};
}

struct Truth {
  traffic::DatasetTable d;
  std::vector<double> s_m, v_mps, h_deg;  // arc length along the route (m), true speed, heading (local CRS), per row
};

Truth truth_dataset(const sim::FlightPlan& plan, const sim::Layout& layout) {
  Truth t;
  t.d.has_road = true;
  const sim::LocalProjection proj;
  const double gsd = plan.options.traffic.gsd_m_per_px;
  for (const auto& f : plan.frames)
    for (const auto& r : f) {
      if (!r.in_truth) continue;
      const Vec2 ll = plan.affine.lonlat(r.scene_px);
      const Vec2 en = proj.forward(ll);
      auto& d = t.d;
      d.vehicle_id.push_back(r.id), d.frame.push_back(r.frame), d.timestamp.emplace_back();
      d.ortho_x.push_back(r.scene_px.x()), d.ortho_y.push_back(r.scene_px.y());
      d.local_x.push_back(en.x()), d.local_y.push_back(en.y()), d.latitude.push_back(ll.y()),
          d.longitude.push_back(ll.x());
      d.length_m.push_back(r.length_m), d.width_m.push_back(r.width_m), d.vehicle_class.push_back(r.class_id);
      d.speed_kmh.push_back(r.speed_mps * 3.6), d.accel_mps2.push_back(r.accel_mps2);
      std::string section;
      std::int64_t lane = traffic::kNoLane;
      if (r.route >= 0) {
        const auto& rt = layout.routes[static_cast<std::size_t>(r.route)];
        if (r.s_px < rt.stop_s_px) std::tie(section, lane) = inbound_lane(rt.path.name());
      }
      d.road_section.push_back(section), d.lane.push_back(lane);
      d.visibility.push_back(sim::visible_4px(r.box, plan.options.frame_w, plan.options.frame_h) ? 1 : 0);
      d.interpolated.push_back(0);
      t.s_m.push_back(r.s_px * gsd), t.v_mps.push_back(r.speed_mps);
      t.h_deg.push_back(-r.heading_rad * 180 / M_PI);  // image axes (y down) -> local CRS (y north)
    }
  return t;
}

}  // namespace

TEST_CASE("lane relations on a synthetic flight agree with the simulator's truth") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const sim::Scene scene = sim::load_scene(test::data_path("songdo-scenes/00003.jpg"),
                                           test::data_path("songdo-scenes/00003.txt"), {.inpaint_downscale = 4});
  sim::FlightOptions o;
  o.seconds = 20, o.frame_w = 960, o.frame_h = 540, o.seed = 3, o.warmup_s = 40;
  const sim::Layout layout = sim::songdo_00003_layout();
  const auto plan = sim::plan_flight(scene, layout, o);
  const Truth t = truth_dataset(plan, layout);
  const auto& d = t.d;
  const auto m = traffic::dataset_motion(d, {.fps = o.fps});
  const auto rel = traffic::lane_relations(d, m);
  REQUIRE(rel.status == Status::ok);

  // The true relations from the simulator's arc lengths (routes of one inbound lane share it).
  std::map<FrameIndex, std::vector<std::size_t>> by_frame;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.lane[i] != traffic::kNoLane) by_frame[d.frame[i]].push_back(i);
  std::size_t with_pre = 0, id_ok = 0, dhw_ok = 0, thw_n = 0, thw_ok = 0, ttc_n = 0, ttc_ok = 0, opening_n = 0,
              opening_ok = 0;
  std::size_t side_n = 0, side_ok = 0;
  double worst_dhw = 0;
  for (const auto& [k, rows] : by_frame)
    for (const std::size_t i : rows) {
      std::size_t pre = d.size();
      TrackId left_pre = 0, left_along = 0, left_fol = 0;
      double best = 1e300, bp = 1e300, ba = 1e300, bf = 1e300;
      const double front = t.s_m[i] + d.length_m[i] / 2, rear = t.s_m[i] - d.length_m[i] / 2;
      for (const std::size_t j : rows) {
        if (j == i || d.road_section[j] != d.road_section[i]) continue;
        const double ds = t.s_m[j] - t.s_m[i];
        if (d.lane[j] == d.lane[i] && ds > 0 && ds < best) best = ds, pre = j;
        if (d.lane[j] == d.lane[i] - 1) {  // lane 1 is next to the centre line: lane - 1 is on the left
          const double jf = t.s_m[j] + d.length_m[j] / 2, jr = t.s_m[j] - d.length_m[j] / 2;
          if (jr >= front) {
            if (jr - front < bp) bp = jr - front, left_pre = d.vehicle_id[j];
          } else if (jf <= rear) {
            if (rear - jf < bf) bf = rear - jf, left_fol = d.vehicle_id[j];
          } else if (std::abs(ds) < ba) {
            ba = std::abs(ds), left_along = d.vehicle_id[j];
          }
        }
      }
      ++side_n;
      side_ok +=
          rel.left_preceding[i] == left_pre && rel.left_alongside[i] == left_along && rel.left_following[i] == left_fol;
      if (pre == d.size()) {
        CHECK(rel.preceding[i] == 0);
        continue;
      }
      ++with_pre;
      id_ok += rel.preceding[i] == d.vehicle_id[pre];
      if (rel.preceding[i] != d.vehicle_id[pre]) continue;
      const double dhw = best - (d.length_m[i] + d.length_m[pre]) / 2;
      worst_dhw = std::max(worst_dhw, std::abs(rel.dhw_m[i] - dhw));
      dhw_ok += std::abs(rel.dhw_m[i] - dhw) < 0.05;
      if (t.v_mps[i] > 3) {
        ++thw_n;
        thw_ok += std::abs(rel.thw_s[i] - dhw / t.v_mps[i]) < 0.05 * dhw / t.v_mps[i];
      }
      const double closing = t.v_mps[i] - t.v_mps[pre];
      if (closing > 1) {
        ++ttc_n;
        ttc_ok += std::abs(rel.ttc_s[i] - dhw / closing) < 0.2 * dhw / closing;
      } else if (closing < -1) {
        ++opening_n;
        opening_ok += std::isnan(rel.ttc_s[i]);
      }
    }
  INFO("rows with a preceding vehicle " << with_pre << ", ids equal " << id_ok << ", worst DHW error " << worst_dhw
                                        << " m; THW " << thw_ok << "/" << thw_n << ", TTC " << ttc_ok << "/" << ttc_n
                                        << ", opening " << opening_ok << "/" << opening_n << ", left neighbours "
                                        << side_ok << "/" << side_n);
  CHECK(with_pre > 1000);
  CHECK(id_ok == with_pre);
  CHECK(dhw_ok == id_ok);
  CHECK(worst_dhw < 0.01);
  CHECK(thw_n > 200);
  CHECK(thw_ok >= 0.95 * static_cast<double>(thw_n));
  CHECK(ttc_ok >= 0.85 * static_cast<double>(ttc_n));
  CHECK(opening_ok >= 0.95 * static_cast<double>(opening_n));
  CHECK(side_ok == side_n);
  // the lanes of one arm share a direction; lane 1 is the leftmost: its left neighbour is none
  for (const auto& L : rel.lanes) {
    CAPTURE(L.section);
    CAPTURE(L.lane);
    if (L.lane == 1) CHECK(L.left == -1);
  }
  // heading of moving rows (turns included) against the simulator's heading: the smoothing window
  // (sigma 14 frames) bends it by a degree or so where a vehicle accelerates into a turn
  std::size_t hd_n = 0, hd_ok = 0, hd_ok5 = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (t.v_mps[i] < 3 || !std::isfinite(m.vx_mps[i])) continue;
    ++hd_n;
    hd_ok += std::abs(std::remainder(m.heading_deg[i] - t.h_deg[i], 360.0)) < 1.0;
    hd_ok5 += std::abs(std::remainder(m.heading_deg[i] - t.h_deg[i], 360.0)) < 5.0;
  }
  CHECK(hd_n > 1000);
  INFO("heading within 1 deg " << hd_ok << ", within 5 deg " << hd_ok5 << " of " << hd_n);
  CHECK(hd_ok >= 0.93 * static_cast<double>(hd_n));
  CHECK(hd_ok5 >= 0.995 * static_cast<double>(hd_n));
}
