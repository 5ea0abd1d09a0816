// SPDX-License-Identifier: MIT
/// @file The flight-log CSV of geo-trax (`frame, timestamp, iso, shutter, fnum, ev, ct, color_md,
/// focal_len, latitude, longitude, rel_alt, abs_alt`, frames 0-based) with geotrack's optional
/// camera columns (`gb_yaw, gb_pitch, gb_roll, camera, sensor_w_mm, sensor_h_mm`, written only when
/// a record has one), its reader and writer, and timestamp arithmetic for "YYYY-MM-DD hh:mm:ss.sss"
/// stamps.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/core/timestamps.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::io {

/// One frame of a drone flight log. Missing values are std::nullopt / empty strings.
struct FlightLogRecord {
  FrameIndex frame = 0;             ///< 0-based video frame
  std::string timestamp;            ///< "YYYY-MM-DD hh:mm:ss.sss" (local time of the drone), "" = missing
  std::optional<double> iso;        ///< sensor ISO
  std::string shutter;              ///< exposure time as written, e.g. "1/100.0" (seconds)
  std::optional<double> fnum;       ///< aperture f-number
  std::optional<double> ev;         ///< exposure compensation (EV)
  std::optional<double> ct;         ///< colour temperature (K)
  std::string color_md;             ///< colour mode, e.g. "default"
  std::optional<double> focal_len;  ///< focal length (mm, 35 mm equivalent as DJI writes it)
  std::optional<double> latitude;   ///< WGS84 latitude (degrees)
  std::optional<double> longitude;  ///< WGS84 longitude (degrees)
  std::optional<double> rel_alt;    ///< altitude above the take-off point (m)
  std::optional<double> abs_alt;    ///< absolute altitude (m)
  // optional camera columns (DJI SRT `gb_yaw`, `gb_pitch`, `gb_roll`; a synthetic flight's camera)
  std::optional<double>
      gb_yaw;  ///< gimbal (camera) yaw: bearing of the image's up direction, clockwise from north (deg)
  std::optional<double> gb_pitch;     ///< gimbal pitch (deg): 0 level, -90 straight down
  std::optional<double> gb_roll;      ///< gimbal roll (deg)
  std::string camera;                 ///< camera model name (geo/camera.hpp table), "" = unknown
  std::optional<double> sensor_w_mm;  ///< sensor width (mm)
  std::optional<double> sensor_h_mm;  ///< sensor height (mm)
  [[nodiscard]] bool has_camera_columns() const noexcept {
    return gb_yaw || gb_pitch || gb_roll || !camera.empty() || sensor_w_mm || sensor_h_mm;
  }
};
using FlightLog = std::vector<FlightLogRecord>;

inline constexpr std::array<const char*, 13> kFlightLogColumns = {
    "frame",    "timestamp", "iso",      "shutter",   "fnum",    "ev",     "ct",
    "color_md", "focal_len", "latitude", "longitude", "rel_alt", "abs_alt"};
/// geotrack's optional camera columns, after the 13 of geo-trax.
inline constexpr std::array<const char*, 6> kFlightLogCameraColumns = {"gb_yaw", "gb_pitch",    "gb_roll",
                                                                       "camera", "sensor_w_mm", "sensor_h_mm"};

namespace detail {
/// Integral columns (iso, ct) print as integers, the others as Python floats; missing -> "".
inline std::string format_log_number(const std::optional<double>& v, bool integral) {
  if (!v) return "";
  if (integral && std::isfinite(*v) && *v == std::floor(*v) && std::abs(*v) < 1e15)
    return std::to_string(static_cast<long long>(*v));
  return python_repr(*v);
}
inline std::optional<double> parse_optional(std::string_view f, const SourceLocation& where) {
  if (trim(f).empty()) return std::nullopt;
  return parse_double(f, where);
}
}  // namespace detail

