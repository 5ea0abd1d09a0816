// SPDX-License-Identifier: MIT
/// @file The input of every export: a dataset CSV (io/dataset_csv.hpp's columns) read line by line
/// into one `traffic::DatasetTable`, any column but Vehicle_ID optional, so that each export can
/// require exactly the columns it needs and refuse an input without one, naming it. Also the
/// shared per-row and per-vehicle quantities: times (Unix ms from Timestamp, or seconds from
/// frame 0), vehicle summaries, and the class names.
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/traffic/heading.hpp"

namespace geotrack::exports {

/// The dataset CSV's columns (geo-trax's dataset CSV).
enum class Col : std::uint8_t {
  vehicle_id,
  timestamp,
  frame,
  ortho_x,
  ortho_y,
  local_x,
  local_y,
  latitude,
  longitude,
  length,
  width,
  vehicle_class,
  speed,
  accel,
  road_section,
  lane,
  visibility,
  interpolated,
  count_
};
inline constexpr std::array<const char*, static_cast<std::size_t>(Col::count_)> kColumnNames = {
    "Vehicle_ID",    "Timestamp",
    "Frame_Number",  "Ortho_X",
    "Ortho_Y",       "Local_X",
    "Local_Y",       "Latitude",
    "Longitude",     "Vehicle_Length",
    "Vehicle_Width", "Vehicle_Class",
    "Vehicle_Speed", "Vehicle_Acceleration",
    "Road_Section",  "Lane_Number",
    "Visibility",    "Is_Interpolated"};
[[nodiscard]] constexpr const char* column_name(Col c) noexcept { return kColumnNames[static_cast<std::size_t>(c)]; }

/// A dataset CSV in memory (once) with the columns it had.
struct DatasetInput {
  traffic::DatasetTable table;  ///< absent numeric columns are NaN, absent Visibility 1, absent class 0
  std::filesystem::path path;
  std::array<bool, static_cast<std::size_t>(Col::count_)> present{};
  [[nodiscard]] bool has(Col c) const noexcept { return present[static_cast<std::size_t>(c)]; }
  /// @throws Error naming the file, the first missing column and the export that needs it.
  void require(std::initializer_list<Col> cols, std::string_view what) const {
    for (const Col c : cols)
      if (!has(c))
        throw make_error({path.string(), 1, column_name(c)},
                         std::string("the ") + std::string(what) + " export needs this column and the header lacks it");
  }
};

/// Reads a dataset CSV line by line (no copy of the file's text is kept). Columns are found by
/// name; only Vehicle_ID is required. Empty numeric fields are NaN, an empty Lane_Number is kNoLane.
/// @throws Error naming file, line and column for a missing Vehicle_ID column, a wrong field count
/// or a bad number; Error naming the file when it cannot be read.
[[nodiscard]] inline DatasetInput read_dataset_input(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw make_error({path.string()}, "cannot open the dataset CSV for reading");
  DatasetInput out;
  out.path = path;
  std::string line;
  if (!std::getline(in, line)) throw make_error({path.string()}, "empty dataset CSV (no header)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::string header_line = line;
  const auto header = io::split(header_line, ',');
  constexpr auto N = static_cast<std::size_t>(Col::count_);
  std::array<std::ptrdiff_t, N> at{};
  at.fill(-1);
  for (std::size_t c = 0; c < N; ++c)
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == kColumnNames[c]) at[c] = static_cast<std::ptrdiff_t>(i);
  for (std::size_t c = 0; c < N; ++c) out.present[c] = at[c] >= 0;
  out.require({Col::vehicle_id}, "dataset");
  auto& t = out.table;
  t.has_timestamp = out.has(Col::timestamp);
  t.has_road = out.has(Col::road_section) && out.has(Col::lane);
  t.has_interpolated = out.has(Col::interpolated);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string file = path.string();
  std::int64_t ln = 1;
  std::vector<std::string_view> f;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (io::trim(line).empty()) continue;
    f = io::split(line, ',');
    if (f.size() != header.size())
      throw make_error({file, ln}, "expected " + std::to_string(header.size()) + " fields like the header, found " +
                                       std::to_string(f.size()));
    auto field = [&](Col c) { return f[static_cast<std::size_t>(at[static_cast<std::size_t>(c)])]; };
    auto where = [&](Col c) { return SourceLocation{file, ln, column_name(c)}; };
    auto num = [&](Col c) {
      if (!out.has(c)) return nan;
      const auto v = field(c);
      return v.empty() ? nan : io::parse_double(v, where(c));
    };
    auto integer = [&](Col c, std::int64_t absent) { return out.has(c) ? io::parse_int(field(c), where(c)) : absent; };
    t.vehicle_id.push_back(integer(Col::vehicle_id, 0));
    t.timestamp.emplace_back(t.has_timestamp ? field(Col::timestamp) : std::string_view{});
    t.frame.push_back(integer(Col::frame, 0));
    t.ortho_x.push_back(num(Col::ortho_x)), t.ortho_y.push_back(num(Col::ortho_y));
    t.local_x.push_back(num(Col::local_x)), t.local_y.push_back(num(Col::local_y));
    t.latitude.push_back(num(Col::latitude)), t.longitude.push_back(num(Col::longitude));
    t.length_m.push_back(num(Col::length)), t.width_m.push_back(num(Col::width));
    t.vehicle_class.push_back(static_cast<ClassId>(integer(Col::vehicle_class, 0)));
    t.speed_kmh.push_back(num(Col::speed)), t.accel_mps2.push_back(num(Col::accel));
    t.road_section.emplace_back(t.has_road ? field(Col::road_section) : std::string_view{});
    t.lane.push_back(t.has_road && !field(Col::lane).empty() ? io::parse_int(field(Col::lane), where(Col::lane))
                                                             : traffic::kNoLane);
    t.visibility.push_back(static_cast<std::uint8_t>(integer(Col::visibility, 1) != 0));
    t.interpolated.push_back(static_cast<std::uint8_t>(integer(Col::interpolated, 0) != 0));
  }
  if (in.bad()) throw make_error({file}, "read error");
  return out;
}

