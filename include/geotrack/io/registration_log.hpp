// SPDX-License-Identifier: MIT
/// @file The per-frame registration log `<video>_registration.csv` written by `geotrack extract`
/// beside `_vid_transf.txt`: `frame,status,good_matches,inliers,fallback` (0-based frames;
/// status "reference" on the reference frame), read back by `geotrack report`. No timings, so the
/// file is the same for every run and thread count (timings go to extract's --summary-json).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::io {

/// One frame's registration outcome.
struct RegistrationLogRow {
  FrameIndex frame = 0;           ///< 0-based video frame
  std::string status = "ok";      ///< Status name (to_string(Status)), or "reference"
  std::size_t good_matches = 0;   ///< matches kept by the match filter
  std::size_t inliers = 0;        ///< inliers of the homography
  std::string fallback = "none";  ///< registration::Fallback name: none, identity, last_good, unchanged
};
using RegistrationLog = std::vector<RegistrationLogRow>;

inline constexpr const char* kRegistrationLogHeader = "frame,status,good_matches,inliers,fallback";

/// Writes the log atomically. @throws Error on I/O failure (the old file is kept).
inline void write_registration_log(const std::filesystem::path& path, const RegistrationLog& log) {
  std::string s(kRegistrationLogHeader);
  s += '\n';
  char buf[160];
  for (const auto& r : log) {
    std::snprintf(buf, sizeof buf, ",%zu,%zu,", r.good_matches, r.inliers);
    s += std::to_string(r.frame);
    s += ',';
    s += r.status;
    s += buf;
    s += r.fallback;
    s += '\n';
  }
  write_file_atomic(path, s);
}

/// Reads a log written by write_registration_log.
/// @throws Error naming file, line, field and value for a wrong header, field count or number.
[[nodiscard]] inline RegistrationLog read_registration_log(const std::filesystem::path& path) {
  LineReader r(path);
  std::string_view line;
  if (!r.next(line) || trim(line) != kRegistrationLogHeader)
    throw make_error(r.where(), std::string("expected the header ") + kRegistrationLogHeader, std::string(line));
  RegistrationLog out;
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split(line, ',');
    if (f.size() != 5) throw make_error(r.where(), "expected 5 fields, found " + std::to_string(f.size()));
    RegistrationLogRow row;
    row.frame = parse_int(f[0], r.where("frame"));
    row.status = std::string(f[1]);
    if (row.status.empty()) throw make_error(r.where("status"), "empty status");
    const auto count = [&](std::string_view v, const char* name) {
      const auto n = parse_int(v, r.where(name));
      if (n < 0) throw make_error(r.where(name), "expected a count >= 0", std::string(v));
      return static_cast<std::size_t>(n);
    };
    row.good_matches = count(f[2], "good_matches");
    row.inliers = count(f[3], "inliers");
    row.fallback = std::string(f[4]);
    out.push_back(std::move(row));
  }
  return out;
}

}  // namespace geotrack::io
