// SPDX-License-Identifier: MIT
/// @file The geo-trax track file `<video>.txt`: `frame, id, xc, yc, w, h, xc_s, yc_s, w_s, h_s,
/// class, conf, len_px, wid_px[, is_interp]`, comma-separated, `%g` of float32 values, `nan` for
/// NaN, as geo-trax writes it.
#pragma once

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <limits>
#include <string>

#include "geotrack/core/numeric.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::io {

inline constexpr const char* kTrackColumns[15] = {"frame", "id",   "xc",     "yc",     "w",
                                                  "h",     "xc_s", "yc_s",   "w_s",    "h_s",
                                                  "class", "conf", "len_px", "wid_px", "is_interp"};

/// Parses the text of a track file (`label` names it in errors). Blank lines are skipped.
/// @throws Error with file and line for a row that does not have 14 or 15 fields, a row whose
/// field count differs from the first row's, a non-numeric field (naming the column), a negative
/// frame, or a last line cut short (no final newline and too few fields).
[[nodiscard]] inline TrackTable parse_tracks(std::string label, std::string text) {
  TrackTable t;
  t.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1);
  LineReader r(std::move(label), std::move(text));
  std::string_view line;
  std::size_t ncols = 0;
  std::string_view f[16];
  double v[15];
  auto integral = [](double x) { return x == std::floor(x) && std::abs(x) <= 9e15; };
  constexpr double kMaxClass = std::numeric_limits<ClassId>::max();
  while (r.next(line)) {
    {  // fast path: numbers separated by single commas; anything else goes the checked way below
      const char* q = line.data();
      const char* const le = q + line.size();
      std::size_t n = 0;
      bool ok = !line.empty();
      while (ok) {
        const auto [ptr, ec] = std::from_chars(q, le, v[n]);
        ok = ec == std::errc();
        ++n;
        if (!ok || ptr == le) break;
        ok = *ptr == ',' && n < 15;
        q = ptr + 1;
      }
      if (ok && (n == 14 || n == 15) && (ncols == 0 || n == ncols) && integral(v[0]) && v[0] >= 0 && integral(v[1]) &&
          integral(v[10]) && std::abs(v[10]) <= kMaxClass && (n == 14 || integral(v[14]))) {
        ncols = n;
        t.frame.push_back(static_cast<FrameIndex>(v[0]));
        t.id.push_back(static_cast<TrackId>(v[1]));
        t.cx.push_back(v[2]), t.cy.push_back(v[3]), t.w.push_back(v[4]), t.h.push_back(v[5]);
        t.cx_s.push_back(v[6]), t.cy_s.push_back(v[7]), t.w_s.push_back(v[8]), t.h_s.push_back(v[9]);
        t.class_id.push_back(static_cast<ClassId>(v[10]));
        t.score.push_back(v[11]), t.length_px.push_back(v[12]), t.width_px.push_back(v[13]);
        t.interpolated.push_back(n == 15 && v[14] != 0 ? 1 : 0);
        continue;
      }
    }
    if (trim(line).empty()) continue;
    std::size_t n = 0, start = 0;
    while (true) {
      const std::size_t p = line.find(',', start);
      if (n < 16) f[n] = line.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start);
      ++n;
      if (p == std::string_view::npos) break;
      start = p + 1;
    }
    if (n != 14 && n != 15) {
      std::string what = "expected 14 or 15 comma-separated values (" + std::string(kTrackColumns[0]);
      for (int i = 1; i < 14; ++i) what += std::string(", ") + kTrackColumns[i];
      what += "[, is_interp]), found " + std::to_string(n);
      if (n < 14 && r.ends_without_newline()) what += " (truncated file?)";
      throw make_error(r.where(), what);
    }
    if (ncols == 0)
      ncols = n;
    else if (n != ncols)
      throw make_error(r.where(), "row has " + value_text(n) + " values, the first row had " + value_text(ncols));
    for (std::size_t i = 0; i < n; ++i) {
      std::string_view s = f[i];
      const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v[i]);
      if (ec != std::errc() || ptr != s.data() + s.size())
        v[i] = parse_double(s, r.where(kTrackColumns[i]));  // trims, errors
    }
    auto as_int = [&](std::size_t i) {
      if (!std::isfinite(v[i]) || v[i] != std::floor(v[i]) || std::abs(v[i]) > 9e15)
        throw make_error(r.where(kTrackColumns[i]), "not an integer", trim(f[i]));
      return static_cast<std::int64_t>(v[i]);
    };
    const FrameIndex frame = as_int(0);
    if (frame < 0) throw make_error(r.where("frame"), "negative frame index", trim(f[0]));
    t.frame.push_back(frame);
    t.id.push_back(as_int(1));
    t.cx.push_back(v[2]), t.cy.push_back(v[3]), t.w.push_back(v[4]), t.h.push_back(v[5]);
    t.cx_s.push_back(v[6]), t.cy_s.push_back(v[7]), t.w_s.push_back(v[8]), t.h_s.push_back(v[9]);
    const std::int64_t cls = as_int(10);
    if (std::abs(cls) > static_cast<std::int64_t>(kMaxClass))
      throw make_error(r.where("class"), "class id out of range", trim(f[10]));
    t.class_id.push_back(static_cast<ClassId>(cls));
    t.score.push_back(v[11]), t.length_px.push_back(v[12]), t.width_px.push_back(v[13]);
    t.interpolated.push_back(n == 15 && as_int(14) != 0 ? 1 : 0);
  }
  t.has_interpolated_column = ncols == 15;
  return t;
}

/// Reads a track file. @throws Error as parse_tracks, or when the file cannot be read.
[[nodiscard]] inline TrackTable read_tracks(const std::filesystem::path& path) {
  return parse_tracks(path.string(), read_file(path));
}

/// Formats the table as a track file (`%g` of float32, 15 columns when has_interpolated_column).
[[nodiscard]] inline std::string format_tracks(const TrackTable& t) {
  std::string s;
  s.reserve(t.size() * 110);
  for (std::size_t i = 0; i < t.size(); ++i) {
    s += std::to_string(t.frame[i]) + ',' + std::to_string(t.id[i]);
    for (double x : {t.cx[i], t.cy[i], t.w[i], t.h[i], t.cx_s[i], t.cy_s[i], t.w_s[i], t.h_s[i]})
      s += ',' + format_g_float32(x);
    s += ',' + std::to_string(t.class_id[i]) + ',' + format_g_float32(t.score[i]) + ',' +
         format_g_float32(t.length_px[i]) + ',' + format_g_float32(t.width_px[i]);
    if (t.has_interpolated_column) s += t.interpolated[i] ? ",1" : ",0";
    s += '\n';
  }
  return s;
}

/// Writes a track file atomically.
inline void write_tracks(const std::filesystem::path& path, const TrackTable& t) {
  write_file_atomic(path, format_tracks(t));
}

}  // namespace geotrack::io
