// SPDX-License-Identifier: MIT
/// @file Synthetic flights for the lane derivation's tests and benchmark: a flight's exact truth
/// (sim::plan_flight, no image work) over a layout as a dataset table, with lane changes, each
/// driver's own lateral position in the lane and per-row position noise; the agreement of two
/// labellings after one-to-one relabelling.
#pragma once

#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>
#include <utility>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/row_order.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/sim/detector.hpp"
#include "geotrack/sim/flight.hpp"
#include "geotrack/sim/layout_file.hpp"

namespace geotrack::test {

/// A scene of the layout's size with sprite sizes only (plan_flight does no image work).
inline sim::Scene blank_scene(const sim::LayoutSpec& spec) {
  sim::Scene s;
  s.background = cv::Mat(static_cast<int>(spec.height_px), static_cast<int>(spec.width_px), CV_8UC3);
  const std::array<std::pair<double, double>, 4> sizes{{{90, 38}, {240, 52}, {170, 48}, {40, 16}}};
  for (std::size_t c = 0; c < 4; ++c) {
    sim::Sprite sp;
    sp.class_id = static_cast<ClassId>(c);
    sp.length_px = sizes[c].first, sp.width_px = sizes[c].second;
    s.sprites[c].push_back(sp);
    sp.length_px *= 1.1, sp.width_px *= 1.05;
    s.sprites[c].push_back(sp);
  }
  return s;
}

/// The layout of one of the three shared scenes: 00003 built in, 00972 and 03936 from
/// examples/data/layouts/ under `source_dir`.
inline sim::LayoutSpec scene_spec(const std::string& name, const std::filesystem::path& source_dir) {
  if (name == "00003") return sim::songdo_00003_spec();
  return sim::read_layout(source_dir / "examples/data/layouts" / (name + ".layout"));
}

struct Flight {
  sim::LayoutSpec spec;
  sim::FlightPlan plan;
  DatasetTable data;
};

/// A flight plan's truth rows as a dataset, each driver with its own lateral position in the lane
/// (sd `wander_m`) and per-row position noise (sd `noise_m`); Local = scene px x gsd (y up).
inline DatasetTable noisy_dataset(const sim::FlightPlan& plan, std::uint32_t seed, double wander_m, double noise_m) {
  const double gsd = plan.options.traffic.gsd_m_per_px;
  Rng rng(seed * 17u + 3u);
  std::map<int, double> offset;
  DatasetTable d;
  for (const auto& frame : plan.frames)
    for (const auto& r : frame) {
      if (!r.in_truth) continue;
      if (!offset.count(r.uid)) offset[r.uid] = rng.normal(0, wander_m);
      const Vec2 n(-std::sin(r.heading_rad), std::cos(r.heading_rad));
      const Vec2 p =
          r.scene_px + (offset[r.uid] / gsd) * n + Vec2(rng.normal(0, noise_m), rng.normal(0, noise_m)) / gsd;
      d.vehicle_id.push_back(r.id), d.frame.push_back(r.frame);
      d.ortho_x.push_back(p.x()), d.ortho_y.push_back(p.y());
      d.local_x.push_back(p.x() * gsd), d.local_y.push_back(-p.y() * gsd);
      d.speed_kmh.push_back(r.speed_mps * 3.6), d.length_m.push_back(r.length_m);
      d.latitude.push_back(std::numeric_limits<double>::quiet_NaN());
      d.longitude.push_back(std::numeric_limits<double>::quiet_NaN());
      d.width_m.push_back(r.width_m), d.vehicle_class.push_back(r.class_id), d.accel_mps2.push_back(r.accel_mps2);
      d.visibility.push_back(1);
    }
  return d;
}

/// A flight plan's truth as the simulated detector sees it (sim::SimulatedDetector's defaults: the
/// paper's 2.2 px mean centre error at 4K, correlated over 1 s per vehicle, 1 % of the boxes
/// missed; no false positives and no class confusion, which the tracker and the class vote take
/// out before a dataset exists), each detected box centre mapped back to the scene, the truth's IDs
/// (no identity switches); speed and acceleration from those positions as the dataset stage
/// computes them (the paper's Gaussian, sigma 14 frames).
inline DatasetTable detector_dataset(const sim::FlightPlan& plan, std::uint32_t seed) {
  const double gsd = plan.options.traffic.gsd_m_per_px;
  sim::DetectorOptions o;
  o.false_positives_per_frame = 0, o.class_confusion_prob = 0;
  sim::SimulatedDetector det(o, seed * 31u + 7u, plan.options.frame_w, plan.options.frame_h, plan.options.fps);
  DatasetTable d;
  for (std::size_t k = 0; k < plan.frame_count(); ++k) {
    const Homography scene_from_frame = plan.frame_from_scene[k].inverse();
    for (const auto& r : plan.frames[k]) {
      if (!r.in_truth) continue;
      const auto boxes = det.detect({{r.clipped, r.class_id, r.visible_fraction, r.id}});  // one: its own box
      if (boxes.size() != 1) continue;                                                     // missed
      const auto px = apply(scene_from_frame, Vec2(boxes[0].box.cx, boxes[0].box.cy));
      if (!px) continue;
      const Vec2 p = px.point;
      d.vehicle_id.push_back(r.id), d.frame.push_back(r.frame);
      d.ortho_x.push_back(p.x()), d.ortho_y.push_back(p.y());
      d.local_x.push_back(p.x() * gsd), d.local_y.push_back(-p.y() * gsd);
      d.speed_kmh.push_back(std::numeric_limits<double>::quiet_NaN()), d.length_m.push_back(r.length_m);
      d.latitude.push_back(std::numeric_limits<double>::quiet_NaN());
      d.longitude.push_back(std::numeric_limits<double>::quiet_NaN());
      d.width_m.push_back(r.width_m), d.vehicle_class.push_back(r.class_id);
      d.accel_mps2.push_back(std::numeric_limits<double>::quiet_NaN());
      d.visibility.push_back(1);
    }
  }
  const auto order = traffic::detail::id_frame_order(d.vehicle_id, d.frame);
  const traffic::smoothing::Gaussian g;
  const traffic::KinematicsOptions ko{.fps = plan.options.fps};
  std::vector<FrameIndex> fr;
  std::vector<double> xs, ys;
  traffic::TrackKinematics kin;
  for (std::size_t s = 0; s < order.size();) {
    std::size_t e = s;
    while (e < order.size() && d.vehicle_id[order[e]] == d.vehicle_id[order[s]]) ++e;
    fr.clear(), xs.clear(), ys.clear();
    for (std::size_t k = s; k < e; ++k)
      fr.push_back(d.frame[order[k]]), xs.push_back(d.local_x[order[k]]), ys.push_back(d.local_y[order[k]]);
    kin = traffic::track_kinematics(fr, xs, ys, g, ko);
    for (std::size_t k = s; k < e; ++k)
      d.speed_kmh[order[k]] = kin.speed_mps[k - s] * 3.6, d.accel_mps2[order[k]] = kin.accel_mps2[k - s];
    s = e;
  }
  return d;
}

/// The flight options of the measures' flights: frames at 10 /s, 4K, the whole scene in view.
inline sim::FlightOptions flight_options(double seconds, std::size_t vehicles, std::uint32_t seed) {
  sim::FlightOptions fo;
  fo.seconds = seconds, fo.fps = 10, fo.frame_w = 3840, fo.frame_h = 2160, fo.vehicles = vehicles;
  fo.warmup_s = 30, fo.seed = seed, fo.drone.view_zoom = 1.0, fo.parked = 3;
  return fo;
}

/// A flight's truth as a dataset with a share of lane changes, each driver's own lateral position
/// in the lane (sd `wander_m`) and per-row position noise (sd `noise_m`), the whole scene in view;
/// each signal group green for `green_s`.
inline Flight fly(sim::LayoutSpec spec, double seconds, std::size_t vehicles, std::uint32_t seed,
                  double lane_changes = 0.25, double wander_m = 0.25, double noise_m = 0.08, double green_s = 11) {
  Flight f;
  f.spec = std::move(spec);
  sim::FlightOptions fo = flight_options(seconds, vehicles, seed);
  fo.traffic.lane_change_share = lane_changes;
  fo.traffic.green_s = green_s;
  f.plan = sim::plan_flight(blank_scene(f.spec), sim::build_layout(f.spec), fo);
  f.data = noisy_dataset(f.plan, seed, wander_m, noise_m);
  return f;
}

/// Rows on which a derived labelling agrees with a true one after the best one-to-one relabelling,
/// taken greedily by row count: `pairs` counts rows per (true label, derived label).
inline std::size_t one_to_one_agreement(const std::map<std::pair<std::string, std::string>, std::size_t>& pairs) {
  std::vector<std::tuple<std::size_t, std::string, std::string>> order;
  for (const auto& [k, n] : pairs) order.push_back({n, k.first, k.second});
  std::sort(order.rbegin(), order.rend());
  std::set<std::string> used_t, used_d;
  std::size_t agree = 0;
  for (const auto& [n, t, d] : order)
    if (!used_t.count(t) && !used_d.count(d)) used_t.insert(t), used_d.insert(d), agree += n;
  return agree;
}

}  // namespace geotrack::test