/// The class names of the Songdo / geo-trax classes (0 car, 1 bus, 2 truck, 3 motorcycle).
[[nodiscard]] inline const char* class_name(ClassId c) noexcept {
  switch (c) {
    case 0:
      return "car";
    case 1:
      return "bus";
    case 2:
      return "truck";
    case 3:
      return "motorcycle";
    default:
      return "unknown";
  }
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
[[nodiscard]] constexpr std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) noexcept {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

/// A parsed `YYYY-MM-DD HH:MM:SS[.fff]` timestamp (the flight log's, verbatim in the CSV).
struct CivilTime {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0;  ///< with its fraction
};
/// Parses a timestamp; nullopt for the reference's placeholder `0000-00-00 ...` or a malformed one.
[[nodiscard]] inline std::optional<CivilTime> parse_civil_time(std::string_view s) {
  CivilTime c;
  auto take = [&s](std::size_t n, int& v) {
    if (s.size() < n) return false;
    const auto r = std::from_chars(s.data(), s.data() + n, v);
    if (r.ec != std::errc() || r.ptr != s.data() + n) return false;
    s.remove_prefix(n);
    return true;
  };
  auto sep = [&s](char ch) {
    if (s.empty() || (s.front() != ch && !(ch == ' ' && s.front() == 'T'))) return false;
    s.remove_prefix(1);
    return true;
  };
  int sec = 0;
  if (!(take(4, c.year) && sep('-') && take(2, c.month) && sep('-') && take(2, c.day) && sep(' ') && take(2, c.hour) &&
        sep(':') && take(2, c.minute) && sep(':') && take(2, sec)))
    return std::nullopt;
  c.second = sec;
  if (!s.empty()) {
    if (s.front() != '.') return std::nullopt;
    double frac = 0, scale = 0.1;
    for (std::size_t i = 1; i < s.size(); ++i, scale /= 10) {
      if (s[i] < '0' || s[i] > '9') return std::nullopt;
      frac += (s[i] - '0') * scale;
    }
    c.second += frac;
  }
  if (c.month < 1 || c.month > 12 || c.day < 1 || c.day > 31 || c.hour > 23 || c.minute > 59 || c.second >= 61)
    return std::nullopt;
  return c;
}
/// Unix milliseconds of a civil time read as UTC + `utc_offset_h` hours (rounded to the ms).
[[nodiscard]] inline std::int64_t unix_ms(const CivilTime& c, double utc_offset_h) noexcept {
  const std::int64_t days = days_from_civil(c.year, static_cast<unsigned>(c.month), static_cast<unsigned>(c.day));
  const double s = static_cast<double>(days * 86400 + c.hour * 3600 + c.minute * 60) + c.second - utc_offset_h * 3600.0;
  return static_cast<std::int64_t>(std::llround(s * 1000.0));
}

/// Unix milliseconds of every row, from its Timestamp read as UTC + `utc_offset_h`; a row whose
/// Timestamp is the placeholder (a frame the flight log lacks) gets the nearest dated frame's time
/// plus the frame difference / fps.
/// @throws Error naming the Timestamp column when the input has none, or when no row has a valid one.
[[nodiscard]] inline std::vector<std::int64_t> row_unix_ms(const DatasetInput& in, double fps, double utc_offset_h) {
  in.require({Col::timestamp, Col::frame}, "Unix-time");
  const auto& t = in.table;
  std::vector<std::int64_t> ms(t.size(), std::numeric_limits<std::int64_t>::min());
  std::vector<std::pair<FrameIndex, std::int64_t>> dated;  // (frame, ms) of valid stamps, one per frame
  for (std::size_t i = 0; i < t.size(); ++i)
    if (const auto c = parse_civil_time(t.timestamp[i])) {
      ms[i] = unix_ms(*c, utc_offset_h);
      dated.emplace_back(t.frame[i], ms[i]);
    }
  if (dated.empty())
    throw make_error({in.path.string(), 0, "Timestamp"}, "no row has a valid timestamp (YYYY-MM-DD HH:MM:SS.fff)");
  std::sort(dated.begin(), dated.end());
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (ms[i] != std::numeric_limits<std::int64_t>::min()) continue;
    auto it =
        std::lower_bound(dated.begin(), dated.end(),
                         std::pair<FrameIndex, std::int64_t>{t.frame[i], std::numeric_limits<std::int64_t>::min()});
    if (it == dated.end() || (it != dated.begin() && t.frame[i] - std::prev(it)->first < it->first - t.frame[i])) --it;
    ms[i] = it->second + std::llround(static_cast<double>(t.frame[i] - it->first) / fps * 1000.0);
  }
  return ms;
}

