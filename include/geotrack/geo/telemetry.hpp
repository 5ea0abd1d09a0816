// SPDX-License-Identifier: MIT
/// @file The `telemetry` georeferencing tier (docs/georeferencing.md): the reference frame's
/// flight-log record (position, height above the ground, focal length, camera yaw and gimbal
/// pitch/roll) and a camera model give a pinhole camera over a flat ground; its ground-plane
/// homography maps reference-frame pixels to local metres, then WGS84 through the local CRS. No
/// yaw: the local axes are the image's and latitude/longitude stay unknown.
#pragma once

#include <GeographicLib/LocalCartesian.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/position_model.hpp"
#include "geotrack/geo/camera.hpp"
#include "geotrack/geo/crs.hpp"
#include "geotrack/geo/planar.hpp"
#include "geotrack/io/flight_log.hpp"

namespace geotrack::geo {

/// The camera of the reference frame. Angles in degrees.
struct CameraPose {
  std::optional<double> lat_deg, lon_deg;  ///< camera (drone) position, WGS84; nullopt = unknown
  double height_m = 0;                     ///< camera height above the (flat) ground (m), > 0
  double focal_px = 0;                     ///< pinhole focal length (px), > 0
  double cx_px = 0, cy_px = 0;             ///< principal point (px): the frame centre (W/2, H/2), no half-pixel shift
  /// Bearing of the image's up direction (-y), clockwise from true north (DJI gimbal yaw);
  /// nullopt = unknown (the local frame is then the image's).
  std::optional<double> yaw_deg;
  double pitch_deg = -90;  ///< gimbal pitch: -90 looks straight down; -80 tilts the view 10 deg toward image up
  double roll_deg = 0;     ///< tilt of the optical axis toward image right (deg), 0 for a levelled gimbal
};

/// Tolerances (1 sd) of the telemetry's inputs, for the error model. Defaults: DJI consumer drones.
struct TelemetryTolerances {
  /// Height above the road (m): barometric relative altitude (+-0.5 m hover accuracy) and the
  /// unknown height of the take-off point above the road. Default 1.0.
  double height_m = 1.0;
  /// Relative focal length (1.5 %): 35 mm equivalents are rounded to the millimetre (24 mm: +-2 %)
  /// and the lens's distortion correction changes the effective focal length. Default 0.015.
  double focal_rel = 0.015;
  double yaw_deg = 2.0;   ///< compass / gimbal yaw (deg). Default 2.
  double tilt_deg = 0.3;  ///< gimbal tilt about either image axis (deg). Default 0.3.
  /// Horizontal GNSS position of the drone (m per axis, without RTK); the logged decimals add their
  /// quantisation (`position_decimals`). Default 1.5.
  double position_m = 1.5;
  /// Decimals of the logged latitude/longitude (DJI SRT: 5 or 6; 0 = unquantised): adds the
  /// uniform rounding error (10^-d deg)^2 / 12 per axis. Default 0.
  int position_decimals = 0;
};

inline void validate(const CameraPose& p) {
  if (!(p.height_m > 0) || !std::isfinite(p.height_m))
    throw make_error({"", 0, "altitude"}, "the camera height above the ground must be > 0 m (rel_alt - ground height)",
                     value_text(p.height_m));
  if (!(p.focal_px > 0) || !std::isfinite(p.focal_px))
    throw make_error({"", 0, "focal"}, "the focal length must be > 0 px", value_text(p.focal_px));
  if (!(p.pitch_deg >= -180 && p.pitch_deg <= 0))
    throw make_error({"", 0, "gimbal pitch"}, "must be in [-180, 0] deg", value_text(p.pitch_deg));
}

/// Camera-to-world rotation (columns: camera x right, y down, z optical axis in east-north-up) of
/// a yaw psi (0 when unknown), tilt delta = pitch + 90 about the camera x axis and roll about its y axis.
[[nodiscard]] inline Eigen::Matrix3d camera_rotation(double yaw_deg, double pitch_deg, double roll_deg) {
  constexpr double deg = 0.017453292519943295;
  const double psi = yaw_deg * deg, d = (pitch_deg + 90) * deg, r = roll_deg * deg;
  Eigen::Matrix3d base;  // nadir: image up = bearing psi
  base.col(0) << std::cos(psi), -std::sin(psi), 0;
  base.col(1) << -std::sin(psi), -std::cos(psi), 0;
  base.col(2) << 0, 0, -1;
  Eigen::Matrix3d rx, ry;
  rx << 1, 0, 0, 0, std::cos(d), -std::sin(d), 0, std::sin(d), std::cos(d);
  ry << std::cos(r), 0, std::sin(r), 0, 1, 0, -std::sin(r), 0, std::cos(r);
  return base * rx * ry;
}

/// Reference px -> ground (east, north) metres from the camera's nadir point: the rays of the
/// pinhole K [R | C] meet the plane h below the camera. w > 0 for ground points, <= 0 for pixels
/// at or above the horizon.
[[nodiscard]] inline Homography ground_from_pixel(const CameraPose& p, double yaw_deg) {
  const Eigen::Matrix3d r = camera_rotation(yaw_deg, p.pitch_deg, p.roll_deg);
  Eigen::Matrix3d kinv;
  kinv << 1 / p.focal_px, 0, -p.cx_px / p.focal_px, 0, 1 / p.focal_px, -p.cy_px / p.focal_px, 0, 0, 1;
  Eigen::Matrix3d m;
  m.row(0) = p.height_m * r.row(0);
  m.row(1) = p.height_m * r.row(1);
  m.row(2) = -r.row(2);
  return m * kinv;
}

/// Affine (east, north) from the point (lat, lon) -> local CRS easting/northing, from three
/// points of GeographicLib's local tangent plane mapped by the CRS (< 1 mm over +-500 m).
[[nodiscard]] inline Homography crs_from_enu(const TransverseMercatorCrs& crs, double lat_deg, double lon_deg) {
  const GeographicLib::LocalCartesian lc(lat_deg, lon_deg, 0);
  auto at = [&](double e, double n) {
    double la = 0, lo = 0, h = 0;
    lc.Reverse(e, n, 0, la, lo, h);
    return crs.forward(la, lo);
  };
  constexpr double d = 100;
  const Vec2 o = at(0, 0), ex = (at(d, 0) - at(-d, 0)) / (2 * d), ny = (at(0, d) - at(0, -d)) / (2 * d);
  Homography h;
  h << ex.x(), ny.x(), o.x(), ex.y(), ny.y(), o.y(), 0, 0, 1;
  return h;
}

/// The telemetry tier: georeferencer, error model and what it could use.
struct TelemetryTier {
  Status status = Status::ok;  ///< ok; degenerate when the frame centre does not see the ground
  PlanarGeoreferencer georeferencer{Homography::Identity(), std::nullopt};
  PositionModel error;
  LocalFrame frame = LocalFrame::image;
  std::string note;         ///< why latitude/longitude are empty, when they are
  double gsd_m_per_px = 0;  ///< ground sampling distance at the frame centre (m/px)
};

/// Builds the tier. With a yaw and a position: the local CRS frame (E, N = CRS of the camera
/// position + the ground offsets rotated and scaled into the grid, latitude/longitude by the
/// CRS inverse); otherwise the image frame (x right, y up, origin at the ground point of the frame
/// centre).
/// @throws Error for an invalid pose (height or focal length <= 0, pitch outside [-180, 0]).
[[nodiscard]] inline TelemetryTier telemetry_tier(const CameraPose& pose, const TransverseMercatorCrs& crs,
                                                  const TelemetryTolerances& tol = {}) {
  validate(pose);
  TelemetryTier t;
  const bool absolute = pose.yaw_deg && pose.lat_deg && pose.lon_deg;
  if (!absolute)
    t.note = !pose.yaw_deg ? "no camera yaw in the flight log or options: local axes are the image's (x right, y up), "
                             "latitude/longitude unknown"
                           : "no latitude/longitude in the flight log: local axes are the image's rotated by the yaw, "
                             "latitude/longitude unknown";
  const double yaw = pose.yaw_deg.value_or(0.0);
  const Vec2 c(pose.cx_px, pose.cy_px);
  // model output: ENU metres from the nadir point (CRS frame), or metres from the frame centre's
  // ground point (image frame: its origin does not move with the tilt)
  const auto model_of = [&](const CameraPose& p, double y) {
    const Homography gp = ground_from_pixel(p, absolute ? y : 0.0);
    if (absolute) return gp;
    const Eigen::Vector3d q = gp * Eigen::Vector3d(c.x(), c.y(), 1.0);
    Homography shift = Homography::Identity();
    shift(0, 2) = -q.x() / q.z(), shift(1, 2) = -q.y() / q.z();
    return Homography(shift * gp);
  };
  const Homography g = ground_from_pixel(pose, absolute ? yaw : 0.0);
  const double w = g(2, 0) * c.x() + g(2, 1) * c.y() + g(2, 2);
  const double w_scale = std::abs(g(2, 0)) * c.x() + std::abs(g(2, 1)) * c.y() + std::abs(g(2, 2));
  if (!(w > 1e-9 * w_scale)) {  // the centre at (cos 90 deg = 6e-17) or above the horizon
    t.status = Status::degenerate;
    t.note = "the frame centre does not see the ground (check the gimbal pitch)";
    return t;
  }
  Homography a = Homography::Identity();
  if (absolute) a = crs_from_enu(crs, *pose.lat_deg, *pose.lon_deg);
  const Homography model = model_of(pose, yaw);
  t.frame = absolute ? LocalFrame::crs : LocalFrame::image;
  t.georeferencer = PlanarGeoreferencer(a * model, absolute ? std::optional<TransverseMercatorCrs>(crs) : std::nullopt);
  t.gsd_m_per_px = std::sqrt(std::abs(PositionModel::jacobian_of(g, c).determinant()));
  // error model: A = the ENU -> CRS linear part (identity in the image frame)
  t.error.h = model;
  t.error.a = a.topLeftCorner<2, 2>();
  auto vary = [&](auto&& set, double sd) {
    if (!(sd > 0)) return;
    CameraPose p = pose, q = pose;
    double yp = yaw, yq = yaw;
    constexpr double eps = 1e-4;  // in units of sd
    set(p, yp, eps * sd), set(q, yq, -eps * sd);
    t.error.dh.push_back((model_of(p, yp) - model_of(q, yq)) / (2 * eps));
  };
  vary([](CameraPose& p, double&, double d) { p.height_m += d; }, tol.height_m);
  vary([](CameraPose& p, double&, double d) { p.focal_px *= 1 + d; }, tol.focal_rel);
  vary([](CameraPose& p, double&, double d) { p.pitch_deg += d; }, tol.tilt_deg);
  vary([](CameraPose& p, double&, double d) { p.roll_deg += d; }, tol.tilt_deg);
  if (absolute) {
    vary([](CameraPose&, double& y, double d) { y += d; }, tol.yaw_deg);
    double s2 = tol.position_m * tol.position_m;
    if (tol.position_decimals > 0) {
      const double q = std::pow(10.0, -tol.position_decimals);  // degrees
      const double lat = *pose.lat_deg * 0.017453292519943295;
      const double m_lat = q * 111132.95, m_lon = q * 111319.49 * std::cos(lat);
      s2 += (m_lat * m_lat + m_lon * m_lon) / 24;  // mean of the two axes' q^2 / 12
    }
    t.error.c0 = t.error.a * t.error.a.transpose() * s2;
  }
  return t;
}

/// Where the telemetry's inputs come from besides the flight log; every field overrides the log.
struct TelemetryOptions {
  /// Camera model name (geo/camera.hpp table); "" = the log's `camera` column, else "mavic3".
  std::string camera;
  std::optional<double> sensor_w_mm, sensor_h_mm;  ///< sensor size (mm), overrides the table and the log
  std::optional<double> focal_mm;                  ///< real focal length (mm), overrides the log
  std::optional<double> focal_35mm;                ///< 35 mm-equivalent focal length (mm), overrides the log
  bool log_focal_is_35mm = true;                   ///< the log's focal_len is a 35 mm equivalent (DJI)
  std::optional<double> video_width_fraction;      ///< overrides the camera's (0, 1]
  std::optional<double> height_m;                  ///< camera height above the ground (m), overrides rel_alt
  /// Height of the ground (the road) above the take-off point (m): height = rel_alt - this. Default 0.
  double ground_height_m = 0;
  std::optional<double> yaw_deg, pitch_deg, roll_deg;  ///< override the log's gb_yaw, gb_pitch, gb_roll
};

/// The telemetry tier's inputs for one frame, with where each came from.
struct TelemetryInputs {
  Status status = Status::ok;  ///< ok; not_available without a record for the frame or without a height
  CameraPose pose;
  CameraModel camera;
  double focal_mm = 0;             ///< real focal length used (mm)
  int position_decimals = 0;       ///< decimals of the logged latitude (for its quantisation), 0 = many
  std::vector<std::string> notes;  ///< what was taken from where, what is missing
};

/// Number of decimals of a logged value as Python prints it (37.38892 -> 5), 0 beyond 7.
[[nodiscard]] inline int logged_decimals(double v) {
  const std::string s = python_repr(v);
  const auto dot = s.find('.');
  if (dot == std::string::npos || s.find('e') != std::string::npos) return 0;
  const int d = static_cast<int>(s.size() - dot - 1);
  return d > 7 ? 0 : d;
}

/// The camera pose of frame `frame` from the flight log and the options (docs/georeferencing.md,
/// "telemetry"). Principal point at the frame centre; focal length in px = f_mm W / (fraction
/// sensor_w); height = rel_alt - ground_height.
/// @throws Error for an unknown camera name or invalid sizes.
[[nodiscard]] inline TelemetryInputs telemetry_inputs(const io::FlightLog& log, FrameIndex frame, double frame_w_px,
                                                      double frame_h_px, const TelemetryOptions& o = {}) {
  TelemetryInputs in;
  const io::FlightLogRecord* rec = nullptr;
  for (const auto& r : log)
    if (r.frame == frame) {
      rec = &r;
      break;
    }
  if (!rec && !log.empty()) in.notes.push_back("the flight log has no record for frame " + std::to_string(frame));
  const std::string cam_name = !o.camera.empty()             ? o.camera
                               : rec && !rec->camera.empty() ? rec->camera
                                                             : std::string("mavic3");
  in.camera = camera_by_name(cam_name);
  in.notes.push_back("camera: " + in.camera.name +
                     (o.camera.empty() && !(rec && !rec->camera.empty()) ? " (default)" : ""));
  if (rec && rec->sensor_w_mm) in.camera.sensor_w_mm = *rec->sensor_w_mm;
  if (rec && rec->sensor_h_mm) in.camera.sensor_h_mm = *rec->sensor_h_mm;
  if (o.sensor_w_mm) in.camera.sensor_w_mm = *o.sensor_w_mm;
  if (o.sensor_h_mm) in.camera.sensor_h_mm = *o.sensor_h_mm;
  if (o.video_width_fraction) in.camera.video_width_fraction = *o.video_width_fraction;
  validate(in.camera);
  // focal length
  if (o.focal_mm) {
    in.focal_mm = *o.focal_mm, in.notes.push_back("focal: given");
  } else if (o.focal_35mm) {
    in.focal_mm = in.camera.real_focal_mm(*o.focal_35mm), in.notes.push_back("focal: given 35 mm equivalent");
  } else if (rec && rec->focal_len && *rec->focal_len > 0) {
    in.focal_mm = o.log_focal_is_35mm ? in.camera.real_focal_mm(*rec->focal_len) : *rec->focal_len;
    in.notes.push_back(o.log_focal_is_35mm ? "focal: flight log (35 mm equivalent)" : "focal: flight log (real)");
  } else {
    in.focal_mm = in.camera.default_focal_mm(), in.notes.push_back("focal: camera table default");
  }
  if (!(in.focal_mm > 0))
    throw make_error({"", 0, "focal"}, "the focal length must be > 0 mm", value_text(in.focal_mm));
  in.pose.focal_px = in.camera.focal_px(in.focal_mm, frame_w_px);
  in.pose.cx_px = frame_w_px / 2, in.pose.cy_px = frame_h_px / 2;
  // height
  if (o.height_m) {
    in.pose.height_m = *o.height_m, in.notes.push_back("height: given");
  } else if (rec && rec->rel_alt) {
    in.pose.height_m = *rec->rel_alt - o.ground_height_m;
    in.notes.push_back("height: flight log rel_alt" + std::string(o.ground_height_m != 0 ? " - ground height" : ""));
  } else {
    in.status = Status::not_available;
    in.notes.push_back("no height: the flight log has no rel_alt for the frame and none was given");
  }
  // position and angles
  if (rec && rec->latitude && rec->longitude) {
    in.pose.lat_deg = rec->latitude, in.pose.lon_deg = rec->longitude;
    in.position_decimals = std::max(logged_decimals(*rec->latitude), logged_decimals(*rec->longitude));
  }
  in.pose.yaw_deg = o.yaw_deg ? o.yaw_deg : rec ? rec->gb_yaw : std::nullopt;
  in.pose.pitch_deg = o.pitch_deg.value_or(rec && rec->gb_pitch ? *rec->gb_pitch : -90.0);
  in.pose.roll_deg = o.roll_deg.value_or(rec && rec->gb_roll ? *rec->gb_roll : 0.0);
  in.notes.push_back(in.pose.yaw_deg ? (o.yaw_deg ? "yaw: given" : "yaw: flight log gb_yaw") : "yaw: unknown");
  in.notes.push_back(o.pitch_deg            ? "pitch: given"
                     : rec && rec->gb_pitch ? "pitch: flight log gb_pitch"
                                            : "pitch: -90 (nadir, default)");
  return in;
}

}  // namespace geotrack::geo
