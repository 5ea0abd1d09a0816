// SPDX-License-Identifier: MIT
/// @file Timestamp-anomaly repair by recutting (geo-trax 1.1's footage tools): a clip whose
/// flight log has a timestamp gap, a timestamp going backwards or a frame-counter jump is split at
/// the anomaly, so that each piece has a consistent time base; the pieces are a cut list for
/// `geotrack cut` (1-based inclusive frames). Missing timestamps (no gap, just an empty field) are
/// repaired by io::interpolate_timestamps instead.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/clips.hpp"
#include "geotrack/wrangling/findings.hpp"

namespace geotrack::wrangling {

struct RecutOptions {
  std::int64_t min_frames = 30;  ///< pieces shorter than this are left out (frames, >= 1; default 30 = 1 s)
  bool zoom_changes = false;     ///< also split at zoom_change findings (default off: timestamps only)
};
inline void validate(const RecutOptions& o) {
  if (o.min_frames < 1) throw make_error({"", 0, "min_frames"}, "must be >= 1", value_text(o.min_frames));
}

/// One piece of a recut clip: the cut and why it ends.
struct RecutPiece {
  Cut cut;              ///< 1-based inclusive frames
  std::string ends_at;  ///< kind of the anomaly after the piece ("" for the clip's end)
};

/// Splits the log's frame range at every timestamp_gap, timestamp_backwards and frame_gap finding
/// (and zoom_change with `zoom_changes`): a finding between log frames p and r (0-based) ends a
/// piece at p and starts the next at r. Pieces shorter than min_frames are dropped. No anomaly:
/// one piece, the whole clip.
[[nodiscard]] inline std::vector<RecutPiece> recut_at_anomalies(const io::FlightLog& log, const Findings& findings,
                                                                const RecutOptions& o = {}) {
  validate(o);
  std::vector<RecutPiece> out;
  if (log.empty()) return out;
  std::int64_t start = log.front().frame;
  auto close = [&](std::int64_t last, const std::string& why) {
    if (last - start + 1 >= o.min_frames) out.push_back({{start + 1, last + 1, 0}, why});
  };
  std::vector<const Finding*> splits;
  for (const auto& f : findings)
    if (f.kind == "timestamp_gap" || f.kind == "timestamp_backwards" || f.kind == "frame_gap" ||
        (o.zoom_changes && f.kind == "zoom_change"))
      splits.push_back(&f);
  std::stable_sort(splits.begin(), splits.end(),
                   [](const Finding* a, const Finding* b) { return a->first_frame < b->first_frame; });
  for (const Finding* f : splits) {
    if (f->first_frame < start) continue;  // inside a piece already closed (overlapping findings)
    close(f->first_frame, f->kind);
    start = f->last_frame;
  }
  close(log.back().frame, "");
  return out;
}

/// Writes the pieces as a cut list (`start,end,rotation`, the anomaly as a comment).
inline void write_recut_list(const std::filesystem::path& path, const std::vector<RecutPiece>& pieces) {
  // The header on the first line (read_cut_list takes a header only there), the note as its comment.
  std::string s =
      "start,end,rotation  # clip recut at its flight-log timestamp anomalies (geotrack check-log --recut): pass to "
      "`geotrack cut`\n";
  for (const auto& p : pieces) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%lld,%lld,0%s%s\n", static_cast<long long>(p.cut.start),
                  static_cast<long long>(p.cut.end), p.ends_at.empty() ? "" : "  # ends before a ", p.ends_at.c_str());
    s += buf;
  }
  io::write_file_atomic(path, s);
}

}  // namespace geotrack::wrangling
