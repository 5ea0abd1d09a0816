// SPDX-License-Identifier: MIT
/// @file How `geotrack extract` checkpoints and resumes (docs/cluster.md): the checkpoint folder
/// of a video, the fingerprints that a checkpoint must match (inputs, configuration, version), and
/// the source adapter that remembers each frame's timestamp and the frames skipped before it, so
/// that a checkpoint taken after frame k records exactly the input position after k.
#pragma once

#include <deque>
#include <mutex>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/md5.hpp"
#include "geotrack/pipeline/checkpoint.hpp"
#include "geotrack/pipeline/ffmpeg_source.hpp"
#include "geotrack/pipeline/video.hpp"
#include "geotrack/app/outputs.hpp"
#include "geotrack/app/config.hpp"

namespace geotrack::app {

/// `<out>/<stem>.checkpoint/`: removed once the outputs are written.
[[nodiscard]] inline std::filesystem::path checkpoint_dir(const OutputPaths& out) {
  return out.dir / (out.stem + ".checkpoint");
}

/// The configuration's part of a checkpoint's key: every setting that changes extract's outputs
/// (frame range, extraction, stabilisation, tracking, detection), not those that do not (the
/// checkpoint interval, output naming, georeferencing and visualisation settings).
[[nodiscard]] inline std::string extraction_fingerprint(const PipelineConfig& c) {
  PipelineConfig k = c;
  k.output = {}, k.visualization = {}, k.georef = {};
  k.extraction.checkpoint_every = 0;
  k.source.clear();
  Md5 h;
  h.update(to_yaml(k));
  return h.hex();
}

/// Passes a source's frames on unchanged, remembering each frame's timestamp and the frames the
/// source skipped before it (FfmpegVideoSource), so that the checkpoint hook can name the exact
/// input position after a frame. Runs on the pipeline's thread; `colour_of` may be called from the
/// detection thread too (PipelineOptions::detect_ahead), for a frame passed on and not settled.
template <pipeline::FrameSource TSource>
class TapSource {
 public:
  explicit TapSource(TSource& s) : s_(s) {}
  [[nodiscard]] bool next(pipeline::VideoFrame& f) {
    if (!s_.next(f)) return false;
    std::lock_guard lock(mutex_);
    seen_.push_back({f.index, f.pts, std::move(f.skipped), f.colour});
    f.skipped.clear();
    return true;
  }
  [[nodiscard]] pipeline::VideoInfo info() const { return s_.info(); }
  [[nodiscard]] double decode_ms() const {
    if constexpr (requires { s_.decode_ms(); })
      return s_.decode_ms();
    else
      return 0.0;
  }

  /// The decoder's picture of a frame passed on and not yet settled, when it was decoded to its
  /// luma plane (else null).
  [[nodiscard]] const pipeline::ColourPicture* colour_of(FrameIndex k) const {
    std::lock_guard lock(mutex_);
    for (const auto& r : seen_)
      if (r.index == k) return r.colour.get();
    return nullptr;
  }

  /// Settles every frame up to `k` (a checkpoint after frame k): their skipped frames join
  /// `issues`; returns k's timestamp.
  std::int64_t settle(FrameIndex k, std::vector<pipeline::FrameIssue>& issues) {
    std::int64_t pts = std::numeric_limits<std::int64_t>::min();
    std::lock_guard lock(mutex_);
    while (!seen_.empty() && seen_.front().index <= k) {
      auto& r = seen_.front();
      issues.insert(issues.end(), r.skipped.begin(), r.skipped.end());
      if (r.index == k) pts = r.pts;
      seen_.pop_front();
    }
    return pts;
  }

 private:
  struct Seen {
    FrameIndex index;
    std::int64_t pts;
    std::vector<pipeline::FrameIssue> skipped;
    std::shared_ptr<const pipeline::ColourPicture> colour;  ///< grey decode: the picture (colour on demand)
  };
  TSource& s_;
  mutable std::mutex mutex_;  ///< seen_ (colour_of from the detection thread)
  std::deque<Seen> seen_;
};

}  // namespace geotrack::app
