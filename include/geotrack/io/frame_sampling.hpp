// SPDX-License-Identifier: MIT
/// @file Choosing video frames for annotation: eligible frames (the start and end of each clip
/// skipped, flight-log field ranges such as `rel_alt=80:150`), then a global random sample over all
/// videos or a balanced one (equal shares per video). Deterministic for a seed on every platform
/// (std::mt19937_64 words and our own Fisher-Yates draw, no std::uniform_int_distribution).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/flight_log.hpp"

namespace geotrack::io {

/// A range filter on a numeric flight-log field: lo <= value <= hi (open ends allowed).
struct LogFieldFilter {
  std::string field;                                     ///< e.g. "rel_alt"
  double lo = -std::numeric_limits<double>::infinity();  ///< inclusive lower bound
  double hi = std::numeric_limits<double>::infinity();   ///< inclusive upper bound
};

/// The numeric flight-log fields a filter can name.
inline const std::vector<std::string>& filterable_log_fields() {
  static const std::vector<std::string> f = {"rel_alt", "abs_alt", "latitude",  "longitude", "iso",      "fnum",
                                             "ev",      "ct",      "focal_len", "gb_yaw",    "gb_pitch", "gb_roll"};
  return f;
}

/// The value of a numeric field of a record (nullopt when missing or unknown field).
[[nodiscard]] inline std::optional<double> log_field(const FlightLogRecord& r, const std::string& f) {
  if (f == "rel_alt") return r.rel_alt;
  if (f == "abs_alt") return r.abs_alt;
  if (f == "latitude") return r.latitude;
  if (f == "longitude") return r.longitude;
  if (f == "iso") return r.iso;
  if (f == "fnum") return r.fnum;
  if (f == "ev") return r.ev;
  if (f == "ct") return r.ct;
  if (f == "focal_len") return r.focal_len;
  if (f == "gb_yaw") return r.gb_yaw;
  if (f == "gb_pitch") return r.gb_pitch;
  if (f == "gb_roll") return r.gb_roll;
  return std::nullopt;
}

/// Parses `field=lo:hi` (`lo` or `hi` may be empty: an open end).
/// @throws Error naming `--filter` and the text for an unknown field or a malformed range.
[[nodiscard]] inline LogFieldFilter parse_log_filter(const std::string& s) {
  const SourceLocation where{"", 0, "--filter"};
  const auto eq = s.find('=');
  const auto colon = s.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos)
    throw make_error(where, "expected field=lo:hi (either bound may be empty), e.g. rel_alt=80:150", s);
  LogFieldFilter f;
  f.field = std::string(trim(std::string_view(s).substr(0, eq)));
  const auto& known = filterable_log_fields();
  if (std::find(known.begin(), known.end(), f.field) == known.end()) {
    std::string k;
    for (const auto& n : known) k += (k.empty() ? "" : ", ") + n;
    throw make_error(where, "unknown flight-log field (known: " + k + ")", f.field);
  }
  const auto lo = trim(std::string_view(s).substr(eq + 1, colon - eq - 1));
  const auto hi = trim(std::string_view(s).substr(colon + 1));
  if (!lo.empty()) f.lo = parse_double(lo, where);
  if (!hi.empty()) f.hi = parse_double(hi, where);
  if (!(f.lo <= f.hi)) throw make_error(where, "lower bound above upper bound", s);
  return f;
}

/// What makes a frame of one video eligible.
struct EligibilityOptions {
  double skip_start_s = 0;              ///< seconds skipped at the clip's start, >= 0; default 0
  double skip_end_s = 0;                ///< seconds skipped at the clip's end, >= 0; default 0
  std::vector<LogFieldFilter> filters;  ///< every filter must hold (a frame without a log row fails)
};

