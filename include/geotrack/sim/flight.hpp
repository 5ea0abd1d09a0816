// SPDX-License-Identifier: MIT
/// @file A synthetic flight's plan: traffic and drone simulated together into exact per-frame
/// ground truth (world position, heading, speed, acceleration, dimensions, boxes) and the true
/// homographies. Deterministic for a seed; no image work (see render.hpp for the frames).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "geotrack/core/homography.hpp"
#include "geotrack/sim/detector.hpp"
#include "geotrack/sim/drone.hpp"
#include "geotrack/sim/georef.hpp"
#include "geotrack/sim/lanes.hpp"
#include "geotrack/sim/scene.hpp"
#include "geotrack/sim/traffic_sim.hpp"

namespace geotrack::sim {

/// Everything a flight depends on besides the scene. Defaults: 60 s at 29.97 fps, 4K.
struct FlightOptions {
  double seconds = 60;                 ///< duration (s), default 60
  double fps = 30000.0 / 1001.0;       ///< frame rate (frames/s), default 29.97
  int frame_w = 3840, frame_h = 2160;  ///< output frame size (px), default 3840 x 2160
  std::uint32_t seed = 1;              ///< one seed for everything, default 1
  double warmup_s = 45;                ///< traffic simulated before frame 0 (s), default 45
  std::size_t parked = 3;              ///< parked vehicles (at most the layout's spots), default 3
  /// Target number of moving vehicles entering during the flight; 0 = the layout's flows.
  std::size_t vehicles = 0;
  double min_visible_fraction = 0.3;  ///< truth rows need this much of the box inside the frame, default 0.3
  TrafficOptions traffic{};
  /// Vehicles driven by a plan (planted conflicts, sim/encounters.hpp); their times are flight
  /// times (s from frame 0). Default none.
  std::vector<ScriptedDrive> scripted;
  DroneOptions drone{};
  DetectorOptions detector{};
  GeoOptions geo{};
};

inline void validate(const FlightOptions& o) {
  if (!(o.seconds > 0 && o.seconds <= 3600))
    throw make_error({"", 0, "seconds"}, "must be in (0, 3600]", value_text(o.seconds));
  if (!(o.fps > 1 && o.fps <= 240)) throw make_error({"", 0, "fps"}, "must be in (1, 240]", value_text(o.fps));
  if (o.frame_w < 64 || o.frame_h < 64 || o.frame_w > 8192 || o.frame_h > 8192)
    throw make_error({"", 0, "size"}, "frame size must be within 64..8192 px",
                     value_text(o.frame_w) + "x" + value_text(o.frame_h));
  if (!(o.warmup_s >= 0)) throw make_error({"", 0, "warmup_s"}, "must be >= 0", value_text(o.warmup_s));
  validate(o.traffic);
  validate(o.drone);
  validate(o.detector);
}

/// One vehicle in one frame: the exact truth.
struct TruthRow {
  FrameIndex frame = 0;
  TrackId id = 0;  ///< 1-based, in order of first appearance
  int uid = 0;     ///< simulator's vehicle number
  ClassId class_id = 0;
  int sprite = 0;          ///< sprite index within the class pool
  Vec2 scene_px{0, 0};     ///< centre on the background / orthophoto (scene px)
  double heading_rad = 0;  ///< direction of travel on the scene (image axes, rad)
  double speed_mps = 0;    ///< true speed (m/s)
  /// speed on a free road at this position (m/s): the driver's desired speed capped by the curve
  /// speed limit ahead (what the simulator's IDM drives towards); 0 when parked
  double free_speed_mps = 0;
  double accel_mps2 = 0;  ///< true acceleration (m/s^2), applied over the next frame interval
  double length_m = 0, width_m = 0;
  bool parked = false;
  Box box;      ///< axis-aligned box of the 4 projected corners, frame px (unclipped)
  Box clipped;  ///< `box` clipped to the frame
  double visible_fraction = 1;
  bool in_truth = true;  ///< visible_fraction >= min_visible_fraction: in the truth files
  int route = -1;        ///< simulator's route (index into Layout::routes), -1 = parked
  /// The driver's critical gap on a yielding route (s, Route::yield_to); NaN elsewhere.
  double critical_gap_s = std::numeric_limits<double>::quiet_NaN();
  double s_px = 0;  ///< arc length along the route (scene px)
};

/// The plan: homographies and truth per frame, plus the georeferencing of the scene.
struct FlightPlan {
  FlightOptions options;
  double scene_w = 0, scene_h = 0;
  std::vector<Homography> frame_from_scene;  ///< per frame k
  std::vector<DronePose> poses;
  std::vector<std::vector<TruthRow>> frames;  ///< truth rows per frame k
  OrthoAffine affine;
  /// The layout's routes as the simulator drove them (index = TruthRow::route): movement, signal
  /// group, arc length of the stop line and length (scene px).
  struct RouteTruth {
    Movement movement = Movement::straight;
    int signal_group = 0;
    double stop_s_px = 0, length_px = 0;
  };
  std::vector<RouteTruth> routes;
  /// A scripted vehicle as driven: its route's path, size, truth ID (0 = never in the truth) and
  /// its steps, their times flight times (s from frame 0).
  struct ScriptedTruth {
    ScriptedDrive drive;  ///< times in flight time
    Path path;
    int uid = -1;
    TrackId id = 0;
    double length_m = 0, width_m = 0;
    std::vector<ScriptStep> steps;
  };
  std::vector<ScriptedTruth> scripted;
  SignalPlan signals;       ///< the signal plan the simulator ran (its times are simulator times)
  double frame0_sim_s = 0;  ///< simulator time of frame 0 (s): frame k is at frame0_sim_s + k / fps
  std::size_t frame_count() const noexcept { return frame_from_scene.size(); }
  /// ref_from_cur of frame k (reference frame 0): frame_from_scene[0] * inv(frame_from_scene[k]).
  [[nodiscard]] Homography ref_from_cur(std::size_t k) const {
    return normalized(frame_from_scene[0] * frame_from_scene[k].inverse());
  }
  /// ortho_from_ref: the orthophoto is the scene itself.
  [[nodiscard]] Homography ortho_from_ref() const { return normalized(frame_from_scene[0].inverse()); }
};

/// The oriented rectangle of a vehicle on the scene: corners (scene px).
[[nodiscard]] inline std::array<Vec2, 4> vehicle_corners(const Vec2& c, double heading, double length_px,
                                                         double width_px) {
  const Vec2 u(std::cos(heading), std::sin(heading)), v(-u.y(), u.x());
  const double l = length_px / 2, w = width_px / 2;
  return {c + l * u + w * v, c + l * u - w * v, c - l * u - w * v, c - l * u + w * v};
}

/// The frame box of a vehicle: axis-aligned box of its 4 corners mapped by `frame_from_scene`.
[[nodiscard]] inline Box vehicle_box(const Homography& frame_from_scene, const Vec2& c, double heading,
                                     double length_px, double width_px) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Vec2& p : vehicle_corners(c, heading, length_px, width_px)) {
    const auto m = apply(frame_from_scene, p);
    x0 = std::min(x0, m.point.x()), x1 = std::max(x1, m.point.x());
    y0 = std::min(y0, m.point.y()), y1 = std::max(y1, m.point.y());
  }
  return Box::from_xyxy({x0, y0, x1, y1});
}