/// Per-vehicle attributes (the `trajectories` layer, NN_tracksMeta.csv).
struct VehicleSummary {
  TrackId id = 0;
  ClassId vehicle_class = 0;         ///< of the first row (the dataset's class is per vehicle)
  double length_m = 0, width_m = 0;  ///< of the first row with a value (NaN when none)
  FrameIndex first_frame = 0, last_frame = 0;
  std::size_t rows = 0;
  double min_speed_kmh = 0, mean_speed_kmh = 0, max_speed_kmh = 0;  ///< over rows with a speed (NaN when none)
  std::size_t begin = 0, end = 0;  ///< its rows are order[begin, end) of the vehicle order
};

/// Summaries of every vehicle, ascending Vehicle_ID; `order` is traffic::detail::rows_by_vehicle.
[[nodiscard]] inline std::vector<VehicleSummary> summarize_vehicles(const traffic::DatasetTable& t,
                                                                    std::span<const std::size_t> order) {
  std::vector<VehicleSummary> out;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t s = 0; s < order.size();) {
    std::size_t e = s;
    while (e < order.size() && t.vehicle_id[order[e]] == t.vehicle_id[order[s]]) ++e;
    VehicleSummary v;
    v.id = t.vehicle_id[order[s]], v.vehicle_class = t.vehicle_class[order[s]];
    v.first_frame = t.frame[order[s]], v.last_frame = t.frame[order[e - 1]], v.rows = e - s, v.begin = s, v.end = e;
    v.length_m = v.width_m = nan;
    double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
    std::size_t ns = 0;
    for (std::size_t k = s; k < e; ++k) {
      const std::size_t i = order[k];
      if (std::isnan(v.length_m) && std::isfinite(t.length_m[i])) v.length_m = t.length_m[i], v.width_m = t.width_m[i];
      if (std::isfinite(t.speed_kmh[i]))
        sum += t.speed_kmh[i], ++ns, lo = std::min(lo, t.speed_kmh[i]), hi = std::max(hi, t.speed_kmh[i]);
    }
    v.min_speed_kmh = ns ? lo : nan, v.max_speed_kmh = ns ? hi : nan,
    v.mean_speed_kmh = ns ? sum / static_cast<double>(ns) : nan;
    out.push_back(v);
    s = e;
  }
  return out;
}

