// SPDX-License-Identifier: MIT
/// @file The registration error file `<video>_reg_sigma.txt` written by `geotrack extract`: one line
/// `frame sigma_px` per registered frame (0-based frame, the registration's own estimate of the
/// per-axis sd of the mapped frame corners, RegistrationReport::error_px); frames without an
/// estimate are left out. Read by `georeference --uncertainty` (docs/uncertainty.md).
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::io {

/// Writes the file atomically (frames in increasing order, values with 17 significant digits).
inline void write_reg_sigma(const std::filesystem::path& path, const std::map<FrameIndex, double>& sigma_px) {
  AtomicWriter w(path);
  for (const auto& [k, s] : sigma_px)
    if (std::isfinite(s)) w.stream() << k << ' ' << python_repr(s) << '\n';
  w.commit();
}

/// Reads the file. @throws Error naming file, line and field for a line without two fields, a bad
/// number, a negative frame or sd, or a frame listed twice.
[[nodiscard]] inline std::map<FrameIndex, double> read_reg_sigma(const std::filesystem::path& path) {
  LineReader r(path);
  std::map<FrameIndex, double> out;
  std::string_view line;
  while (r.next(line)) {
    if (trim(line).empty() || trim(line).front() == '#') continue;
    const auto f = split_fields(line);
    if (f.size() != 2) throw make_error(r.where(), "expected 2 fields (frame sigma_px), found " + value_text(f.size()));
    const FrameIndex k = parse_int(f[0], r.where("frame"));
    const double s = parse_double(f[1], r.where("sigma_px"));
    if (k < 0) throw make_error(r.where("frame"), "negative frame index", f[0]);
    if (!(s >= 0)) throw make_error(r.where("sigma_px"), "must be >= 0", f[1]);
    if (!out.emplace(k, s).second) throw make_error(r.where("frame"), "frame listed twice", f[0]);
  }
  return out;
}

}  // namespace geotrack::io