/// Formats one CSV row (no newline); `camera_columns` adds the six optional camera columns.
[[nodiscard]] inline std::string format_flight_log_row(const FlightLogRecord& r, bool camera_columns = false) {
  using detail::format_log_number;
  std::string s = std::to_string(r.frame);
  for (const std::string& part : {r.timestamp, format_log_number(r.iso, true), r.shutter,
                                  format_log_number(r.fnum, false), format_log_number(r.ev, false),
                                  format_log_number(r.ct, true), r.color_md, format_log_number(r.focal_len, false),
                                  format_log_number(r.latitude, false), format_log_number(r.longitude, false),
                                  format_log_number(r.rel_alt, false), format_log_number(r.abs_alt, false)})
    s += "," + part;
  if (camera_columns)
    for (const std::string& part :
         {format_log_number(r.gb_yaw, false), format_log_number(r.gb_pitch, false), format_log_number(r.gb_roll, false),
          r.camera, format_log_number(r.sensor_w_mm, false), format_log_number(r.sensor_h_mm, false)})
      s += "," + part;
  return s;
}

/// Writes the flight-log CSV atomically (the camera columns only when a record has one).
inline void write_flight_log(const std::filesystem::path& path, const FlightLog& log) {
  AtomicWriter w(path);
  bool camera = false;
  for (const auto& r : log) camera = camera || r.has_camera_columns();
  for (std::size_t i = 0; i < kFlightLogColumns.size(); ++i) w.stream() << (i ? "," : "") << kFlightLogColumns[i];
  if (camera)
    for (const char* c : kFlightLogCameraColumns) w.stream() << ',' << c;
  w.stream() << '\n';
  for (const auto& r : log) w.stream() << format_flight_log_row(r, camera) << '\n';
  w.commit();
}

/// Reads a flight-log CSV. Columns are found by name; `frame` and `timestamp` are required, the
/// others may be absent (their values are then empty).
/// @throws Error naming file, line and field for a missing required column, a row with a different
/// field count than the header, a malformed value, or a frame listed twice.
[[nodiscard]] inline FlightLog read_flight_log(const std::filesystem::path& path) {
  LineReader r(path);
  std::string_view line;
  if (!r.next(line)) throw make_error({path.string()}, "empty flight log (no header)");
  const auto header = split(line, ',');
  std::array<int, 13> col{};
  for (std::size_t c = 0; c < kFlightLogColumns.size(); ++c) {
    col[c] = -1;
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == kFlightLogColumns[c]) col[c] = static_cast<int>(i);
    if (col[c] < 0 && c < 2) throw make_error(r.where(kFlightLogColumns[c]), "required column missing from the header");
  }
  std::array<int, 6> cam{};
  for (std::size_t c = 0; c < kFlightLogCameraColumns.size(); ++c) {
    cam[c] = -1;
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == kFlightLogCameraColumns[c]) cam[c] = static_cast<int>(i);
  }
  FlightLog out;
  std::unordered_set<FrameIndex> seen;  // not a vector indexed by frame: a frame of 9e15 would allocate petabytes
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split(line, ',');
    if (f.size() != header.size())
      throw make_error(r.where(), "expected " + value_text(header.size()) + " fields like the header, found " +
                                      value_text(f.size()));
    auto at = [&](int c) -> std::string_view {
      const int i = col[static_cast<std::size_t>(c)];
      return i < 0 ? std::string_view{} : f[static_cast<std::size_t>(i)];
    };
    auto num = [&](int c) {
      return detail::parse_optional(at(c), r.where(kFlightLogColumns[static_cast<std::size_t>(c)]));
    };
    FlightLogRecord rec;
    rec.frame = parse_int(at(0), r.where("frame"));
    if (rec.frame < 0) throw make_error(r.where("frame"), "negative frame index", at(0));
    if (!seen.insert(rec.frame).second) throw make_error(r.where("frame"), "frame listed twice", at(0));
    rec.timestamp = std::string(at(1));
    rec.iso = num(2);
    rec.shutter = std::string(at(3));
    rec.fnum = num(4), rec.ev = num(5), rec.ct = num(6);
    rec.color_md = std::string(at(7));
    rec.focal_len = num(8), rec.latitude = num(9), rec.longitude = num(10);
    rec.rel_alt = num(11), rec.abs_alt = num(12);
    auto cam_at = [&](std::size_t c) -> std::string_view {
      return cam[c] < 0 ? std::string_view{} : f[static_cast<std::size_t>(cam[c])];
    };
    auto cam_num = [&](std::size_t c) {
      return detail::parse_optional(cam_at(c), r.where(kFlightLogCameraColumns[c]));
    };
    rec.gb_yaw = cam_num(0), rec.gb_pitch = cam_num(1), rec.gb_roll = cam_num(2);
    rec.camera = std::string(cam_at(3));
    rec.sensor_w_mm = cam_num(4), rec.sensor_h_mm = cam_num(5);
    out.push_back(std::move(rec));
  }
  return out;
}

