// SPDX-License-Identifier: MIT
/// @file Writes a synthetic flight folder: `video.mp4`, `detections/video_<k+1>.txt` (YOLO labels per
/// frame, the Ultralytics naming `<stem>_<frame + 1>.txt`),
/// `truth/` (`tracks_mot.txt`, `vid_transf.txt`, `trajectories.csv`, `states.csv`, `journeys.csv`,
/// `signals.csv`, `queues.csv`) and the
/// georeferencing inputs (`geo_transf.txt`, `ortho_affine.txt`, `orthophoto.png`).
/// Formats: geo-trax's and docs/synthetic.md. All text files are written atomically.
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <future>
#include <limits>
#include <map>
#include <string>

#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/sim/render.hpp"

namespace geotrack::sim {

/// The dataset CSV header of the truth (no Timestamp, Road_Section, Lane_Number, Is_Interpolated).
inline constexpr const char* kTruthCsvHeader =
    "Vehicle_ID,Frame_Number,Ortho_X,Ortho_Y,Local_X,Local_Y,Latitude,Longitude,Vehicle_Length,Vehicle_Width,"
    "Vehicle_Class,Vehicle_Speed,Vehicle_Acceleration,Visibility";

/// geo-trax visibility rule on an unclipped frame box.
[[nodiscard]] inline bool visible_4px(const Box& b, double w, double h) {
  return b.cx - b.w / 2 > 4 && b.cx + b.w / 2 < w - 4 - 1 && b.cy - b.h / 2 > 4 && b.cy + b.h / 2 < h - 4 - 1;
}

namespace detail {
inline std::string num(double x, int d) { return python_repr(round_half_even(x, d)); }
}  // namespace detail

/// The true dataset CSV (frame-major rows, the decimals of the reference), to a string.
[[nodiscard]] inline std::string truth_csv(const FlightPlan& plan) {
  using detail::num;
  const LocalProjection proj;
  std::string s = std::string(kTruthCsvHeader) + "\n";
  for (const auto& f : plan.frames)
    for (const auto& r : f) {
      if (!r.in_truth) continue;
      const Vec2 ll = plan.affine.lonlat(r.scene_px);
      const Vec2 en = proj.forward(ll);
      s += std::to_string(r.id) + "," + std::to_string(r.frame) + "," + num(r.scene_px.x(), 1) + "," +
           num(r.scene_px.y(), 1) + "," + num(en.x(), 2) + "," + num(en.y(), 2) + "," + num(ll.y(), 7) + "," +
           num(ll.x(), 7) + "," + num(r.length_m, 2) + "," + num(r.width_m, 2) + "," + std::to_string(r.class_id) +
           "," + num(r.speed_mps * 3.6, 1) + "," + num(r.accel_mps2, 2) + "," +
           (visible_4px(r.box, plan.options.frame_w, plan.options.frame_h) ? "1" : "0") + "\n";
    }
  return s;
}

/// Full-precision truth per (frame, vehicle): `frame,id,class,x_px,y_px,heading_deg,speed_mps,
/// accel_mps2,length_m,width_m,box_cx,box_cy,box_w,box_h,visible_fraction,parked,free_speed_mps`.
[[nodiscard]] inline std::string truth_states(const FlightPlan& plan) {
  std::string s =
      "frame,id,class,x_px,y_px,heading_deg,speed_mps,accel_mps2,length_m,width_m,box_cx,box_cy,box_w,box_h,visible_"
      "fraction,parked,free_speed_mps\n";
  char buf[512];
  for (const auto& f : plan.frames)
    for (const auto& r : f) {
      if (!r.in_truth) continue;
      std::snprintf(buf, sizeof buf, "%lld,%lld,%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%.6f\n",
                    static_cast<long long>(r.frame), static_cast<long long>(r.id), r.class_id, r.scene_px.x(),
                    r.scene_px.y(), r.heading_rad * 180 / M_PI, r.speed_mps, r.accel_mps2, r.length_m, r.width_m,
                    r.box.cx, r.box.cy, r.box.w, r.box.h, r.visible_fraction, r.parked ? 1 : 0, r.free_speed_mps);
      s += buf;
    }
  return s;
}

/// One vehicle's journey as the simulator drove it: its route, and the sub-frame frame at which its
/// centre passed its route's stop line (linear between the two frames whose arc lengths straddle
/// it; none when that did not happen inside the frames in view).
struct TruthJourney {
  TrackId id = 0;
  int uid = 0, route = -1;
  ClassId class_id = 0;
  double stop_line_frame = std::numeric_limits<double>::quiet_NaN();
  FrameIndex first_frame = 0, last_frame = 0;
};

/// Every moving truth vehicle's journey (parked vehicles left out), ordered by ID.
[[nodiscard]] inline std::vector<TruthJourney> truth_journeys(const FlightPlan& plan) {
  std::map<TrackId, TruthJourney> by_id;
  std::map<TrackId, std::pair<FrameIndex, double>> last;  // previous in-truth frame and arc length
  for (const auto& frame : plan.frames)
    for (const auto& r : frame) {
      if (!r.in_truth || r.route < 0) continue;
      auto [it, fresh] = by_id.try_emplace(r.id);
      TruthJourney& j = it->second;
      if (fresh) j.id = r.id, j.uid = r.uid, j.route = r.route, j.class_id = r.class_id, j.first_frame = r.frame;
      j.last_frame = r.frame;
      const double stop = plan.routes[static_cast<std::size_t>(r.route)].stop_s_px;
      if (auto p = last.find(r.id); p != last.end() && r.frame == p->second.first + 1 && p->second.second < stop &&
                                    r.s_px >= stop && std::isnan(j.stop_line_frame))
        j.stop_line_frame =
            static_cast<double>(p->second.first) + (stop - p->second.second) / (r.s_px - p->second.second);
      last[r.id] = {r.frame, r.s_px};
    }
  std::vector<TruthJourney> out;
  for (auto& [id, j] : by_id) out.push_back(j);
  return out;
}

/// `truth/journeys.csv`: `Vehicle_ID,Route,Movement,Signal_Group,Class,Stop_Line_Frame,First_Frame,
/// Last_Frame` (Route: the layout's route index, 0-based; Stop_Line_Frame empty when not seen).
[[nodiscard]] inline std::string truth_journeys_csv(const FlightPlan& plan) {
  std::string s = "Vehicle_ID,Route,Movement,Signal_Group,Class,Stop_Line_Frame,First_Frame,Last_Frame\n";
  char buf[64];
  for (const TruthJourney& j : truth_journeys(plan)) {
    const auto& r = plan.routes[static_cast<std::size_t>(j.route)];
    s += std::to_string(j.id) + ',' + std::to_string(j.route) + ',' + to_string(r.movement) + ',' +
         std::to_string(r.signal_group) + ',' + std::to_string(j.class_id) + ',';
    if (!std::isnan(j.stop_line_frame)) std::snprintf(buf, sizeof buf, "%.4f", j.stop_line_frame), s += buf;
    s += ',' + std::to_string(j.first_frame) + ',' + std::to_string(j.last_frame) + '\n';
  }
  return s;
}

/// One green of one signal group in flight time (s from frame 0, frame k at k / fps), clipped to
/// neither end: a green that began before frame 0 keeps its true start.
struct TruthGreen {
  int group = 0;
  double start_s = 0, end_s = 0;
};

/// Every green of every signal group that overlaps the flight, ordered by start. The simulator
/// reads the signal at the start of each step, so vehicles answer a change within one frame.
[[nodiscard]] inline std::vector<TruthGreen> truth_greens(const FlightPlan& plan) {
  std::vector<TruthGreen> out;
  const double t0 = plan.frame0_sim_s, t1 = t0 + static_cast<double>(plan.frame_count()) / plan.options.fps;
  for (int g = 0; g < plan.signals.groups; ++g)
    for (const auto& [a, b] : plan.signals.greens(g, t0, t1)) out.push_back({g, a - t0, b - t0});
  std::sort(out.begin(), out.end(), [](const TruthGreen& x, const TruthGreen& y) { return x.start_s < y.start_s; });
  return out;
}

/// The queue of one signal group's approach in one frame: the vehicles in view on its routes whose
/// centre has not passed their stop line and that stand (exact speed below `stop_kmh` until it
/// exceeds `go_kmh`, the measures' default hysteresis), and the back of the queue: the largest
/// distance (m, along the route) from the stop line to a queued vehicle's rear, 0 without one.
struct TruthQueue {
  FrameIndex frame = 0;
  int group = 0;
  std::size_t vehicles = 0;
  double back_m = 0;
};

/// The queue of every signalised approach in every frame, frame-major, groups ascending.
[[nodiscard]] inline std::vector<TruthQueue> truth_queues(const FlightPlan& plan, double stop_kmh = 5,
                                                          double go_kmh = 10) {
  std::vector<TruthQueue> out;
  std::map<int, bool> standing;  // uid -> hysteresis state
  const double gsd = plan.options.traffic.gsd_m_per_px;
  for (std::size_t k = 0; k < plan.frames.size(); ++k) {
    const std::size_t base = out.size();
    for (int g = 0; g < plan.signals.groups; ++g) out.push_back({static_cast<FrameIndex>(k), g, 0, 0.0});
    for (const auto& r : plan.frames[k]) {
      if (!r.in_truth || r.route < 0) continue;
      const double kmh = r.speed_mps * 3.6;
      auto [it, fresh] = standing.try_emplace(r.uid, kmh < stop_kmh);
      if (!fresh) it->second = it->second ? kmh <= go_kmh : kmh < stop_kmh;
      const auto& rt = plan.routes[static_cast<std::size_t>(r.route)];
      if (!it->second || rt.signal_group < 0 || r.s_px >= rt.stop_s_px) continue;
      TruthQueue& q = out[base + static_cast<std::size_t>(rt.signal_group)];
      ++q.vehicles;
      q.back_m = std::max(q.back_m, (rt.stop_s_px - r.s_px) * gsd + r.length_m / 2);
    }
  }
  return out;
}

/// A vehicle's delay between flight times t0 and t1 (s): the integral of 1 - v / v_free over its
/// frames in [t0, t1), each frame standing for 1 / fps, i.e. the time it took less the time it
/// would have taken at its free-road speed (TruthRow::free_speed_mps) over the same path: HCM's
/// control delay when t0, t1 bracket the intersection. NaN when it has no frame there.
[[nodiscard]] inline double truth_delay_s(const FlightPlan& plan, TrackId id, double t0, double t1) {
  const double dt = 1.0 / plan.options.fps;
  double delay = 0;
  bool seen = false;
  const auto k0 = static_cast<std::size_t>(std::max(0.0, std::ceil(t0 * plan.options.fps - 1e-9)));
  for (std::size_t k = k0; k < plan.frames.size() && static_cast<double>(k) * dt < t1; ++k)
    for (const auto& r : plan.frames[k])
      if (r.id == id && r.in_truth && r.free_speed_mps > 0) {
        delay += (1 - r.speed_mps / r.free_speed_mps) * dt, seen = true;
        break;
      }
  return seen ? delay : std::numeric_limits<double>::quiet_NaN();
}

/// `truth/signals.csv`: `Group,Green_Start_s,Green_End_s` (flight time, s from frame 0).
[[nodiscard]] inline std::string truth_greens_csv(const FlightPlan& plan) {
  std::string s = "Group,Green_Start_s,Green_End_s\n";
  char buf[96];
  for (const TruthGreen& g : truth_greens(plan)) {
    std::snprintf(buf, sizeof buf, "%d,%.4f,%.4f\n", g.group, g.start_s, g.end_s);
    s += buf;
  }
  return s;
}

/// `truth/queues.csv`: `Frame,Group,Vehicles,Back_Of_Queue_m` (every frame and signal group).
[[nodiscard]] inline std::string truth_queues_csv(const FlightPlan& plan) {
  std::string s = "Frame,Group,Vehicles,Back_Of_Queue_m\n";
  char buf[96];
  for (const TruthQueue& q : truth_queues(plan)) {
    std::snprintf(buf, sizeof buf, "%lld,%d,%zu,%.3f\n", static_cast<long long>(q.frame), q.group, q.vehicles,
                  q.back_m);
    s += buf;
  }
  return s;
}

/// MOTChallenge ground truth: `frame(1-based),id,left,top,w,h,1,class,visible_fraction`, boxes
/// clipped to the frame, px with 3 decimals.
[[nodiscard]] inline std::string truth_mot(const FlightPlan& plan) {
  std::string s;
  char buf[256];
  for (const auto& f : plan.frames)
    for (const auto& r : f) {
      if (!r.in_truth) continue;
      const BoxTlwh b = r.clipped.tlwh();
      std::snprintf(buf, sizeof buf, "%lld,%lld,%.3f,%.3f,%.3f,%.3f,1,%d,%.4f\n", static_cast<long long>(r.frame + 1),
                    static_cast<long long>(r.id), b.x, b.y, b.w, b.h, r.class_id, r.visible_fraction);
      s += buf;
    }
  return s;
}

/// What to write besides the truth.
struct OutputOptions {
  bool video = true;       ///< write video.mp4, default on
  bool detections = true;  ///< write detections/, default on
  bool orthophoto = true;  ///< write orthophoto.png (the background), default on
  std::string fourcc =
      "mp4v";  ///< video codec (FourCC), default mp4v (5x faster to encode than avc1 at 4K); falls back to mp4v
  PhotometricOptions photometric{};  ///< off by default
};

/// What was written.
struct OutputReport {
  Status status = Status::ok;
  std::size_t frames = 0, vehicles = 0, truth_rows = 0, detections = 0;
  std::string fourcc;  ///< the codec actually used ("" without video)
};

/// Writes the flight folder. `progress(k, n)` is called after each frame.
/// @throws Error when the folder or a file cannot be written or no codec is available.
[[nodiscard]] inline OutputReport write_flight(const Scene& scene, const FlightPlan& plan,
                                               const std::filesystem::path& dir, const OutputOptions& oo = {},
                                               const std::function<void(std::size_t, std::size_t)>& progress = {}) {
  namespace fs = std::filesystem;
  OutputReport rep;
  fs::create_directories(dir / "truth");
  if (oo.detections) fs::create_directories(dir / "detections");
  const auto& o = plan.options;
  // georeferencing inputs and truth
  io::write_geo_transf(dir / "geo_transf.txt", plan.ortho_from_ref());
  {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%.12f %.12f %.15e %.15e %.1f %.1f\n", plan.affine.lng0, plan.affine.lat0,
                  plan.affine.dlng, plan.affine.dlat, plan.affine.skew_x, plan.affine.skew_y);
    io::write_file_atomic(dir / "ortho_affine.txt", buf);
  }
  if (oo.orthophoto) {
    const fs::path tmp = dir / "orthophoto.tmp.png";
    if (!cv::imwrite(tmp.string(), scene.background)) throw make_error({tmp.string()}, "cannot write the orthophoto");
    fs::rename(tmp, dir / "orthophoto.png");
  }
  io::FrameHomographies hs;
  for (std::size_t k = 1; k < plan.frame_count(); ++k) hs.emplace(static_cast<FrameIndex>(k), plan.ref_from_cur(k));
  io::write_vid_transf(dir / "truth" / "vid_transf.txt", hs);
  io::write_file_atomic(dir / "truth" / "tracks_mot.txt", truth_mot(plan));
  io::write_file_atomic(dir / "truth" / "trajectories.csv", truth_csv(plan));
  io::write_file_atomic(dir / "truth" / "states.csv", truth_states(plan));
  io::write_file_atomic(dir / "truth" / "journeys.csv", truth_journeys_csv(plan));
  io::write_file_atomic(dir / "truth" / "signals.csv", truth_greens_csv(plan));
  io::write_file_atomic(dir / "truth" / "queues.csv", truth_queues_csv(plan));
  TrackId max_id = 0;
  for (const auto& f : plan.frames)
    for (const auto& r : f)
      if (r.in_truth) ++rep.truth_rows, max_id = std::max(max_id, r.id);
  rep.vehicles = static_cast<std::size_t>(max_id);

