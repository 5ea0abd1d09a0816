// SPDX-License-Identifier: MIT
/// @file Gap interpolation (as geo-trax fills gaps): within a track, frame gaps of at
/// most `max_gap_frames` missing frames are filled by linear interpolation of every column
/// (confidence too); filled rows are flagged and the table ends in (id, frame) order.
#pragma once

#include "geotrack/core/tables.hpp"

namespace geotrack::traffic {

struct InterpolationOptions {
  std::int64_t max_gap_frames = 30;  ///< longest gap filled (missing frames), >= 1 (tracker track_buffer)
};
inline void validate(const InterpolationOptions& o) {
  if (o.max_gap_frames < 1) throw make_error({"", 0, "max_gap_frames"}, "must be >= 1", value_text(o.max_gap_frames));
}

/// Fills the gaps; sets `has_interpolated_column`. Rows already flagged stay flagged.
/// @returns the number of rows added.
inline std::size_t interpolate_gaps(TrackTable& t, const InterpolationOptions& o = {}) {
  validate(o);
  t.sort_id_frame();
  TrackTable out;
  out.reserve(t.size());
  std::size_t added = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i > 0 && t.id[i] == t.id[i - 1]) {
      const FrameIndex gap = t.frame[i] - t.frame[i - 1] - 1;
      if (gap >= 1 && gap <= o.max_gap_frames) {
        const TrackRow a = t.row(i - 1), b = t.row(i);
        for (FrameIndex k = 1; k <= gap; ++k) {
          const double u = static_cast<double>(k) / static_cast<double>(gap + 1);
          auto lerp = [u](double p, double q) { return p + (q - p) * u; };
          TrackRow r = a;
          r.frame = a.frame + k;
          r.box = {lerp(a.box.cx, b.box.cx), lerp(a.box.cy, b.box.cy), lerp(a.box.w, b.box.w), lerp(a.box.h, b.box.h)};
          r.stabilized = {lerp(a.stabilized.cx, b.stabilized.cx), lerp(a.stabilized.cy, b.stabilized.cy),
                          lerp(a.stabilized.w, b.stabilized.w), lerp(a.stabilized.h, b.stabilized.h)};
          r.score = lerp(a.score, b.score);
          r.length_px = lerp(a.length_px, b.length_px);
          r.width_px = lerp(a.width_px, b.width_px);
          r.interpolated = true;
          out.push_back(r);
          ++added;
        }
      }
    }
    out.push_back(t.row(i));
  }
  out.has_interpolated_column = true;
  t = std::move(out);
  return added;
}

}  // namespace geotrack::traffic
