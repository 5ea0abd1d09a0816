// SPDX-License-Identifier: MIT
/// @file The small files the geotrack program reads itself (not through a library reader): the
/// probe-vehicle reference CSV of `compare-probe` (batch manifests and the registration
/// and tracker key files are read by geotrack/app/batch_inputs.hpp, app/register.hpp and
/// app/track.hpp). In a header so that the fuzz harnesses (tests/fuzz/) reach it too.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::cli {

/// Reference CSV with a header naming `x`, `y` (local CRS, m) and `speed` (km/h) columns
/// (Local_X / Local_Y / Vehicle_Speed are accepted too). @throws Error naming file, line and column.
inline void read_probe_reference(const std::string& path, std::vector<Vec2>& p, std::vector<double>& v) {
  io::LineReader r(path);
  std::string_view line;
  if (!r.next(line)) throw make_error({path}, "empty reference CSV");
  const auto h = io::split(line, ',');
  auto col = [&](std::initializer_list<std::string_view> names) {
    for (std::size_t i = 0; i < h.size(); ++i)
      for (auto n : names)
        if (h[i] == n) return i;
    throw make_error(r.where(std::string(*names.begin())), "reference CSV header lacks the column", line);
  };
  const std::size_t cx = col({"x", "Local_X"}), cy = col({"y", "Local_Y"}), cv = col({"speed", "Vehicle_Speed"});
  while (r.next(line)) {
    if (io::trim(line).empty()) continue;
    const auto f = io::split(line, ',');
    if (f.size() != h.size()) throw make_error(r.where(), "field count differs from the header");
    p.emplace_back(io::parse_double(f[cx], r.where("x")), io::parse_double(f[cy], r.where("y")));
    v.push_back(io::parse_double(f[cv], r.where("speed")));
  }
}

}  // namespace geotrack::cli
