// SPDX-License-Identifier: MIT
/// @file MOTChallenge tracker output from a geo-trax track file (docs/exports.md, "MOTChallenge"),
/// what TrackEval and py-motmetrics read: `frame,id,bb_left,bb_top,bb_width,bb_height,conf,-1,-1,-1`,
/// frames 1-based (track files are 0-based), rows by frame then id, boxes in pixels of the video
/// frame (the raw box; the stabilised box of the reference frame as an option).
#pragma once

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <string>

#include "geotrack/core/tables.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/exports/dataset_input.hpp"

namespace geotrack::exports {

struct MotExportOptions {
  bool stabilized = false;  ///< write the stabilised box (reference-frame px) instead of the raw one; default off
  bool skip_interpolated = false;  ///< leave out rows the track file marks interpolated; default off (kept)
  int decimals = 2;                ///< decimals of the box (px), 0..9; default 2
};

/// Writes the MOTChallenge file. Rows with a non-finite box are left out (counted).
/// @throws Error for invalid options or an I/O failure (nothing is left at `out` then).
[[nodiscard]] inline ExportReport write_mot_from_tracks(const TrackTable& t, const std::filesystem::path& out,
                                                        const MotExportOptions& o = {}) {
  if (o.decimals < 0 || o.decimals > 9)
    throw make_error({"", 0, "decimals"}, "must be in 0..9", std::to_string(o.decimals));
  ExportReport rep;
  rep.rows = t.size();
  if (t.empty()) rep.status = Status::empty_input;
  std::vector<std::size_t> order(t.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return t.frame[a] != t.frame[b] ? t.frame[a] < t.frame[b] : t.id[a] < t.id[b];
  });
  io::AtomicWriter w(out);
  std::string s;
  std::vector<TrackId> ids;
  for (const std::size_t i : order) {
    if (o.skip_interpolated && t.interpolated[i]) continue;
    const Box b = o.stabilized ? t.stabilized_box(i) : t.box(i);
    if (!(std::isfinite(b.cx) && std::isfinite(b.cy) && std::isfinite(b.w) && std::isfinite(b.h))) {
      ++rep.skipped_rows;
      continue;
    }
    const auto tl = b.tlwh();
    append_int(s, t.frame[i] + 1), s += ',', append_int(s, t.id[i]), s += ',';
    append_fixed(s, tl.x, o.decimals), s += ',', append_fixed(s, tl.y, o.decimals), s += ',';
    append_fixed(s, tl.w, o.decimals), s += ',', append_fixed(s, tl.h, o.decimals), s += ',';
    append_fixed(s, std::isfinite(t.score[i]) ? t.score[i] : 1.0, 4), s += ",-1,-1,-1\n";
    ids.push_back(t.id[i]);
    ++rep.written;
    if (s.size() > (1u << 20)) w.stream().write(s.data(), static_cast<std::streamsize>(s.size())), s.clear();
  }
  w.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
  w.commit();
  std::sort(ids.begin(), ids.end());
  rep.vehicles = static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
  rep.files.push_back(out);
  return rep;
}

}  // namespace geotrack::exports
