// SPDX-License-Identifier: MIT
/// @file Frame sinks: where the pipeline streams its per-frame results (so a caller need not hold
/// a whole video's tracks), and the standard sink that collects the track table and homographies.
#pragma once

#include <cmath>
#include <concepts>
#include <functional>
#include <limits>
#include <map>
#include <span>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/pipeline/video.hpp"
#include "geotrack/registration/report.hpp"

namespace geotrack::pipeline {

/// Wall time of each per-frame stage, milliseconds.
struct StageTimings {
  double decode_wait_ms = 0;  ///< waiting for the decoder (0 when prefetching keeps up)
  double detect_ms = 0;
  double register_ms = 0;
  double track_ms = 0;
  double stabilize_ms = 0;
  double sink_ms = 0;
  /// The run loop waiting for the detection thread (PipelineOptions::detect_ahead > 0): the part of
  /// detect_ms that did not overlap the rest (0 when detecting inline, where detect_ms counts).
  double detect_wait_ms = 0;
  StageTimings& operator+=(const StageTimings& o) {
    decode_wait_ms += o.decode_wait_ms, detect_ms += o.detect_ms, register_ms += o.register_ms;
    track_ms += o.track_ms, stabilize_ms += o.stabilize_ms, sink_ms += o.sink_ms;
    detect_wait_ms += o.detect_wait_ms;
    return *this;
  }
};

/// The results of one frame, valid only during the sink call.
struct FrameResult {
  FrameIndex frame = 0;
  const cv::Mat* image = nullptr;                    ///< the decoded BGR frame
  std::span<const Detection> detections;             ///< the detector's output
  std::span<const TrackRow> tracks;                  ///< tracker rows with raw and stabilised boxes
  Homography ref_from_cur = Homography::Identity();  ///< current -> reference (identity on the reference frame)
  bool is_reference = false;                         ///< this frame is the registration reference
  bool detected = true;  ///< the detector ran on this frame (false on frames PipelineOptions::detect_every skips)
  Status registration_status = Status::ok;
  std::size_t good_matches = 0;  ///< registration: matches kept by the match filter (0 on the reference)
  std::size_t inliers = 0;       ///< registration: inliers of the estimated homography
  registration::Fallback fallback = registration::Fallback::none;  ///< what the failure policy did
  /// The registration's error estimate (px, per axis, RegistrationReport::error_px); NaN unknown.
  double registration_error_px = std::numeric_limits<double>::quiet_NaN();
  StageTimings ms{};
};

/// Summary of a run.
struct RunReport {
  FrameIndex frames = 0;                  ///< frames processed
  FrameIndex first_frame = 0;             ///< index of the first (reference) frame
  std::size_t detections = 0;             ///< detections over all frames
  std::size_t track_rows = 0;             ///< tracker rows over all frames
  std::size_t tracks = 0;                 ///< distinct track ids
  std::size_t registration_failures = 0;  ///< frames whose registration status was not ok
  StageTimings ms{};                      ///< per-stage totals
  double decode_ms = 0;                   ///< decoder busy time (prefetch thread), when known
  double wall_s = 0;                      ///< wall time of the whole run, s
  [[nodiscard]] double frames_per_s() const noexcept { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0; }
};

/// A sink: `on_frame(result)` for every frame in order. Optional hooks (detected with
/// `if constexpr`): `on_start(const VideoInfo&)`, `on_finish(const RunReport&)`.
template <class T>
concept FrameSink = requires(T& s, const FrameResult& r) {
  s.on_frame(r);
};
template <class T>
concept FrameSinkWithStart = FrameSink<T> && requires(T& s, const VideoInfo& i) {
  s.on_start(i);
};
template <class T>
concept FrameSinkWithFinish = FrameSink<T> && requires(T& s, const RunReport& r) {
  s.on_finish(r);
};

/// Collects the track table (frame-major, tracker output order) and the per-frame homographies
/// of every frame after the reference (the `_vid_transf.txt` content).
struct TableSink {
  TrackTable tracks;
  io::FrameHomographies ref_from_cur;
  std::map<FrameIndex, double> registration_error_px;  ///< frames with an estimate (the `_reg_sigma.txt` content)
  VideoInfo info;
  void on_start(const VideoInfo& i) { info = i; }
  void on_frame(const FrameResult& r) {
    for (const auto& row : r.tracks) tracks.push_back(row);
    if (!r.is_reference) ref_from_cur[r.frame] = r.ref_from_cur;
    if (!r.is_reference && std::isfinite(r.registration_error_px))
      registration_error_px[r.frame] = r.registration_error_px;
  }
};

/// Calls a function for every frame (for streaming without a custom type).
struct CallbackSink {
  std::function<void(const FrameResult&)> fn;
  void on_frame(const FrameResult& r) { fn(r); }
};

/// Forwards every call to two sinks in order.
template <FrameSink A, FrameSink B>
struct TeeSink {
  A& a;
  B& b;
  void on_start(const VideoInfo& i) {
    if constexpr (FrameSinkWithStart<A>) a.on_start(i);
    if constexpr (FrameSinkWithStart<B>) b.on_start(i);
  }
  void on_frame(const FrameResult& r) { a.on_frame(r), b.on_frame(r); }
  void on_finish(const RunReport& rep) {
    if constexpr (FrameSinkWithFinish<A>) a.on_finish(rep);
    if constexpr (FrameSinkWithFinish<B>) b.on_finish(rep);
  }
};

}  // namespace geotrack::pipeline