  // detections (own seeded stream, frame order)
  if (oo.detections) {
    SimulatedDetector det(o.detector, o.seed * 2246822519u + 7u, o.frame_w, o.frame_h, o.fps);
    for (std::size_t k = 0; k < plan.frame_count(); ++k) {
      const Detections d = det.detect(true_objects(plan, k));
      rep.detections += d.size();
      io::write_yolo_labels(dir / "detections" / ("video_" + std::to_string(k + 1) + ".txt"), d, o.frame_w, o.frame_h,
                            true);
    }
  }
  rep.frames = plan.frame_count();
  if (!oo.video) return rep;

  // video: render frame k+1 while frame k is encoded
  const fs::path tmp = dir / "video.tmp.mp4";
  cv::VideoWriter vw;
  for (const std::string& cc : {oo.fourcc, std::string("mp4v")}) {
    if (cc.size() != 4) continue;
    if (vw.open(tmp.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(cc[0], cc[1], cc[2], cc[3]), o.fps,
                cv::Size(o.frame_w, o.frame_h))) {
      rep.fourcc = cc;
      break;
    }
  }
  if (!vw.isOpened()) throw make_error({tmp.string()}, "cannot open a video writer (codecs avc1, mp4v)");
  Renderer ren(scene, plan, oo.photometric);
  std::future<void> pending;
  for (std::size_t k = 0; k < plan.frame_count(); ++k) {
    cv::Mat frame = ren.render(k);
    if (pending.valid()) pending.get();
    pending = std::async(std::launch::async, [&vw, f = std::move(frame)] { vw.write(f); });
    if (progress) progress(k + 1, plan.frame_count());
  }
  if (pending.valid()) pending.get();
  vw.release();
  fs::rename(tmp, dir / "video.mp4");
  return rep;
}

}  // namespace geotrack::sim
