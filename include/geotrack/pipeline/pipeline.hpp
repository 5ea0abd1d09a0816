// SPDX-License-Identifier: MIT
/// @file The Pipeline facade: per frame, detect -> register against the reference frame with the
/// detections as exclusion masks -> track -> stabilise the track boxes (paper §3.2-3.4), streaming
/// each frame's results to a sink.
#pragma once

#include <chrono>
#include <set>
#include <type_traits>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "geotrack/core/error.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/detection/concepts.hpp"
#include "geotrack/pipeline/concepts.hpp"
#include "geotrack/pipeline/sink.hpp"
#include "geotrack/pipeline/video.hpp"
#include "geotrack/registration/stabilize.hpp"

namespace geotrack::pipeline {

/// Options of the facade itself (the policies' own options are composed in Pipeline::Options).
struct PipelineOptions {
  bool stabilize = true;  ///< register every frame and stabilise the boxes (`extraction.stabilize`); default true
};

namespace detail {
using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace detail

/// The whole per-frame method with compile-time policies, owned by value.
/// @tparam TDetector a `detection::ObjectDetector` (the caller's inference backend, or
///         `ReplayDetector` / `OnnxYoloDetector`).
/// @tparam TTracker a tracker (`tracking::BotSort`, `tracking::ByteTrack`, ...).
/// @tparam TRegistrar a frame registrar (`registration::Registrar<...>`).
/// Thread safety: one Pipeline per video; a run uses a second thread only when the caller wraps
/// the source in a `PrefetchSource`.
template <detection::ObjectDetector TDetector, TrackerPolicy TTracker, RegistrarPolicy TRegistrar>
class Pipeline {
  static_assert(FeedableTracker<TTracker>,
                "Pipeline: the tracker's camera-motion Input must be cv::Mat (SparseOptFlowGmc), FrameIndex "
                "(ExternalWarps), Homography (RegistrarGmc) or NoGmc::Input");

 public:
  using Detector = TDetector;
  using Tracker = TTracker;
  using Registrar = TRegistrar;

  /// Options composed of each policy's options and the facade's own.
  struct Options {
    detection::options_of_t<TDetector> detector{};
    detection::options_of_t<TTracker> tracker{};
    detection::options_of_t<TRegistrar> registrar{};
    PipelineOptions pipeline{};
  };

  /// Builds all three policies from their options.
  explicit Pipeline(const Options& o)
    requires std::constructible_from<TDetector, decltype(o.detector)> &&
             std::constructible_from<TTracker, decltype(o.tracker)> &&
             std::constructible_from<TRegistrar, decltype(o.registrar)>
      : detector_(o.detector), tracker_(o.tracker), registrar_(o.registrar), options_(o.pipeline) {}

  /// Takes the caller's detector; builds the tracker and registrar from the options.
  Pipeline(TDetector detector, const Options& o)
    requires std::constructible_from<TTracker, decltype(o.tracker)> &&
             std::constructible_from<TRegistrar, decltype(o.registrar)>
      : detector_(std::move(detector)), tracker_(o.tracker), registrar_(o.registrar), options_(o.pipeline) {}

  /// Takes three ready policies.
  Pipeline(TDetector detector, TTracker tracker, TRegistrar registrar, PipelineOptions o = {})
      : detector_(std::move(detector)), tracker_(std::move(tracker)), registrar_(std::move(registrar)), options_(o) {}