/// Simulates traffic and drone for the whole flight.
/// @throws Error for invalid options or a scene without car sprites.
[[nodiscard]] inline FlightPlan plan_flight(const Scene& scene, const Layout& layout, const FlightOptions& o) {
  validate(o);
  FlightPlan plan;
  plan.options = o;
  plan.scene_w = scene.background.cols;
  plan.scene_h = scene.background.rows;
  const auto n = static_cast<std::size_t>(std::floor(o.seconds * o.fps + 1e-9));
  plan.poses = drone_walk(o.drone, n, o.fps, o.seed * 7919u + 1u);
  for (const auto& p : plan.poses)
    plan.frame_from_scene.push_back(
        frame_from_scene(p, plan.scene_w, plan.scene_h, o.frame_w, o.frame_h, o.drone.view_zoom));
  plan.affine = synthetic_affine(o.geo, plan.scene_w, plan.scene_h, o.traffic.gsd_m_per_px);

  SpriteSizes sizes;
  for (int c = 0; c < kNumClasses; ++c)
    for (const auto& s : scene.sprites[static_cast<std::size_t>(c)])
      sizes[static_cast<std::size_t>(c)].push_back({s.length_px, s.width_px});
  TrafficOptions to = o.traffic;
  if (o.vehicles > 0) {
    double total = 0;
    for (const auto& r : layout.routes) total += r.flow_veh_per_h;
    to.flow_scale = static_cast<double>(o.vehicles) / (total / 3600.0 * o.seconds);
  }
  for (const auto& r : layout.routes) plan.routes.push_back({r.movement, r.signal_group, r.stop_s_px, r.path.length()});
  TrafficSim sim(layout, sizes, to, o.seed * 104729u + 3u, o.parked);
  {
    Rng r(o.seed * 31u + 5u);
    sim.set_signal_offset(r.uniform(0, 60));
  }
  const double dt = 1.0 / o.fps;
  const auto warm = static_cast<std::size_t>(std::round(o.warmup_s * o.fps));
  {
    double t0 = 0;  // the simulator time of frame 0, summed as the simulator sums it
    for (std::size_t i = 0; i < warm; ++i) t0 += dt;
    for (ScriptedDrive d : o.scripted) {
      d.pass_time_s += t0, d.brake_time_s += t0;
      sim.script(d);
    }
  }
  for (std::size_t i = 0; i < warm; ++i) sim.step(dt);
  plan.signals = sim.signals();
  plan.frame0_sim_s = sim.time();

  std::map<int, TrackId> ids;
  const double gsd = o.traffic.gsd_m_per_px;
  plan.frames.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0) sim.step(dt);
    for (const auto& v : sim.vehicles()) {
      TruthRow r;
      r.frame = static_cast<FrameIndex>(k);
      r.uid = v.uid;
      r.class_id = v.class_id;
      r.sprite = v.sprite;
      r.scene_px = v.pos;
      r.heading_rad = v.heading;
      r.length_m = v.length_m;
      r.width_m = v.width_m;
      r.parked = v.route < 0;
      r.route = v.route;
      r.s_px = v.s_px;
      r.critical_gap_s = v.critical_gap_s;
      r.box = vehicle_box(plan.frame_from_scene[k], v.pos, v.heading, v.length_m / gsd, v.width_m / gsd);
      r.clipped = r.box.clipped(o.frame_w, o.frame_h);
      r.visible_fraction = r.box.area() > 0 ? r.clipped.area() / r.box.area() : 0;
      if (r.visible_fraction <= 0) continue;
      r.in_truth = r.visible_fraction >= o.min_visible_fraction;
      r.speed_mps = v.v;
      r.free_speed_mps = sim.free_speed(v);
      // the acceleration of the step that led to this frame: v_k = v_{k-1} + a dt
      r.accel_mps2 = v.route < 0 ? 0 : v.a;
      plan.frames[k].push_back(r);
    }
  }
  // 1-based IDs in order of first appearance (ties: simulator order)
  for (auto& f : plan.frames)
    for (auto& r : f) {
      if (!r.in_truth) continue;
      auto it = ids.find(r.uid);
      if (it == ids.end()) it = ids.emplace(r.uid, static_cast<TrackId>(ids.size() + 1)).first;
      r.id = it->second;
    }
  for (std::size_t k = 0; k < sim.scripts(); ++k) {
    FlightPlan::ScriptedTruth t;
    t.drive = o.scripted[k];
    t.path = layout.routes[static_cast<std::size_t>(t.drive.route)].path;
    const ScriptedRun& run = sim.scripted_run(k);
    t.uid = run.uid;
    if (const auto it = ids.find(t.uid); it != ids.end()) t.id = it->second;
    t.length_m = run.length_m, t.width_m = run.width_m;
    t.steps = run.steps;
    for (auto& st : t.steps) st.t_s -= plan.frame0_sim_s;
    plan.scripted.push_back(std::move(t));
  }
  return plan;
}

/// The true objects of frame k for the simulated detector.
[[nodiscard]] inline std::vector<TrueObject> true_objects(const FlightPlan& plan, std::size_t k) {
  std::vector<TrueObject> out;
  for (const auto& r : plan.frames[k])
    if (r.in_truth) out.push_back({r.clipped, r.class_id, r.visible_fraction, r.id});
  return out;
}

}  // namespace geotrack::sim
