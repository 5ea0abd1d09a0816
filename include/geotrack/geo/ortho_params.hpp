// SPDX-License-Identifier: MIT
/// @file Orthophoto parameter files: the text file `lng0 lat0 dlng dlat [skew_x skew_y]` and the
/// centre file `<loc>_center.txt` (`cx cy` of the cut-out in the large orthophoto, whose
/// parameters are an `ortho_parameters.txt` text file). Blank- or comma-separated.
#pragma once

#include <filesystem>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/geo/ortho.hpp"

namespace geotrack::geo {

namespace detail {
inline std::vector<double> read_numbers(const std::filesystem::path& path, const char* const* names, std::size_t max) {
  LineReader r(path);
  std::vector<double> v;
  std::string_view line;
  while (r.next(line)) {
    const auto t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    for (auto field : split_fields(t)) {
      if (field.empty()) continue;
      if (v.size() == max) throw make_error(r.where(), "more than " + value_text(max) + " values", field);
      const auto where = r.where(names[v.size()]);
      v.push_back(parse_double(field, where));
      if (!std::isfinite(v.back())) throw make_error(where, "value is not finite", field);
    }
  }
  return v;
}
}  // namespace detail

/// Reads `lng0 lat0 dlng dlat [skew_x skew_y]` (4 or 6 numbers; skews default to 0).
/// @throws Error naming the file for another count, a bad or a non-finite number.
[[nodiscard]] inline OrthoAffine read_ortho_text(const std::filesystem::path& path) {
  static constexpr const char* names[6] = {"lng0", "lat0", "dlng", "dlat", "skew_x", "skew_y"};
  const auto v = detail::read_numbers(path, names, 6);
  if (v.size() != 4 && v.size() != 6)
    throw make_error({path.string()},
                     "expected 4 or 6 values (lng0 lat0 dlng dlat [skew_x skew_y]), found " + value_text(v.size()));
  OrthoAffine a{v[0], v[1], v[2], v[3], 0, 0};
  if (v.size() == 6) a.skew_x = v[4], a.skew_y = v[5];
  return a;
}

/// Reads a centre file (`cx cy`, orthophoto px of the large orthophoto).
/// @throws Error naming the file when it does not hold exactly 2 numbers.
[[nodiscard]] inline Vec2 read_ortho_center(const std::filesystem::path& path) {
  static constexpr const char* names[2] = {"cx", "cy"};
  const auto v = detail::read_numbers(path, names, 2);
  if (v.size() != 2) throw make_error({path.string()}, "expected 2 values (cx cy), found " + value_text(v.size()));
  return {v[0], v[1]};
}

}  // namespace geotrack::geo
