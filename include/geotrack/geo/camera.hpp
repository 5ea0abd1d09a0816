// SPDX-License-Identifier: MIT
/// @file Drone camera models for the telemetry georeferencing tier (docs/georeferencing.md,
/// "telemetry"): sensor size, native resolution and 35 mm-equivalent focal lengths of common DJI
/// cameras (a small built-in table, every value overridable), the real focal length of a logged
/// 35 mm-equivalent one, and the pinhole focal length in pixels of a video frame.
#pragma once

#include <algorithm>
#include <cctype>
#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack::geo {

/// Diagonal of the 35 mm film frame, 36 x 24 mm (mm): the reference of "35 mm equivalent" focal
/// lengths (CIPA DC-004: equivalent focal length = focal length x 43.27 / sensor diagonal).
inline constexpr double kFullFrameDiagonalMm = 43.266615305567875;

/// One camera: its sensor, native still resolution and focal lengths.
struct CameraModel {
  std::string name;                ///< table key, e.g. "mavic3" (lower case)
  std::string description;         ///< e.g. "DJI Mavic 3 (Hasselblad L2D-20c, 4/3 CMOS)"
  double sensor_w_mm = 0;          ///< active sensor width (mm), > 0
  double sensor_h_mm = 0;          ///< active sensor height (mm), > 0
  int native_w_px = 0;             ///< native still width (px), > 0
  int native_h_px = 0;             ///< native still height (px), > 0
  std::vector<double> focal_35mm;  ///< the lens's 35 mm-equivalent focal lengths (mm); the first is the default
  /// Fraction of the sensor width a video frame spans (1 = the full width, DJI's 16:9 modes on a
  /// 4:3 or 3:2 sensor crop the height only), in (0, 1].
  double video_width_fraction = 1.0;

  /// 35 mm-equivalent -> real focal length (mm): f = f_eq x sensor diagonal / 43.27.
  [[nodiscard]] double real_focal_mm(double focal_35mm_eq) const noexcept {
    return focal_35mm_eq * std::hypot(sensor_w_mm, sensor_h_mm) / kFullFrameDiagonalMm;
  }
  /// Real -> 35 mm-equivalent focal length (mm).
  [[nodiscard]] double equivalent_focal_mm(double real_focal) const noexcept {
    return real_focal * kFullFrameDiagonalMm / std::hypot(sensor_w_mm, sensor_h_mm);
  }
  /// The default real focal length (mm): from the first 35 mm-equivalent value.
  [[nodiscard]] double default_focal_mm() const { return focal_35mm.empty() ? 0.0 : real_focal_mm(focal_35mm.front()); }
  /// Pinhole focal length (px) of a video frame `frame_w_px` wide that spans
  /// `video_width_fraction` of the sensor width: f_px = f_mm x frame_w / (fraction x sensor_w).
  [[nodiscard]] double focal_px(double real_focal, double frame_w_px) const noexcept {
    return real_focal * frame_w_px / (video_width_fraction * sensor_w_mm);
  }
};

/// @throws Error naming the field for a non-positive size, resolution or focal length or a width
/// fraction outside (0, 1].
inline void validate(const CameraModel& c) {
  const SourceLocation at{"", 0, "camera " + c.name};
  if (!(c.sensor_w_mm > 0 && c.sensor_h_mm > 0))
    throw make_error(at, "sensor size must be > 0 mm", value_text(c.sensor_w_mm) + "x" + value_text(c.sensor_h_mm));
  if (c.native_w_px <= 0 || c.native_h_px <= 0)
    throw make_error(at, "native resolution must be > 0 px",
                     value_text(c.native_w_px) + "x" + value_text(c.native_h_px));
  for (const double f : c.focal_35mm)
    if (!(f > 0)) throw make_error(at, "35 mm-equivalent focal lengths must be > 0 mm", value_text(f));
  if (!(c.video_width_fraction > 0 && c.video_width_fraction <= 1))
    throw make_error(at, "video_width_fraction must be in (0, 1]", value_text(c.video_width_fraction));
}

/// The built-in table: manufacturer specifications (sensor format, still resolution, 35 mm
/// equivalents) of common DJI cameras. Sensor sizes are the nominal active areas of the formats
/// (4/3: 17.3 x 13.0 mm, 1": 13.2 x 8.8, 1/1.3": 9.7 x 7.3, 1/2": 6.4 x 4.8, 1/2.3": 6.17 x 4.55).
/// The real focal length follows from the 35 mm equivalent through the diagonal (Mavic 3: 24 mm
/// eq. -> 12.0 mm, a diagonal field of view of 84 degrees as specified).
[[nodiscard]] inline std::span<const CameraModel> builtin_cameras() {
  static const std::vector<CameraModel> table = {
      {"mavic3",
       "DJI Mavic 3 / Cine / Classic, Hasselblad L2D-20c wide camera (4/3 CMOS)",
       17.3,
       13.0,
       5280,
       3956,
       {24},
       1.0},
      {"mavic3e", "DJI Mavic 3 Enterprise wide camera (4/3 CMOS)", 17.3, 13.0, 5280, 3956, {24}, 1.0},
      {"mavic3pro", "DJI Mavic 3 Pro, Hasselblad main camera (4/3 CMOS)", 17.3, 13.0, 5280, 3956, {24}, 1.0},
      {"mavic2pro", "DJI Mavic 2 Pro, Hasselblad L1D-20c (1\" CMOS)", 13.2, 8.8, 5472, 3648, {28}, 1.0},
      {"mavic2zoom", "DJI Mavic 2 Zoom (1/2.3\" CMOS, 2x optical zoom)", 6.17, 4.55, 4000, 3000, {24, 48}, 1.0},
      {"phantom4pro", "DJI Phantom 4 Pro / Pro V2.0 / RTK, FC6310 (1\" CMOS)", 13.2, 8.8, 5472, 3648, {24}, 1.0},
      {"air2s", "DJI Air 2S (1\" CMOS)", 13.2, 8.8, 5472, 3648, {22}, 1.0},
      {"mavicair2", "DJI Mavic Air 2 (1/2\" CMOS)", 6.4, 4.8, 8000, 6000, {24}, 1.0},
      {"air3", "DJI Air 3 wide camera (1/1.3\" CMOS)", 9.7, 7.3, 8064, 6048, {24}, 1.0},
      {"mini2", "DJI Mini 2 / Mini SE (1/2.3\" CMOS)", 6.17, 4.55, 4000, 3000, {24}, 1.0},
      {"mini3pro", "DJI Mini 3 / Mini 3 Pro / Mini 4 Pro (1/1.3\" CMOS)", 9.7, 7.3, 8064, 6048, {24}, 1.0},
      {"m30", "DJI Matrice 30 wide camera (1/2\" CMOS)", 6.4, 4.8, 4000, 3000, {24}, 1.0},
  };
  return table;
}

/// The table entry named `name` (case-insensitive; '-', '_' and blanks ignored: "Mavic 3" ->
/// "mavic3").
/// @throws Error listing the known names for an unknown one.
[[nodiscard]] inline CameraModel camera_by_name(std::string_view name) {
  std::string key;
  for (const char c : name)
    if (c != '-' && c != '_' && c != ' ') key.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  std::string known;
  for (const auto& c : builtin_cameras()) {
    if (c.name == key) return c;
    known += (known.empty() ? "" : ", ") + c.name;
  }
  throw make_error({"", 0, "camera"},
                   "unknown camera model (built in: " + known + "; or give --sensor-mm and --focal-mm)", name);
}

}  // namespace geotrack::geo
