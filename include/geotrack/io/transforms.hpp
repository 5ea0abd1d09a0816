// SPDX-License-Identifier: MIT
/// @file The geo-trax homography files: `<video>_vid_transf.txt` (one `frame,h11,...,h33` row per
/// frame, current -> reference, `%.16g`) and `<video>_geo_transf.txt` (one row of 9 values,
/// H_ref->ortho, `%.20g`), as geo-trax and stabilo write them.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::io {

/// Per-frame homographies ref_from_cur keyed by 0-based frame index.
using FrameHomographies = std::map<FrameIndex, Homography>;

namespace detail {
inline Homography parse_nine(const std::vector<std::string_view>& f, std::size_t first, const LineReader& r) {
  static constexpr const char* names[9] = {"h11", "h12", "h13", "h21", "h22", "h23", "h31", "h32", "h33"};
  Homography h;
  for (int i = 0; i < 9; ++i) h(i / 3, i % 3) = parse_double(f[first + static_cast<std::size_t>(i)], r.where(names[i]));
  return h;
}
}  // namespace detail

/// Reads a `_vid_transf.txt` file. Blank lines are skipped.
/// @throws Error naming file and line for a row without exactly 10 fields, a bad number, a
/// negative or repeated frame.
[[nodiscard]] inline FrameHomographies read_vid_transf(const std::filesystem::path& path) {
  LineReader r(path);
  FrameHomographies out;
  std::string_view line;
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split(line, ',');
    if (f.size() != 10)
      throw make_error(r.where(),
                       "expected 10 comma-separated values (frame, h11..h33), found " + std::to_string(f.size()));
    const FrameIndex k = parse_int(f[0], r.where("frame"));
    if (k < 0) throw make_error(r.where("frame"), "negative frame index", f[0]);
    if (out.count(k)) throw make_error(r.where("frame"), "frame listed twice", f[0]);
    out.emplace(k, detail::parse_nine(f, 1, r));
  }
  return out;
}

/// Formats one `_vid_transf.txt` row (no newline).
[[nodiscard]] inline std::string format_vid_transf_row(FrameIndex k, const Homography& ref_from_cur) {
  // Appended piece by piece: `s += "," + format_g(...)` made GCC 12 report a false
  // -Wstringop-overflow at -O3 (the Release build of the benchmarks).
  std::string s = std::to_string(k);
  for (int i = 0; i < 9; ++i) {
    s.push_back(',');
    s.append(format_g(ref_from_cur(i / 3, i % 3), 16));
  }
  return s;
}

/// Writes a `_vid_transf.txt` file atomically, rows in frame order.
inline void write_vid_transf(const std::filesystem::path& path, const FrameHomographies& hs) {
  AtomicWriter w(path);
  for (const auto& [k, h] : hs) w.stream() << format_vid_transf_row(k, h) << '\n';
  w.commit();
}

/// Reads a `_geo_transf.txt` file: 9 numbers (comma- or blank-separated, on one or more lines).
/// @throws Error when the file does not hold exactly 9 finite numbers.
[[nodiscard]] inline Homography read_geo_transf(const std::filesystem::path& path) {
  LineReader r(path);
  std::vector<double> v;
  std::string_view line;
  while (r.next(line)) {
    for (auto field : split_fields(line)) {
      if (field.empty()) continue;
      if (v.size() == 9) throw make_error(r.where(), "more than 9 values in a homography file", field);
      // The field's name h11 .. h33 (built without string concatenation: GCC 12 -O3 -Wrestrict).
      const char name[4] = {'h', static_cast<char>('1' + v.size() / 3), static_cast<char>('1' + v.size() % 3), '\0'};
      const auto where = r.where(name);
      v.push_back(parse_double(field, where));
      if (!std::isfinite(v.back())) throw make_error(where, "value is not finite", field);
    }
  }
  if (v.size() != 9)
    throw make_error({path.string()}, "expected 9 values (a 3x3 homography), found " + value_text(v.size()));
  Homography h;
  for (int i = 0; i < 9; ++i) h(i / 3, i % 3) = v[static_cast<std::size_t>(i)];
  return h;
}

/// Writes a `_geo_transf.txt` file atomically (one row, `%.20g`).
inline void write_geo_transf(const std::filesystem::path& path, const Homography& ortho_from_ref) {
  std::string s;
  for (int i = 0; i < 9; ++i) {
    if (i) s.push_back(',');
    s.append(format_g(ortho_from_ref(i / 3, i % 3), 20));
  }
  s.push_back('\n');
  write_file_atomic(path, s);
}

}  // namespace geotrack::io