/// Frame -> timestamp table of a log (the log's first frame is video frame 0), for the dataset's
/// Timestamp column (as geo-trax assigns it).
[[nodiscard]] inline traffic::FrameTimestamps frame_timestamps(const FlightLog& log) {
  std::vector<FrameIndex> frames;
  std::vector<std::string> stamps;
  frames.reserve(log.size()), stamps.reserve(log.size());
  for (const auto& r : log) frames.push_back(r.frame), stamps.push_back(r.timestamp);
  return {frames, stamps};
}

// ---- timestamps ------------------------------------------------------------------------------

/// Milliseconds since 1970-01-01 00:00:00.000 of a "YYYY-MM-DD hh:mm:ss[.sss]" stamp (no time
/// zone), or nullopt when the text is not such a stamp.
[[nodiscard]] inline std::optional<std::int64_t> parse_timestamp_ms(std::string_view s) {
  int y, mo, d, h, mi, sec, n = 0;
  const std::string str(trim(s));
  if (std::sscanf(str.c_str(), "%4d-%2d-%2d %2d:%2d:%2d%n", &y, &mo, &d, &h, &mi, &sec, &n) != 6) return std::nullopt;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 || sec > 60) return std::nullopt;
  int ms = 0;
  if (static_cast<std::size_t>(n) < str.size()) {
    if (str[static_cast<std::size_t>(n)] != '.') return std::nullopt;
    std::string frac = str.substr(static_cast<std::size_t>(n) + 1);
    if (frac.empty() || frac.size() > 9 || frac.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    while (frac.size() < 3) frac += '0';
    ms = std::stoi(frac.substr(0, 3));
  }
  // days_from_civil (H. Hinnant's algorithm)
  y -= mo <= 2;
  const int era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153u * static_cast<unsigned>(mo + (mo > 2 ? -3 : 9)) + 2) / 5 + static_cast<unsigned>(d) - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const std::int64_t days = static_cast<std::int64_t>(era) * 146097 + static_cast<std::int64_t>(doe) - 719468;
  return ((days * 24 + h) * 60 + mi) * 60000LL + sec * 1000LL + ms;
}

/// Formats milliseconds since the epoch as "YYYY-MM-DD hh:mm:ss.sss".
[[nodiscard]] inline std::string format_timestamp_ms(std::int64_t t) {
  std::int64_t days = t >= 0 ? t / 86400000 : -((-t + 86399999) / 86400000);
  std::int64_t rem = t - days * 86400000;
  // civil_from_days
  days += 719468;
  const std::int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const auto doe = static_cast<unsigned>(days - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned m = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t y = static_cast<std::int64_t>(yoe) + era * 400 + (m <= 2);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04lld-%02u-%02u %02lld:%02lld:%02lld.%03lld", static_cast<long long>(y), m, d,
                static_cast<long long>(rem / 3600000), static_cast<long long>(rem / 60000 % 60),
                static_cast<long long>(rem / 1000 % 60), static_cast<long long>(rem % 1000));
  return buf;
}

/// Fills missing (empty or unparsable) timestamps from the nearest earlier valid one (or the first
/// valid one for leading gaps) and the frame rate: t = t_ref + (frame - frame_ref) / fps, rounded
/// to the millisecond. Returns the number of records filled; 0 when no record has a timestamp.
inline std::size_t interpolate_timestamps(FlightLog& log, double fps) {
  GEOTRACK_ASSERT(fps > 0, "fps must be positive");
  std::optional<std::size_t> anchor;
  for (std::size_t i = 0; i < log.size(); ++i)
    if (parse_timestamp_ms(log[i].timestamp)) {
      anchor = i;
      break;
    }
  if (!anchor) return 0;
  std::size_t filled = 0;
  std::size_t ref = *anchor;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (parse_timestamp_ms(log[i].timestamp)) {
      ref = i;
      continue;
    }
    const std::int64_t t0 = *parse_timestamp_ms(log[ref].timestamp);
    const double dt_ms = static_cast<double>(log[i].frame - log[ref].frame) * 1000.0 / fps;
    log[i].timestamp = format_timestamp_ms(t0 + static_cast<std::int64_t>(std::llround(dt_ms)));
    ++filled;
  }
  return filled;
}

}  // namespace geotrack::io
