// SPDX-License-Identifier: MIT
/// @file The camera a synthetic flight was rendered with, as a drone logs it: each frame's
/// homography `frame_from_scene` decomposed into a pinhole camera of a chosen model (geo/camera.hpp)
/// over the scene's flat ground - position, height, yaw and tilt - written as the flight log
/// (`flight_log.csv`, `flight_log.srt`: latitude, longitude, rel_alt, 35 mm-equivalent focal_len,
/// gb_yaw, gb_pitch = -90 as a gimbal reports it, camera, sensor) and as exact truth
/// (`truth/camera.csv`, with the true tilt and the decomposition residual).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "geotrack/geo/camera.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/sim/flight.hpp"

namespace geotrack::sim {

/// One frame's true camera. Ground coordinates: east = gsd x, north = -gsd y from the scene's
/// pixel (0, 0) (the scene's x axis points east, y south: the synthetic affine is axis-aligned).
struct CameraTruth {
  FrameIndex frame = 0;
  double east_m = 0, north_m = 0;   ///< camera centre over the ground (m)
  double height_m = 0;              ///< above the ground (m)
  double yaw_deg = 0;               ///< bearing of the image's up direction, clockwise from north (deg)
  double tilt_deg = 0;              ///< angle between the optical axis and the vertical (deg)
  double tilt_bearing_deg = 0;      ///< bearing toward which the optical axis leans (deg)
  double lat_deg = 0, lon_deg = 0;  ///< camera centre (WGS84, through the flight's affine)
  double residual_px = 0;  ///< max |H p - K [r1 r2 t] p| over the frame corners (px): how far H is from a pinhole
};

/// Decomposes frame_from_scene into K [R | t] for a focal length `focal_px` and the principal
/// point at the frame centre (Zhang's plane decomposition, r1 and r2 orthonormalised by SVD).
[[nodiscard]] inline CameraTruth decompose_camera(const FlightPlan& plan, std::size_t k, double focal_px) {
  const auto& o = plan.options;
  const double gsd = o.traffic.gsd_m_per_px;
  Homography scene_from_ground;  // (east, north, 1) -> scene px
  scene_from_ground << 1 / gsd, 0, 0, 0, -1 / gsd, 0, 0, 0, 1;
  const Homography h = plan.frame_from_scene[k] * scene_from_ground;
  Eigen::Matrix3d kk;
  kk << focal_px, 0, o.frame_w / 2.0, 0, focal_px, o.frame_h / 2.0, 0, 0, 1;
  Eigen::Matrix3d b = kk.inverse() * h;
  double lam = 2.0 / (b.col(0).norm() + b.col(1).norm());
  if (b(2, 2) * lam < 0) lam = -lam;  // the ground is in front of the camera (t_z > 0)
  b *= lam;
  Eigen::Matrix<double, 3, 2> r12 = b.leftCols<2>();
  const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(r12, Eigen::ComputeFullU | Eigen::ComputeFullV);
  r12 = svd.matrixU().leftCols<2>() * svd.matrixV().transpose();
  Eigen::Matrix3d rcw;  // world -> camera
  rcw.col(0) = r12.col(0), rcw.col(1) = r12.col(1), rcw.col(2) = r12.col(0).cross(r12.col(1));
  const Eigen::Vector3d t = b.col(2);
  const Eigen::Vector3d c = -rcw.transpose() * t;
  CameraTruth out;
  out.frame = static_cast<FrameIndex>(k);
  out.east_m = c.x(), out.north_m = c.y(), out.height_m = c.z();
  const Eigen::Matrix3d rwc = rcw.transpose();  // columns: camera x, y, z in (east, north, up)
  const Eigen::Vector3d up_img = -rwc.col(1), axis = rwc.col(2);
  constexpr double deg = 180 / std::numbers::pi;
  out.yaw_deg = std::atan2(up_img.x(), up_img.y()) * deg;
  out.tilt_deg = std::acos(std::clamp(-axis.z(), -1.0, 1.0)) * deg;
  out.tilt_bearing_deg = std::atan2(axis.x(), axis.y()) * deg;
  Eigen::Matrix3d p;
  p.col(0) = rcw.col(0), p.col(1) = rcw.col(1), p.col(2) = t;
  const Eigen::Matrix3d hp = kk * p;
  for (const Vec2& q :
       {Vec2(0, 0), Vec2(o.frame_w - 1.0, 0), Vec2(o.frame_w - 1.0, o.frame_h - 1.0), Vec2(0, o.frame_h - 1.0)}) {
    // the frame corner's ground point through H, re-projected through the pinhole
    const Eigen::Vector3d g = h.inverse() * Eigen::Vector3d(q.x(), q.y(), 1);
    const Eigen::Vector3d r = hp * g;
    out.residual_px = std::max(out.residual_px, (Vec2(r.x() / r.z(), r.y() / r.z()) - q).norm());
  }
  const Vec2 ll = plan.affine.lonlat(Vec2(c.x() / gsd, -c.y() / gsd));
  out.lon_deg = ll.x(), out.lat_deg = ll.y();
  return out;
}

/// The camera of every frame of the plan.
[[nodiscard]] inline std::vector<CameraTruth> camera_truth(const FlightPlan& plan, const geo::CameraModel& cam) {
  const double f_px = cam.focal_px(cam.default_focal_mm(), plan.options.frame_w);
  std::vector<CameraTruth> out;
  out.reserve(plan.frame_count());
  for (std::size_t k = 0; k < plan.frame_count(); ++k) out.push_back(decompose_camera(plan, k, f_px));
  return out;
}

/// The flight log a drone would write: the true position, height and yaw, the camera's
/// 35 mm-equivalent focal length, gb_pitch -90 (what a gimbal reports: the true tilt of the hover
/// is not logged), a synthetic timestamp from 2000-01-01 00:00:00.000 at the frame rate.
[[nodiscard]] inline io::FlightLog synthetic_flight_log(const FlightPlan& plan, const geo::CameraModel& cam,
                                                        const std::vector<CameraTruth>& truth) {
  io::FlightLog log;
  const double f_eq = cam.focal_35mm.empty() ? cam.equivalent_focal_mm(cam.default_focal_mm()) : cam.focal_35mm.front();
  for (const auto& c : truth) {
    io::FlightLogRecord r;
    r.frame = c.frame;
    r.timestamp = io::format_timestamp_ms(946684800000LL +
                                          std::llround(static_cast<double>(c.frame) * 1000.0 / plan.options.fps));
    r.focal_len = f_eq;
    r.latitude = c.lat_deg, r.longitude = c.lon_deg;
    r.rel_alt = c.height_m;
    r.gb_yaw = c.yaw_deg, r.gb_pitch = -90.0, r.gb_roll = 0.0;
    r.camera = cam.name;
    r.sensor_w_mm = cam.sensor_w_mm, r.sensor_h_mm = cam.sensor_h_mm;
    log.push_back(std::move(r));
  }
  return log;
}

/// `truth/camera.csv`: frame,east_m,north_m,height_m,yaw_deg,tilt_deg,tilt_bearing_deg,lat_deg,lon_deg,residual_px.
[[nodiscard]] inline std::string camera_truth_csv(const std::vector<CameraTruth>& truth) {
  std::string s = "frame,east_m,north_m,height_m,yaw_deg,tilt_deg,tilt_bearing_deg,lat_deg,lon_deg,residual_px\n";
  char b[320];
  for (const auto& c : truth) {
    std::snprintf(b, sizeof b, "%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.10f,%.10f,%.4f\n", static_cast<long long>(c.frame),
                  c.east_m, c.north_m, c.height_m, c.yaw_deg, c.tilt_deg, c.tilt_bearing_deg, c.lat_deg, c.lon_deg,
                  c.residual_px);
    s += b;
  }
  return s;
}

/// Writes `flight_log.csv`, `flight_log.srt` and `truth/camera.csv` into the flight folder.
inline void write_camera_log(const FlightPlan& plan, const geo::CameraModel& cam, const std::filesystem::path& dir) {
  const auto truth = camera_truth(plan, cam);
  const io::FlightLog log = synthetic_flight_log(plan, cam, truth);
  std::filesystem::create_directories(dir / "truth");
  io::write_flight_log(dir / "flight_log.csv", log);
  io::write_dji_srt(dir / "flight_log.srt", log, plan.options.fps);
  io::write_file_atomic(dir / "truth" / "camera.csv", camera_truth_csv(truth));
}

}  // namespace geotrack::sim
