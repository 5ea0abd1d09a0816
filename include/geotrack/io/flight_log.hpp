// SPDX-License-Identifier: MIT
/// @file The flight log CSV `<video>.csv`: header `frame, timestamp, iso, shutter, fnum, ev, ct,
/// color_md, focal_len, latitude, longitude, rel_alt, abs_alt` (columns found by name; only frame
/// and timestamp are required), `timestamp` like `2022-10-07 17:52:13.500`.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "geotrack/io/text.hpp"
#include "geotrack/traffic/timestamps.hpp"

namespace geotrack::io {

struct FlightLog {
  std::vector<FrameIndex> frame;
  std::vector<std::string> timestamp;
  std::vector<double> latitude, longitude, rel_alt, abs_alt;  ///< NaN when the column is absent
  [[nodiscard]] std::size_t size() const noexcept { return frame.size(); }
  /// Frame -> timestamp (the log's first frame is video frame 0).
  [[nodiscard]] traffic::FrameTimestamps timestamps() const { return {frame, timestamp}; }
};

/// @throws Error naming file and line for a missing `frame` or `timestamp` column, a row with a
/// different field count than the header, a bad number, or a repeated frame.
[[nodiscard]] inline FlightLog read_flight_log(const std::filesystem::path& path) {
  LineReader r(path);
  std::string_view line;
  if (!r.next(line)) throw make_error({path.string(), 0, ""}, "empty flight log (no header)");
  const auto header = split(line, ',');
  auto col = [&](std::string_view name) -> std::ptrdiff_t {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<std::ptrdiff_t>(i);
    return -1;
  };
  const auto cf = col("frame"), ct = col("timestamp");
  if (cf < 0) throw make_error(r.where("frame"), "flight log header has no 'frame' column", line);
  if (ct < 0) throw make_error(r.where("timestamp"), "flight log header has no 'timestamp' column", line);
  const std::ptrdiff_t cnum[4] = {col("latitude"), col("longitude"), col("rel_alt"), col("abs_alt")};
  const char* names[4] = {"latitude", "longitude", "rel_alt", "abs_alt"};
  FlightLog log;
  std::vector<double>* outs[4] = {&log.latitude, &log.longitude, &log.rel_alt, &log.abs_alt};
  std::vector<char> seen;
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split(line, ',');
    if (f.size() != header.size())
      throw make_error(r.where(), "expected " + std::to_string(header.size()) + " fields like the header, found " + std::to_string(f.size()));
    const FrameIndex k = parse_int(f[static_cast<std::size_t>(cf)], r.where("frame"));
    if (k < 0) throw make_error(r.where("frame"), "negative frame index", f[static_cast<std::size_t>(cf)]);
    if (static_cast<std::size_t>(k) >= seen.size()) seen.resize(static_cast<std::size_t>(k) + 1, 0);
    if (seen[static_cast<std::size_t>(k)]) throw make_error(r.where("frame"), "frame listed twice", f[static_cast<std::size_t>(cf)]);
    seen[static_cast<std::size_t>(k)] = 1;
    log.frame.push_back(k);
    log.timestamp.emplace_back(f[static_cast<std::size_t>(ct)]);
    for (int j = 0; j < 4; ++j)
      outs[j]->push_back(cnum[j] < 0 ? std::numeric_limits<double>::quiet_NaN()
                                     : parse_double(f[static_cast<std::size_t>(cnum[j])], r.where(names[j])));
  }
  return log;
}

}  // namespace geotrack::io
