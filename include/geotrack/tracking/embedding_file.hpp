// SPDX-License-Identifier: MIT
/// @file Appearance embeddings per detection as text: one row per detection,
/// `frame,index,v1,...,vD` (frame 1-based as in MOTChallenge files, index = the 0-based position
/// of the detection among that frame's rows of the detection file), for trackers with
/// appearance (Deep OC-SORT, TrackTrack; EmbeddingTable). The reader of a tracking type, so it lives here.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/tracking/embedding.hpp"

namespace geotrack::tracking {

/// Reads an embeddings file. Every row has the same number of values; the indices of a frame
/// must be 0, 1, ... in order. Blank lines and lines starting with '#' are skipped.
/// @returns embeddings by 0-based frame.
/// @throws Error naming the file, line and field for a malformed row.
[[nodiscard]] inline std::map<FrameIndex, tracking::Embeddings> read_embeddings(const std::filesystem::path& path) {
  std::map<FrameIndex, tracking::Embeddings> out;
  LineReader r(path);
  std::string_view line;
  std::size_t dim = 0;
  while (r.next(line)) {
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    const auto f = split(t, ',');
    if (f.size() < 3) throw make_error(r.where("row"), "expected frame,index,v1,...", t.substr(0, 40));
    const std::int64_t frame = parse_int(f[0], r.where("frame")), index = parse_int(f[1], r.where("index"));
    if (frame < 1) throw make_error(r.where("frame"), "frames are 1-based", f[0]);
    if (dim == 0) dim = f.size() - 2;
    if (f.size() - 2 != dim)
      throw make_error(r.where("values"), "expected " + std::to_string(dim) + " values like the first row",
                       std::to_string(f.size() - 2));
    tracking::Embeddings& e = out[frame - 1];
    e.dim = dim;
    if (index != static_cast<std::int64_t>(e.rows()))
      throw make_error(r.where("index"), "expected detection index " + std::to_string(e.rows()) + " of this frame",
                       f[1]);
    for (std::size_t k = 2; k < f.size(); ++k) {
      const double v = parse_double(f[k], r.where("v" + std::to_string(k - 1)));
      if (!std::isfinite(v)) throw make_error(r.where("v" + std::to_string(k - 1)), "not a finite number", f[k]);
      e.data.push_back(static_cast<float>(v));
    }
  }
  return out;
}

}  // namespace geotrack::tracking