/// The eligible 0-based frames of a video of `frame_count` frames at `fps`, given its flight log
/// (indexed by `frame`; may be empty when there are no filters).
/// @throws Error when filters are given without a log, or for negative skips.
[[nodiscard]] inline std::vector<FrameIndex> eligible_frames(FrameIndex frame_count, double fps, const FlightLog& log,
                                                             const EligibilityOptions& o,
                                                             const std::string& video = {}) {
  if (o.skip_start_s < 0 || o.skip_end_s < 0)
    throw make_error({video, 0, o.skip_start_s < 0 ? "--skip-start" : "--skip-end"}, "must be >= 0");
  if (!o.filters.empty() && log.empty())
    throw make_error({video, 0, "--filter"},
                     "flight-log filters need a flight log (give --log, or put <stem>_flightlog.csv beside the video)");
  const auto first = static_cast<FrameIndex>(std::ceil(o.skip_start_s * fps - 1e-9));
  const auto last = frame_count - 1 - static_cast<FrameIndex>(std::ceil(o.skip_end_s * fps - 1e-9));
  std::vector<const FlightLogRecord*> by_frame;
  if (!o.filters.empty()) {
    by_frame.assign(static_cast<std::size_t>(std::max<FrameIndex>(frame_count, 0)), nullptr);
    for (const auto& r : log)
      if (r.frame >= 0 && r.frame < frame_count) by_frame[static_cast<std::size_t>(r.frame)] = &r;
  }
  std::vector<FrameIndex> out;
  for (FrameIndex k = std::max<FrameIndex>(first, 0); k <= last; ++k) {
    bool ok = true;
    for (const auto& f : o.filters) {
      const auto* r = by_frame[static_cast<std::size_t>(k)];
      const auto v = r ? log_field(*r, f.field) : std::nullopt;
      if (!v || *v < f.lo || *v > f.hi) {
        ok = false;
        break;
      }
    }
    if (ok) out.push_back(k);
  }
  return out;
}

/// A uniform integer in [0, n) from mt19937_64 words (rejection sampling: no modulo bias).
[[nodiscard]] inline std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
  std::uint64_t x;
  do x = rng();
  while (x >= limit);
  return x % n;
}

/// `k` distinct items of `v` (partial Fisher-Yates), in draw order.
template <class T>
[[nodiscard]] std::vector<T> draw_without_replacement(std::vector<T> v, std::size_t k, std::mt19937_64& rng) {
  k = std::min(k, v.size());
  for (std::size_t i = 0; i < k; ++i) std::swap(v[i], v[i + uniform_below(rng, v.size() - i)]);
  v.resize(k);
  return v;
}

/// A sampled frame: the video's index in the input list and its 0-based frame.
struct SampledFrame {
  std::size_t video = 0;
  FrameIndex frame = 0;
  friend bool operator<(const SampledFrame& a, const SampledFrame& b) {
    return a.video != b.video ? a.video < b.video : a.frame < b.frame;
  }
};

enum class SamplingMode { random, balanced };

/// Chooses `count` frames from the eligible frames of each video: `random` draws uniformly over all
/// of them; `balanced` gives each video an equal share (the remainder to the first videos; a video
/// with too few frames gives its shortfall to the others). Fewer when fewer are eligible. Sorted by
/// video then frame.
[[nodiscard]] inline std::vector<SampledFrame> sample_frames(const std::vector<std::vector<FrameIndex>>& eligible,
                                                             std::size_t count, SamplingMode mode, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<SampledFrame> out;
  if (mode == SamplingMode::random) {
    std::vector<SampledFrame> all;
    for (std::size_t v = 0; v < eligible.size(); ++v)
      for (const auto k : eligible[v]) all.push_back({v, k});
    out = draw_without_replacement(std::move(all), count, rng);
  } else {
    std::vector<std::size_t> quota(eligible.size(), 0);
    std::size_t left = count;
    for (;;) {  // water-filling: equal shares among the videos that still have frames
      std::vector<std::size_t> open;
      for (std::size_t v = 0; v < eligible.size(); ++v)
        if (quota[v] < eligible[v].size()) open.push_back(v);
      if (open.empty() || left == 0) break;
      const std::size_t share = std::max<std::size_t>(1, left / open.size());
      for (const auto v : open) {
        if (left == 0) break;
        const std::size_t add = std::min({share, eligible[v].size() - quota[v], left});
        quota[v] += add, left -= add;
      }
    }
    for (std::size_t v = 0; v < eligible.size(); ++v)
      for (const auto k : draw_without_replacement(eligible[v], quota[v], rng)) out.push_back({v, k});
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace geotrack::io
