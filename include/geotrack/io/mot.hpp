// SPDX-License-Identifier: MIT
/// @file MOTChallenge text files: detections and tracks (`frame,id,x,y,w,h,score[,class[,extra]]`,
/// x, y top-left, comma or blank separated; 1-based frames in files, 0-based in memory), tracker
/// output in the tracker-golden-synth format, and per-frame 2x3 warp files (`frame a00 .. a12`).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/affine.hpp"
#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::io {

/// The rows of a MOTChallenge file, in file order, one column per field.
struct MotTable {
  std::vector<FrameIndex> frame;    ///< 0-based (file value - 1)
  std::vector<TrackId> id;          ///< -1 for detections
  std::vector<double> x, y, w, h;   ///< top-left corner and size (px)
  std::vector<double> score;        ///< column 7; 1 when absent
  std::vector<ClassId> class_id;    ///< column 8 when present and integral, else 0
  std::vector<std::int64_t> extra;  ///< column 9 when present (e.g. detection index), else -1

  [[nodiscard]] std::size_t size() const noexcept { return frame.size(); }
  [[nodiscard]] bool empty() const noexcept { return frame.empty(); }
  [[nodiscard]] Box box(std::size_t i) const { return Box::from_tlwh({x[i], y[i], w[i], h[i]}); }
  void push_back(FrameIndex k, TrackId i, const BoxTlwh& b, double s, ClassId c, std::int64_t e = -1) {
    frame.push_back(k), id.push_back(i), x.push_back(b.x), y.push_back(b.y), w.push_back(b.w), h.push_back(b.h);
    score.push_back(s), class_id.push_back(c), extra.push_back(e);
  }
};

/// Reads a MOTChallenge file. Blank lines and lines starting with '#' are skipped.
/// Values are kept as written (NaN, negative sizes, scores outside [0, 1] included); the tracker
/// decides what to do with them.
/// @throws Error naming file, line and field for fewer than 6 fields, a non-numeric field, a
/// frame number < 1, or an id, class or extra column that is not an integer in range (|id| and
/// |extra| <= 9e15, class within int32; a non-integral class reads as 0).
[[nodiscard]] inline MotTable read_mot(const std::filesystem::path& path) {
  LineReader in(path);
  MotTable t;
  std::string_view line;
  while (in.next(line)) {
    const std::string_view s = trim(line);
    if (s.empty() || s.front() == '#') continue;
    const auto f = split_fields(s);
    if (f.size() < 6) throw make_error(in.where("row"), "expected at least 6 fields", s);
    const std::int64_t frame = parse_int(f[0], in.where("frame"));
    if (frame < 1) throw make_error(in.where("frame"), "MOT frame numbers start at 1", f[0]);
    auto integer = [&](std::string_view v, const char* name) {
      const double d = parse_double(v, in.where(name));
      if (!(std::abs(d) <= 9e15)) throw make_error(in.where(name), "not an integer in range", v);
      return static_cast<std::int64_t>(d);  // truncates like the reference's int(float(v))
    };
    const TrackId id = integer(f[1], "id");
    const BoxTlwh b{parse_double(f[2], in.where("x")), parse_double(f[3], in.where("y")),
                    parse_double(f[4], in.where("w")), parse_double(f[5], in.where("h"))};
    const double score = f.size() > 6 ? parse_double(f[6], in.where("score")) : 1.0;
    ClassId cls = 0;
    if (f.size() > 7) {
      const double c = parse_double(f[7], in.where("class"));
      if (std::isfinite(c) && c == std::floor(c)) {
        if (std::abs(c) > std::numeric_limits<ClassId>::max())
          throw make_error(in.where("class"), "class id out of range", f[7]);
        cls = static_cast<ClassId>(c);
      }
    }
    const std::int64_t extra = f.size() > 8 ? integer(f[8], "extra") : -1;
    t.push_back(frame - 1, id, b, score, cls, extra);
  }
  return t;
}

/// Detections grouped by 0-based frame (ascending, also when the file's frames are out of
/// order), each frame's rows in file order.
[[nodiscard]] inline std::map<FrameIndex, Detections> detections_by_frame(const MotTable& t) {
  std::map<FrameIndex, Detections> out;
  for (std::size_t i = 0; i < t.size(); ++i) out[t.frame[i]].push_back({t.box(i), t.class_id[i], t.score[i]});
  return out;
}

/// One row of a tracker output file.
struct MotTrackRow {
  FrameIndex frame = 0;  ///< 0-based
  TrackId id = 0;
  Box box;  ///< centre, size (px)
  double score = 0;
  ClassId class_id = 0;
};

/// Writes `frame,id,x,y,w,h,score,class` (1-based frames, 4 decimals for the box, 6 for the
/// score), atomically. @throws Error on I/O failure.
inline void write_mot_tracks(const std::filesystem::path& path, std::span<const MotTrackRow> rows) {
  std::string s;
  s.reserve(rows.size() * 64);
  char buf[160];
  for (const MotTrackRow& r : rows) {
    const BoxTlwh b = r.box.tlwh();
    const int n =
        std::snprintf(buf, sizeof buf, "%lld,%lld,%.4f,%.4f,%.4f,%.4f,%.6f,%d\n", static_cast<long long>(r.frame + 1),
                      static_cast<long long>(r.id), b.x, b.y, b.w, b.h, r.score, static_cast<int>(r.class_id));
    s.append(buf, static_cast<std::size_t>(n));
  }
  write_file_atomic(path, s);
}

/// Reads a warp file: `frame a00 a01 a02 a10 a11 a12` per line (1-based frame, blank or comma
/// separated) -> 0-based frame -> warp. @throws Error on a malformed line, a value that is not
/// finite or a repeated frame.
[[nodiscard]] inline std::map<FrameIndex, Affine2> read_warps(const std::filesystem::path& path) {
  LineReader in(path);
  std::map<FrameIndex, Affine2> out;
  std::string_view line;
  while (in.next(line)) {
    const std::string_view s = trim(line);
    if (s.empty() || s.front() == '#') continue;
    const auto f = split_fields(s);
    if (f.size() != 7) throw make_error(in.where("row"), "expected 7 fields: frame a00 a01 a02 a10 a11 a12", s);
    const std::int64_t frame = parse_int(f[0], in.where("frame"));
    if (frame < 1) throw make_error(in.where("frame"), "frame numbers start at 1", f[0]);
    Affine2 a;
    for (int k = 0; k < 6; ++k) {
      a(k / 3, k % 3) = parse_double(f[static_cast<std::size_t>(k + 1)], in.where("a"));
      if (!std::isfinite(a(k / 3, k % 3)))
        throw make_error(in.where("a"), "value is not finite", f[static_cast<std::size_t>(k + 1)]);
    }
    if (!out.emplace(frame - 1, a).second) throw make_error(in.where("frame"), "repeated frame", f[0]);
  }
  return out;
}

/// Writes warps as `frame a00 a01 a02 a10 a11 a12` (1-based frames, `%.9g`), atomically.
inline void write_warps(const std::filesystem::path& path, const std::map<FrameIndex, Affine2>& warps) {
  std::string s;
  char buf[256];
  for (const auto& [k, a] : warps) {
    const int n = std::snprintf(buf, sizeof buf, "%lld %.9g %.9g %.9g %.9g %.9g %.9g\n", static_cast<long long>(k + 1),
                                a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2));
    s.append(buf, static_cast<std::size_t>(n));
  }
  write_file_atomic(path, s);
}

}  // namespace geotrack::io
