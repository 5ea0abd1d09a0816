// SPDX-License-Identifier: MIT
/// @file Box files: YOLO normalised labels (`class xc yc w h [conf]`, one object per line) and
/// pixel box lists (`xc yc w h`), the formats of the Songdo scenes and of per-frame detections.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "geotrack/core/tables.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::io {

/// Reads a YOLO label file and converts to pixels with the image size.
/// Lines: `class xc yc w h [conf]` (blank- or comma-separated; a missing conf reads as 1).
/// @throws Error naming file, line and field for a malformed line, a non-finite value or a box
/// whose pixel coordinates overflow (a huge normalised value times the image size).
[[nodiscard]] inline Detections read_yolo_labels(const std::filesystem::path& path, double image_w, double image_h) {
  LineReader r(path);
  Detections out;
  std::string_view line;
  static constexpr const char* names[6] = {"class", "xc", "yc", "w", "h", "conf"};
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split_fields(line);
    if (f.size() != 5 && f.size() != 6)
      throw make_error(r.where(), "expected 5 or 6 fields (class xc yc w h [conf]), found " + value_text(f.size()));
    double v[6] = {0, 0, 0, 0, 0, 1};
    const auto cls = parse_int(f[0], r.where(names[0]));
    for (std::size_t i = 1; i < f.size(); ++i) {
      v[i] = parse_double(f[i], r.where(names[i]));
      if (!std::isfinite(v[i])) throw make_error(r.where(names[i]), "value is not finite", f[i]);
    }
    const Box b = Box::from_yolo({v[1], v[2], v[3], v[4]}, image_w, image_h);
    if (!b.is_finite()) throw make_error(r.where(), "box out of range (its pixel coordinates are not finite)", line);
    if (cls < std::numeric_limits<ClassId>::min() || cls > std::numeric_limits<ClassId>::max())
      throw make_error(r.where(names[0]), "class id out of range", f[0]);
    out.push_back({b, static_cast<ClassId>(cls), v[5]});
  }
  return out;
}

/// Reads a pixel box file: `xc yc w h` per line (blank- or comma-separated).
/// @throws Error naming file, line and field for a malformed line or a non-finite value.
[[nodiscard]] inline std::vector<Box> read_pixel_boxes(const std::filesystem::path& path) {
  LineReader r(path);
  std::vector<Box> out;
  std::string_view line;
  static constexpr const char* names[4] = {"xc", "yc", "w", "h"};
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split_fields(line);
    if (f.size() != 4) throw make_error(r.where(), "expected 4 fields (xc yc w h), found " + value_text(f.size()));
    double v[4];
    for (std::size_t i = 0; i < 4; ++i) {
      v[i] = parse_double(f[i], r.where(names[i]));
      if (!std::isfinite(v[i])) throw make_error(r.where(names[i]), "value is not finite", f[i]);
    }
    out.push_back({v[0], v[1], v[2], v[3]});
  }
  return out;
}

/// Writes detections as a YOLO label file atomically (`%.6f`, conf written when `with_conf`).
/// Values of any magnitude are written whole (a fixed buffer would cut `%.6f` of 1e300).
inline void write_yolo_labels(const std::filesystem::path& path, const Detections& dets, double image_w, double image_h,
                              bool with_conf = false) {
  AtomicWriter w(path);
  std::string line;
  auto fixed = [&line](double v) {
    const int n = std::snprintf(nullptr, 0, " %.6f", v);
    const std::size_t at = line.size();
    line.resize(at + static_cast<std::size_t>(n) + 1);
    std::snprintf(line.data() + at, static_cast<std::size_t>(n) + 1, " %.6f", v);
    line.resize(at + static_cast<std::size_t>(n));
  };
  for (const auto& d : dets) {
    const auto y = d.box.yolo(image_w, image_h);
    line = std::to_string(d.class_id);
    for (double v : {y.xc, y.yc, y.w, y.h}) fixed(v);
    if (with_conf) fixed(d.score);
    w.stream() << line << '\n';
  }
  w.commit();
}

}  // namespace geotrack::io