/// Where the export came from, written into each file's metadata (docs/exports.md, "Provenance").
struct Provenance {
  std::string geotrack_version;                   ///< GEOTRACK_VERSION_STRING
  std::string config_hash;                        ///< MD5 of the effective configuration (YAML), "" = unknown
  std::string source_video;                       ///< the video the dataset came from (default: the CSV's stem)
  std::string source_csv;                         ///< the dataset CSV
  std::string crs;                                ///< the local CRS of Local_X / Local_Y, e.g. "EPSG:5186"
  std::string crs_definition;                     ///< its PROJ string
  double origin_lat_deg = 0, origin_lon_deg = 0;  ///< the local CRS's latitude / central meridian of origin (deg)
  double false_easting_m = 0, false_northing_m = 0;
  double fps = 0;  ///< frame rate used for times and velocities (frames/s)
};

/// JSON escaping of a string (quotes included).
[[nodiscard]] inline std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (const char ch : s) {
    switch (ch) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\t':
        o += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof b, "\\u%04x", ch);
          o += b;
        } else {
          o += ch;
        }
    }
  }
  return o + "\"";
}

/// The provenance as (key, value) text pairs, in a fixed order.
[[nodiscard]] inline std::vector<std::pair<std::string, std::string>> provenance_items(const Provenance& p) {
  auto num = [](double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.10g", v);
    return std::string(b);
  };
  return {{"geotrack_version", p.geotrack_version},
          {"config_md5", p.config_hash},
          {"source_video", p.source_video},
          {"source_csv", p.source_csv},
          {"local_crs", p.crs},
          {"local_crs_definition", p.crs_definition},
          {"local_crs_origin_lat_deg", num(p.origin_lat_deg)},
          {"local_crs_origin_lon_deg", num(p.origin_lon_deg)},
          {"local_crs_false_easting_m", num(p.false_easting_m)},
          {"local_crs_false_northing_m", num(p.false_northing_m)},
          {"frame_rate_fps", num(p.fps)}};
}
/// The provenance as one JSON object.
[[nodiscard]] inline std::string provenance_json(const Provenance& p) {
  std::string s = "{";
  bool first = true;
  for (const auto& [k, v] : provenance_items(p)) {
    if (!first) s += ", ";
    first = false;
    s += json_string(k) + ": " + json_string(v);
  }
  return s + "}";
}

/// Appends `v` with `decimals` fixed decimals ("" for NaN) to `s`.
inline void append_fixed(std::string& s, double v, int decimals) {
  if (std::isnan(v)) return;
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::fixed, decimals);
  s.append(b, r.ptr);
}
/// Appends an integer to `s`.
inline void append_int(std::string& s, std::int64_t v) {
  char b[24];
  const auto r = std::to_chars(b, b + sizeof b, v);
  s.append(b, r.ptr);
}

/// What an export wrote.
struct ExportReport {
  Status status = Status::ok;  ///< empty_input when the dataset has no rows
  std::size_t rows = 0;        ///< input rows
  std::size_t written = 0;     ///< rows / features / lines written (all files)
  std::size_t vehicles = 0;
  std::size_t skipped_rows = 0;      ///< rows without the coordinates the format needs
  std::size_t skipped_vehicles = 0;  ///< vehicles left out (e.g. a single point cannot be a LineString)
  std::vector<std::filesystem::path> files;
};

}  // namespace geotrack::exports