  /// Processes one frame (the first call sets the registration reference) and returns its rows.
  /// Rows: the tracker's output order; `box` raw, `stabilized` mapped by ref_from_cur.
  /// The result's spans point into this object and stay valid until the next call.
  [[nodiscard]] FrameResult process(const cv::Mat& image, FrameIndex k) {
    using detail::Clock;
    FrameResult r;
    r.frame = k;
    r.image = &image;
    auto t0 = Clock::now();
    dets_ = Detections(detector_.detect(image, k));
    r.ms.detect_ms = detail::ms_since(t0);

    boxes_.clear();
    for (const auto& d : dets_) boxes_.push_back(d.box);
    t0 = Clock::now();
    Homography ref_from_cur = Homography::Identity();
    if (!has_reference_) {
      if (options_.stabilize) (void)registrar_.set_reference(image, std::span<const Box>(boxes_));
      has_reference_ = true;
      reference_frame_ = k;
      r.is_reference = true;
    } else if (options_.stabilize) {
      const registration::RegistrationReport rep = registrar_.register_frame(image, std::span<const Box>(boxes_));
      ref_from_cur = rep.ref_from_cur;
      r.registration_status = rep.status;
    }
    r.ms.register_ms = detail::ms_since(t0);
    r.ref_from_cur = ref_from_cur;

    t0 = Clock::now();
    rows_.clear();
    for (const tracking::TrackOutput& t : update_tracker(image, k, ref_from_cur)) {
      TrackRow row;
      row.frame = k;
      row.id = t.id;
      row.box = t.box;
      row.class_id = t.class_id;
      row.score = t.score;
      rows_.push_back(row);
    }
    r.ms.track_ms = detail::ms_since(t0);

    t0 = Clock::now();
    if (r.is_reference || !options_.stabilize) {
      for (auto& row : rows_) row.stabilized = row.box;  // the reference frame keeps its boxes
    } else {
      track_boxes_.clear();
      for (const auto& row : rows_) track_boxes_.push_back(row.box);
      const auto st = registration::stabilize_boxes(track_boxes_, ref_from_cur);  // paper §3.4, eqs. 4-5
      for (std::size_t i = 0; i < rows_.size(); ++i) rows_[i].stabilized = st.boxes[i];
    }
    r.ms.stabilize_ms = detail::ms_since(t0);
    r.detections = dets_;
    r.tracks = rows_;
    return r;
  }

  /// Runs the whole source through the pipeline, streaming every frame to `sink`.
  /// @throws whatever the policies or the source throw (geotrack::Error for bad input); the sink
  /// has then received the frames before the failing one.
  template <FrameSource TSource, FrameSink TSink>
  RunReport run(TSource& source, TSink& sink) {
    using detail::Clock;
    const auto start = Clock::now();
    RunReport rep;
    const VideoInfo info = source.info();
    rep.first_frame = info.first_frame;
    if constexpr (FrameSinkWithStart<TSink>) sink.on_start(info);
    std::set<TrackId> ids;
    VideoFrame f;
    while (true) {
      auto t0 = Clock::now();
      if (!source.next(f)) break;
      const double wait = detail::ms_since(t0);
      FrameResult r = process(f.image, f.index);
      r.ms.decode_wait_ms = wait;
      t0 = Clock::now();
      sink.on_frame(r);
      r.ms.sink_ms = detail::ms_since(t0);
      if (rep.frames == 0) rep.first_frame = f.index;
      ++rep.frames;
      rep.detections += r.detections.size();
      rep.track_rows += r.tracks.size();
      if (r.registration_status != Status::ok) ++rep.registration_failures;
      for (const auto& row : r.tracks) ids.insert(row.id);
      rep.ms += r.ms;
    }
    rep.tracks = ids.size();
    if constexpr (requires { source.decode_ms(); }) rep.decode_ms = source.decode_ms();
    rep.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
    if constexpr (FrameSinkWithFinish<TSink>) sink.on_finish(rep);
    return rep;
  }

  [[nodiscard]] TDetector& detector() noexcept { return detector_; }
  [[nodiscard]] TTracker& tracker() noexcept { return tracker_; }
  [[nodiscard]] TRegistrar& registrar() noexcept { return registrar_; }
  [[nodiscard]] const PipelineOptions& options() const noexcept { return options_; }
  /// Index of the reference frame (the first processed frame); -1 before the first frame.
  [[nodiscard]] FrameIndex reference_frame() const noexcept { return has_reference_ ? reference_frame_ : -1; }

 private:
  std::span<const tracking::TrackOutput> update_tracker(const cv::Mat& image, FrameIndex k, const Homography& ref_from_cur) {
    const std::span<const Detection> d(dets_);
    if constexpr (GmcFromImage<TTracker>) {
      return tracker_.update(d, &image);
    } else if constexpr (GmcFromFrameIndex<TTracker>) {
      return tracker_.update(d, &k);
    } else if constexpr (GmcFromRegistration<TTracker>) {
      return tracker_.update(d, &ref_from_cur);
    } else {
      return tracker_.update(d, static_cast<const typename TTracker::Input*>(nullptr));
    }
  }

  TDetector detector_;
  TTracker tracker_;
  TRegistrar registrar_;
  PipelineOptions options_;
  bool has_reference_ = false;
  FrameIndex reference_frame_ = -1;
  Detections dets_;
  std::vector<Box> boxes_;
  std::vector<TrackRow> rows_;
  std::vector<Box> track_boxes_;
};

}  // namespace geotrack::pipeline
