// SPDX-License-Identifier: MIT
/// @file The dataset CSV of geo-trax (github.com/rfonod/geo-trax, v1.1.0): columns `Vehicle_ID, [Timestamp],`
/// `Frame_Number, Ortho_X, Ortho_Y, Local_X, Local_Y, Latitude, Longitude, Vehicle_Length,`
/// `Vehicle_Width, Vehicle_Class, Vehicle_Speed, Vehicle_Acceleration, [Road_Section, Lane_Number],`
/// `Visibility, [Is_Interpolated], [Position_Sigma, Speed_Sigma, Length_Sigma, Width_Sigma]` (the
/// uncertainty columns of `georeference --uncertainty`, docs/uncertainty.md); values rounded like `np.round` (half to
/// even) to 1, 2, 7, 2, 1, 2 decimals and printed like Python's `repr(float)`; NaN is an empty field.
#pragma once

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::io {

/// Decimals of each rounded column.
struct DatasetDecimals {
  int ortho = 1, local = 2, latlon = 7, dimensions = 2, speed = 1, accel = 2;
  int position_sigma = 3, speed_sigma = 2, dimension_sigma = 3;  ///< the uncertainty columns (m, km/h, m)
};

/// Writes `python_repr(np.round(x, d))` at `out` (at most 32 chars) and returns the end; nothing for NaN. Fast path:
/// the digits of rint(x * 10^d) with the point inserted and trailing zeros dropped, which is the shortest round-trip
/// string whenever |rint(x 10^d)| < 2^52 and the value is >= 1e-4 (Python's switch to exponent notation); otherwise
/// python_repr. (tests/io/traffic_formats_test.cpp, "Rounded CSV floats print like Python repr of np.round", checks
/// them equal.)
inline char* write_rounded(char* out, double x, int d) {
  if (std::isnan(x)) return out;
  static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  const double p = d >= 0 && d <= 15 ? kPow10[d] : std::pow(10.0, d);
  const double m = std::nearbyint(x * p);
  const double v = m / p;
  auto put = [&out](std::string_view t) {
    std::memcpy(out, t.data(), t.size());
    out += t.size();
  };
  if (v == 0) {
    put(std::signbit(v) ? "-0.0" : "0.0");
    return out;
  }
  if (!(std::abs(m) < 4503599627370496.0) || !(std::abs(v) >= 1e-4) || d < 0 || d > 15) {
    put(python_repr(v));
    return out;
  }
  char buf[24];
  const auto res = std::to_chars(buf, buf + sizeof buf, static_cast<std::int64_t>(std::abs(m)));
  const auto len = static_cast<std::size_t>(res.ptr - buf);
  const auto nd = static_cast<std::size_t>(d);
  if (m < 0) *out++ = '-';
  std::size_t frac_begin = 0;
  if (len > nd) {
    put(std::string_view(buf, len - nd));
    frac_begin = len - nd;
    *out++ = '.';
  } else {
    put("0.");
    for (std::size_t i = len; i < nd; ++i) *out++ = '0';
  }
  std::size_t frac_end = len;
  while (frac_end > frac_begin && buf[frac_end - 1] == '0') --frac_end;
  if (frac_end == frac_begin) {
    *out++ = '0';  // integral value (only reachable when len > nd)
    return out;
  }
  put(std::string_view(buf + frac_begin, frac_end - frac_begin));
  return out;
}
/// write_rounded appending to a string.
inline void append_rounded(std::string& s, double x, int d) {
  char buf[64];
  char* e = write_rounded(buf, x, d);
  s.append(buf, static_cast<std::size_t>(e - buf));
}

/// The header line of the table's columns.
[[nodiscard]] inline std::string dataset_header(const traffic::DatasetTable& t) {
  std::string h = "Vehicle_ID";
  if (t.has_timestamp) h += ",Timestamp";
  h += ",Frame_Number,Ortho_X,Ortho_Y,Local_X,Local_Y,Latitude,Longitude,Vehicle_Length,Vehicle_Width,Vehicle_Class,"
       "Vehicle_Speed,Vehicle_Acceleration";
  if (t.has_road) h += ",Road_Section,Lane_Number";
  h += ",Visibility";
  if (t.has_interpolated) h += ",Is_Interpolated";
  if (t.has_uncertainty) h += ",Position_Sigma,Speed_Sigma,Length_Sigma,Width_Sigma";
  return h;
}

/// Formats the whole CSV (header + rows, '\n' line ends).
[[nodiscard]] inline std::string format_dataset(const traffic::DatasetTable& t, const DatasetDecimals& dec = {}) {
  const std::string head = dataset_header(t) + '\n';
  std::size_t bound = head.size();
  for (std::size_t i = 0; i < t.size(); ++i) {
    bound += 20 * 24 + 8;
    if (t.has_timestamp) bound += t.timestamp[i].size();
    if (t.has_road) bound += t.road_section[i].size();
  }
  std::string s(bound, '\0');
  char* o = s.data();
  std::memcpy(o, head.data(), head.size());
  o += head.size();
  auto integer = [&o](std::int64_t v) { o = std::to_chars(o, o + 24, v).ptr; };
  auto num = [&o](double v, int d) {
    *o++ = ',';
    o = write_rounded(o, v, d);
  };
  for (std::size_t i = 0; i < t.size(); ++i) {
    integer(t.vehicle_id[i]);
    if (t.has_timestamp) {
      *o++ = ',';
      std::memcpy(o, t.timestamp[i].data(), t.timestamp[i].size());
      o += t.timestamp[i].size();
    }
    *o++ = ',', integer(t.frame[i]);
    num(t.ortho_x[i], dec.ortho), num(t.ortho_y[i], dec.ortho);
    num(t.local_x[i], dec.local), num(t.local_y[i], dec.local);
    num(t.latitude[i], dec.latlon), num(t.longitude[i], dec.latlon);
    num(t.length_m[i], dec.dimensions), num(t.width_m[i], dec.dimensions);
    *o++ = ',', integer(t.vehicle_class[i]);
    num(t.speed_kmh[i], dec.speed), num(t.accel_mps2[i], dec.accel);
    if (t.has_road) {
      *o++ = ',';
      std::memcpy(o, t.road_section[i].data(), t.road_section[i].size());
      o += t.road_section[i].size();
      *o++ = ',';
      if (t.lane[i] != traffic::kNoLane) integer(t.lane[i]);
    }
    *o++ = ',', integer(t.visibility[i]);
    if (t.has_interpolated) *o++ = ',', integer(t.interpolated[i]);
    if (t.has_uncertainty) {
      num(t.position_sigma_m[i], dec.position_sigma), num(t.speed_sigma_kmh[i], dec.speed_sigma);
      num(t.length_sigma_m[i], dec.dimension_sigma), num(t.width_sigma_m[i], dec.dimension_sigma);
    }
    *o++ = '\n';
  }
  s.resize(static_cast<std::size_t>(o - s.data()));
  return s;
}

/// Writes the error draws of a dataset table (traffic/error_draws.hpp) as a CSV, atomically:
/// `Draw,Vehicle_ID,Frame_Number,Local_X,Local_Y,Vehicle_Speed`, one line per draw and row (draw
/// 0 first, rows in the table's order), the drawn values (the table's plus the draw's error),
/// rounded to one decimal more than the dataset's columns; empty where the draw has none. Streamed
/// a draw at a time. @throws Error naming the file on I/O failure (the old file is kept).
inline void write_error_draws(const std::filesystem::path& path, const traffic::DatasetTable& t,
                              const traffic::ErrorDraws& e, const DatasetDecimals& dec = {}) {
  GEOTRACK_ASSERT(e.rows == t.size(), "the draws must be row-aligned with the table");
  AtomicWriter w(path);
  w.stream() << "Draw,Vehicle_ID,Frame_Number,Local_X,Local_Y,Vehicle_Speed\n";
  std::string s;
  const auto plus = [](double v, float err) { return std::isfinite(err) ? v + err : std::nan(""); };
  for (std::size_t r = 0; r < e.draws; ++r) {
    s.clear();
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::size_t k = e.at(r, i);
      s += std::to_string(r), s += ',', s += std::to_string(t.vehicle_id[i]), s += ',', s += std::to_string(t.frame[i]);
      s += ',', append_rounded(s, plus(t.local_x[i], e.dx_m[k]), dec.local + 1);
      s += ',', append_rounded(s, plus(t.local_y[i], e.dy_m[k]), dec.local + 1);
      s += ',', append_rounded(s, plus(t.speed_kmh[i], e.dspeed_kmh[k]), dec.speed + 1);
      s += '\n';
    }
    w.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  w.commit();
}

/// Writes the CSV atomically.
inline void write_dataset(const std::filesystem::path& path, const traffic::DatasetTable& t,
                          const DatasetDecimals& dec = {}) {
  write_file_atomic(path, format_dataset(t, dec));
}

/// Reads a dataset CSV written by geotrack or geo-trax (columns found by name; Timestamp,
/// Road_Section/Lane_Number, Is_Interpolated and the four uncertainty columns optional). Empty numeric fields -> NaN.
/// @throws Error naming file, line and column for a missing required column, a wrong field count
/// or a bad number.
[[nodiscard]] inline traffic::DatasetTable read_dataset(const std::filesystem::path& path) {
  LineReader r(path);
  std::string_view line;
  if (!r.next(line)) throw make_error({path.string()}, "empty dataset CSV (no header)");
  const auto header = split(line, ',');
  auto col = [&](std::string_view name, bool required) -> std::ptrdiff_t {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<std::ptrdiff_t>(i);
    if (required) throw make_error(r.where(std::string(name)), "dataset CSV header lacks the column", line);
    return -1;
  };
  const auto c_id = col("Vehicle_ID", true), c_ts = col("Timestamp", false), c_fr = col("Frame_Number", false);
  const std::ptrdiff_t c_num[10] = {col("Ortho_X", true),        col("Ortho_Y", true),
                                    col("Local_X", true),        col("Local_Y", true),
                                    col("Latitude", true),       col("Longitude", true),
                                    col("Vehicle_Length", true), col("Vehicle_Width", true),
                                    col("Vehicle_Speed", true),  col("Vehicle_Acceleration", true)};
  const auto c_cls = col("Vehicle_Class", true), c_sec = col("Road_Section", false), c_lane = col("Lane_Number", false);
  const auto c_vis = col("Visibility", true), c_int = col("Is_Interpolated", false);
  const std::ptrdiff_t c_sig[4] = {col("Position_Sigma", false), col("Speed_Sigma", false), col("Length_Sigma", false),
                                   col("Width_Sigma", false)};
  traffic::DatasetTable t;
  t.has_timestamp = c_ts >= 0, t.has_road = c_sec >= 0 && c_lane >= 0, t.has_interpolated = c_int >= 0;
  t.has_uncertainty = c_sig[0] >= 0 && c_sig[1] >= 0 && c_sig[2] >= 0 && c_sig[3] >= 0;
  std::vector<double>* sig[4] = {&t.position_sigma_m, &t.speed_sigma_kmh, &t.length_sigma_m, &t.width_sigma_m};
  std::vector<double>* num[10] = {&t.ortho_x,   &t.ortho_y,  &t.local_x, &t.local_y,   &t.latitude,
                                  &t.longitude, &t.length_m, &t.width_m, &t.speed_kmh, &t.accel_mps2};
  auto at = [](const std::vector<std::string_view>& f, std::ptrdiff_t c) { return f[static_cast<std::size_t>(c)]; };
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split(line, ',');
    if (f.size() != header.size())
      throw make_error(r.where(), "expected " + value_text(header.size()) + " fields like the header, found " +
                                      value_text(f.size()));
    t.vehicle_id.push_back(parse_int(at(f, c_id), r.where("Vehicle_ID")));
    t.timestamp.emplace_back(c_ts >= 0 ? at(f, c_ts) : std::string_view{});
    t.frame.push_back(c_fr >= 0 ? parse_int(at(f, c_fr), r.where("Frame_Number")) : 0);
    for (int j = 0; j < 10; ++j) {
      const auto v = at(f, c_num[j]);
      num[j]->push_back(v.empty() ? std::numeric_limits<double>::quiet_NaN()
                                  : parse_double(v, r.where(std::string(header[static_cast<std::size_t>(c_num[j])]))));
    }
    t.vehicle_class.push_back(static_cast<ClassId>(parse_int(at(f, c_cls), r.where("Vehicle_Class"))));
    t.road_section.emplace_back(t.has_road ? at(f, c_sec) : std::string_view{});
    t.lane.push_back(t.has_road && !at(f, c_lane).empty() ? parse_int(at(f, c_lane), r.where("Lane_Number"))
                                                          : traffic::kNoLane);
    t.visibility.push_back(static_cast<std::uint8_t>(parse_int(at(f, c_vis), r.where("Visibility")) != 0));
    t.interpolated.push_back(
        c_int >= 0 ? static_cast<std::uint8_t>(parse_int(at(f, c_int), r.where("Is_Interpolated")) != 0) : 0);
    if (t.has_uncertainty)
      for (int j = 0; j < 4; ++j) {
        const auto v = at(f, c_sig[j]);
        sig[j]->push_back(v.empty()
                              ? std::numeric_limits<double>::quiet_NaN()
                              : parse_double(v, r.where(std::string(header[static_cast<std::size_t>(c_sig[j])]))));
      }
  }
  return t;
}

}  // namespace geotrack::io
