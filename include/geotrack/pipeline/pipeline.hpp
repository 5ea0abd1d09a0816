// SPDX-License-Identifier: MIT
/// @file The Pipeline facade: per frame, detect -> register against the reference frame with the
/// detections as exclusion masks -> track -> stabilise the track boxes (paper §3.2-3.4), streaming
/// each frame's results to a sink.
#pragma once

#include <algorithm>
#include <chrono>
#include <exception>
#include <functional>
#include <memory>
#include <set>
#include <type_traits>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "geotrack/core/archive.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/detection/concepts.hpp"
#include "geotrack/pipeline/concepts.hpp"
#include "geotrack/pipeline/detect_ahead.hpp"
#include "geotrack/pipeline/sink.hpp"
#include "geotrack/pipeline/video.hpp"
#include "geotrack/registration/checkpoint.hpp"
#include "geotrack/registration/runner.hpp"
#include "geotrack/registration/stabilize.hpp"

namespace geotrack::pipeline {

/// Options of the facade itself (the policies' own options are composed in Pipeline::Options).
struct PipelineOptions {
  bool stabilize = true;  ///< register every frame and stabilise the boxes (`extraction.stabilize`); default true
  /// Run the detector on every N-th frame only (counted from the video's first processed frame,
  /// which is always detected); >= 1; default 1 (every frame, the paper). On the frames between,
  /// the registration masks the last detected frame's boxes and the tracker coasts
  /// (`CoastingTracker`: its prediction and camera motion carry the tracks), so every frame still
  /// gets rows (docs/performance.md, "Detecting every N-th frame").
  int detect_every = 1;
  /// Detector calls made ahead by `run` on a detection thread of its own, >= 0; default 0 (detect
  /// on the run's thread, in the loop). With n > 0, while the rest of the pipeline (registration,
  /// tracking, stabilisation, sink) works on frame k, the detection thread detects the next
  /// n x batch frames (batch: detection::BatchObjectDetector's batch_size(), else 1), so that on a
  /// CPU where the detector dominates, the run takes about the detector's own time. The output is
  /// identical for every n. Costs n x batch decoded frames of memory (a 4K BGR frame: 25 MB).
  /// Cores: the detector runs on the detection thread with its own threads (OpenCV DNN: the
  /// cv::setNumThreads pool, which OpenCV's other parallel loops share; a host's inference: its
  /// own); the rest of the pipeline keeps its thread (and the registration workers, if set).
  int detect_ahead = 0;
};

/// @throws Error naming the offending option.
inline void validate(const PipelineOptions& o) {
  if (o.detect_every < 1)
    throw make_error({"", 0, "detect_every"}, "must be >= 1 (1 = detect every frame)", value_text(o.detect_every));
  if (o.detect_ahead < 0)
    throw make_error({"", 0, "detect_ahead"}, "must be >= 0 (detector calls made ahead)", value_text(o.detect_ahead));
}

namespace detail {
using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
/// The frame-parallel runner for registrars that can share a reference; a never-built
/// placeholder for the others.
struct NoRunner {
  NoRunner() = delete;
};
template <class R, bool = registration::SharedReferenceRegistrar<R>>
struct RunnerOf {
  using type = NoRunner;
};
template <class R>
struct RunnerOf<R, true> {
  using type = registration::StabilizationRunner<R>;
};
/// The run loop's reading side: frames held at most, whether detection is threaded, whether the
/// source has more, and its error (rethrown once the frames it delivered are).
struct FrameFeed {
  std::size_t capacity = 1;
  bool threaded = false;
  bool more = true;
  std::exception_ptr error{};
};
}  // namespace detail

/// The whole per-frame method with compile-time policies, owned by value.
/// @tparam TDetector a `detection::ObjectDetector` (the caller's inference backend, or
///         `ReplayDetector` / `OnnxYoloDetector`).
/// @tparam TTracker a tracker (`tracking::BotSort`, `tracking::ByteTrack`, ...).
/// @tparam TRegistrar a frame registrar (`registration::Registrar<...>`).
/// Thread safety: one Pipeline per video. A run uses a second thread when the caller wraps the
/// source in a `PrefetchSource`, detects ahead on a detection thread with
/// PipelineOptions::detect_ahead > 0 (the detector is then used by that thread only, for the
/// run's duration), and registers several frames at once on worker threads after
/// `set_registration_workers` (same output as one thread).
/// A detector that is a detection::BatchObjectDetector with batch_size() > 1 is given that many
/// frames per call by `run` (same output as frame by frame).
template <detection::ObjectDetector TDetector, TrackerPolicy TTracker, RegistrarPolicy TRegistrar>
class Pipeline {
  static_assert(FeedableTracker<TTracker>,
                "Pipeline: the tracker's camera-motion Input must be cv::Mat (SparseOptFlowGmc), FrameIndex "
                "(ExternalWarps), Homography (RegistrarGmc), NoGmc::Input, or a type the pipeline can make from "
                "the frame: give it a constructor from const pipeline::GmcFrame& or specialise "
                "pipeline::GmcInputFrom for it");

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
  explicit Pipeline(const Options& o) requires std::constructible_from<TDetector, decltype(o.detector)> &&
      std::constructible_from<TTracker, decltype(o.tracker)> &&
      std::constructible_from<TRegistrar, decltype(o.registrar)>
      : detector_(o.detector), tracker_(o.tracker), registrar_(o.registrar), options_(checked(o.pipeline)) {}

  /// Takes the caller's detector; builds the tracker and registrar from the options.
  Pipeline(TDetector detector, const Options& o) requires std::constructible_from<TTracker, decltype(o.tracker)> &&
      std::constructible_from<TRegistrar, decltype(o.registrar)>
      : detector_(std::move(detector)), tracker_(o.tracker), registrar_(o.registrar), options_(checked(o.pipeline)) {}

  /// Takes three ready policies.
  Pipeline(TDetector detector, TTracker tracker, TRegistrar registrar, PipelineOptions o = {})
      : detector_(std::move(detector)),
        tracker_(std::move(tracker)),
        registrar_(std::move(registrar)),
        options_(checked(o)) {}

  /// Registers `threads` frames at once in `run` (frame-level parallelism, paper defaults at 4K:
  /// registration is ~90 % of the per-frame work), with registrars made by `factory` that share
  /// the reference read-only. Detection, tracking and the sink stay on the calling thread, in
  /// frame order; the failure policy is applied in frame order, so the output is identical for
  /// every thread count (registration::StabilizationRunner). `threads` <= 1 restores the serial
  /// loop. Only for registrars that can share a reference (registration::SharedReferenceRegistrar).
  /// @throws Error when threads > 1 and no factory is given.
  void set_registration_workers(int threads, std::function<TRegistrar()> factory) requires
      registration::SharedReferenceRegistrar<TRegistrar> {
    if (threads <= 1) {
      runner_.reset();
      return;
    }
    if (!factory)
      throw make_error({"", 0, "registration_threads"}, "a registrar factory is needed for several threads");
    runner_ = std::make_unique<Runner>(typename Runner::Options{.threads = threads}, std::move(factory));
  }

  /// Checkpoints: `hook(last)` is called by `run` right after frame `last.frame` was delivered to
  /// the sink, whenever every frame up to it has been fully processed (after each frame of the
  /// serial loop, after each batch with registration workers) and at least `every_frames` frames
  /// were delivered since the previous call. The hook typically calls `save_state` and stores it
  /// with the sink's rows so far (pipeline/checkpoint.hpp). `every_frames` <= 0 or an empty hook
  /// turns checkpoints off (the default).
  void set_checkpoint_hook(FrameIndex every_frames, std::function<void(const FrameResult& last)> hook) {
    checkpoint_every_ = every_frames;
    checkpoint_hook_ = std::move(hook);
    since_checkpoint_ = 0;
  }

  /// Writes the state a later `load_state` needs to continue this video exactly: the reference
  /// frame's index, the registration reference (keypoints and descriptors) and the failure
  /// policy's last good homography, and the tracker's whole state (tracking::BasicTracker::
  /// save_state). The detector is not saved: it must give frame k the same detections whenever it
  /// is asked (replayed detections, a model).
  void save_state(ArchiveWriter& a) const requires requires(const TTracker& t, const TRegistrar& r) {
    t.save_state(a);
    { r.reference() } -> std::convertible_to<registration::SharedReference>;
    r.failure_policy();
  }
  {
    a.section("pipeline");
    a.put_bool(options_.stabilize), a.put_bool(has_reference_), a.put(reference_frame_);
    a.put<std::int32_t>(options_.detect_every);
    std::vector<double> masks;
    for (const Box& b : last_detected_boxes_) masks.insert(masks.end(), {b.cx, b.cy, b.w, b.h});
    a.put_vector(masks);
    registration::save_reference(a, registrar_.reference());
    registration::FailurePolicy fp = registrar_.failure_policy();
    if constexpr (registration::SharedReferenceRegistrar<TRegistrar>)
      if (runner_) fp = runner_->failure_policy();
    registration::save_failure_policy(a, fp);
    tracker_.save_state(a);
    a.section("pipeline end");
  }

  /// Restores what `save_state` wrote, on a pipeline built with the same policies and options
  /// (any registration thread count). The next `run` continues with the source's next frame.
  /// @throws Error for a truncated or foreign archive, or one written with stabilisation set
  /// differently; the tracker is then reset.
  void load_state(ArchiveReader& a) requires
      requires(TTracker& t, TRegistrar& r, registration::SharedReference ref, const registration::FailurePolicy& f) {
    t.load_state(a);
    r.set_reference(ref);
    r.set_failure_policy(f);
  }
  {
    a.section("pipeline");
    if (a.get_bool("pipeline.stabilize") != options_.stabilize)
      throw a.fail("pipeline.stabilize", "the checkpoint was written with stabilisation set differently");
    has_reference_ = a.get_bool("pipeline.has_reference");
    reference_frame_ = a.get<FrameIndex>("pipeline.reference_frame");
    if (a.get<std::int32_t>("pipeline.detect_every") != options_.detect_every)
      throw a.fail("pipeline.detect_every", "the checkpoint was written with another detect_every");
    const std::vector<double> masks = a.get_vector<double>("pipeline.masks");
    if (masks.size() % 4 != 0) throw a.fail("pipeline.masks", "expected 4 numbers per box");
    last_detected_boxes_.clear();
    for (std::size_t i = 0; i < masks.size(); i += 4)
      last_detected_boxes_.push_back({masks[i], masks[i + 1], masks[i + 2], masks[i + 3]});
    detect_origin_ = -1;  // the reference frame (detects)
    const registration::SharedReference ref = registration::load_reference(a);
    const registration::FailurePolicy fp = registration::load_failure_policy(a);
    if (ref) {
      registrar_.set_reference(ref);
      if constexpr (registration::SharedReferenceRegistrar<TRegistrar>)
        if (runner_) runner_->adopt_reference(ref);
    }
    registrar_.set_failure_policy(fp);
    if constexpr (registration::SharedReferenceRegistrar<TRegistrar>)
      if (runner_) runner_->set_failure_policy(fp);
    tracker_.load_state(a);
    a.section("pipeline end");
  }

  /// Processes one frame (the first call sets the registration reference) and returns its rows.
  /// Rows: the tracker's output order; `box` raw, `stabilized` mapped by ref_from_cur.
  /// The result's spans point into this object and stay valid until the next call.
  [[nodiscard]] FrameResult process(const cv::Mat& image, FrameIndex k) {
    FrameResult r;
    r.frame = k;
    r.image = &image;
    detect(image, k, dets_, boxes_, r);
    register_and_track(image, k, r);
    return r;
  }

  /// Runs the whole source through the pipeline, streaming every frame to `sink`. With
  /// PipelineOptions::detect_ahead > 0 the detector works on a detection thread ahead of the
  /// rest (pipeline/detect_ahead.hpp); the output is the same.
  /// @throws whatever the policies or the source throw (geotrack::Error for bad input), in frame
  /// order: the sink has then received the frames before the failing one (a source's error: every
  /// frame the source delivered; a batch detector's: the frames before the failing call's first;
  /// with registration workers, a registration's: the frames before the failing frame's batch).
  template <FrameSource TSource, FrameSink TSink>
  RunReport run(TSource& source, TSink& sink) {
    using detail::Clock;
    const auto start = Clock::now();
    RunReport rep;
    const VideoInfo info = source.info();
    rep.first_frame = info.first_frame;
    if constexpr (FrameSinkWithStart<TSink>) sink.on_start(info);
    std::set<TrackId> ids;
    const auto deliver = [&](FrameResult& r) {
      const auto t0 = Clock::now();
      sink.on_frame(r);
      r.ms.sink_ms = detail::ms_since(t0);
      if (rep.frames == 0) rep.first_frame = r.frame;
      ++rep.frames;
      rep.detections += r.detections.size();
      rep.track_rows += r.tracks.size();
      if (r.registration_status != Status::ok) ++rep.registration_failures;
      for (const auto& row : r.tracks) ids.insert(row.id);
      rep.ms += r.ms;
    };
    // Frames processed together (1, or a registration batch: 2 per worker), frames per detector
    // call, and the frames held: one batch, one detector call's frames and detect_ahead calls ahead.
    const bool batched = runner_ && options_.stabilize;
    const std::size_t together = batched ? registration_batch_size() : 1;
    const std::size_t group = detector_group_size();
    const auto ahead = static_cast<std::size_t>(options_.detect_ahead);
    detail::FrameFeed feed{together + group - 1 + ahead * group, ahead > 0};
    DetectAhead queue(group, ahead > 0, [this](std::span<PendingFrame* const> fs) { detect_group(fs); });
    if (batched)
      run_batched(source, queue, feed, together, deliver);
    else
      run_serial(source, queue, feed, deliver);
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
  using Runner = typename detail::RunnerOf<TRegistrar>::type;

  /// Counts `delivered` frames and calls the checkpoint hook when it is due (see set_checkpoint_hook).
  void maybe_checkpoint(const FrameResult& last, FrameIndex delivered) {
    if (checkpoint_every_ <= 0 || !checkpoint_hook_) return;
    since_checkpoint_ += delivered;
    if (since_checkpoint_ < checkpoint_every_) return;
    since_checkpoint_ = 0;
    checkpoint_hook_(last);
  }

  static PipelineOptions checked(const PipelineOptions& o) {
    validate(o);
    if (o.detect_every > 1 && !CoastingTracker<TTracker>)
      throw make_error({"", 0, "detect_every"},
                       "this tracker cannot coast through frames without detections (it has no coast(input); "
                       "every shipped tracker has one)",
                       std::to_string(o.detect_every));
    return o;
  }

  /// Whether frame k is detected: every frame, or every detect_every-th from the first one.
  bool detects(FrameIndex k) {
    if (options_.detect_every <= 1) return true;
    if (detect_origin_ < 0) detect_origin_ = has_reference_ ? reference_frame_ : k;
    return (k - detect_origin_) % options_.detect_every == 0;
  }

  /// Detects frame k, or on a frame detect_every skips leaves `dets` and `boxes` empty with
  /// r.detected false (carry_masks then gives it the last detected boxes). Frames are detected in
  /// order, on the detection thread with detect_ahead > 0.
  void detect(const cv::Mat& image, FrameIndex k, Detections& dets, std::vector<Box>& boxes, FrameResult& r) {
    boxes.clear();
    r.detected = detects(k);
    if (!r.detected) {
      dets.clear();
      return;
    }
    const auto t0 = detail::Clock::now();
    dets = Detections(detector_.detect(image, k));
    r.ms.detect_ms = detail::ms_since(t0);
    for (const auto& d : dets) boxes.push_back(d.box);
  }
  /// The registration masks of a frame detect_every skips: the last detected frame's boxes
  /// (called on the run's thread, in frame order, so a checkpoint saves the delivered frames' masks).
  void carry_masks(const FrameResult& r, std::vector<Box>& boxes) {
    if (options_.detect_every <= 1) return;
    if (r.detected)
      last_detected_boxes_ = boxes;
    else
      boxes = last_detected_boxes_;
  }

  /// Makes frame k the registration reference (on the workers' shared reference when there are
  /// workers, and on registrar_ so that process() can go on) and reports its status.
  /// @throws Error when stabilising and the reference cannot serve (no features: a black, blank
  /// or featureless first frame): every later frame would fail against it.
  void start_reference(const cv::Mat& image, std::span<const Box> boxes, FrameIndex k, FrameResult& r) {
    if (options_.stabilize) {
      registration::RegistrationReport rep;
      if constexpr (registration::SharedReferenceRegistrar<TRegistrar>) {
        if (runner_) {
          rep = runner_->set_reference(image, boxes);
          registrar_.set_reference(runner_->registrar(0).reference());
        } else {
          rep = registrar_.set_reference(image, boxes);
        }
      } else {
        rep = registrar_.set_reference(image, boxes);
      }
      r.registration_status = rep.status;
      if (rep.status != Status::ok)
        throw make_error(
            {"", 0, "reference frame"},
            "frame " + std::to_string(k) + " cannot be the registration reference (" +
                std::string(to_string(rep.status)) + ", " + std::to_string(rep.keypoints_ref) +
                " keypoints); skip the leading frames (processing.cut_frame_left) or turn stabilisation off",
            std::string(to_string(rep.status)));
    }
    has_reference_ = true;
    reference_frame_ = k;
    r.is_reference = true;
  }

  /// Tracks the frame's detections (dets_) and stabilises the track boxes by r.ref_from_cur.
  void track_and_stabilize(const cv::Mat& image, FrameIndex k, FrameResult& r) {
    auto t0 = detail::Clock::now();
    rows_.clear();
    for (const tracking::TrackOutput& t : update_tracker(image, k, r.ref_from_cur, r.detected)) {
      TrackRow row;
      row.frame = k;
      row.id = t.id;
      row.box = t.box;
      row.class_id = t.class_id;
      row.score = t.score;
      rows_.push_back(row);
    }
    r.ms.track_ms = detail::ms_since(t0);

    t0 = detail::Clock::now();
    if (r.is_reference || !options_.stabilize) {
      for (auto& row : rows_) row.stabilized = row.box;  // the reference frame keeps its boxes
    } else {
      track_boxes_.clear();
      for (const auto& row : rows_) track_boxes_.push_back(row.box);
      const auto st = registration::stabilize_boxes(track_boxes_, r.ref_from_cur);  // paper §3.4, eqs. 4-5
      for (std::size_t i = 0; i < rows_.size(); ++i) rows_[i].stabilized = st.boxes[i];
    }
    r.ms.stabilize_ms = detail::ms_since(t0);
    r.detections = dets_;
    r.tracks = rows_;
  }

  /// Registers frame k against the reference (the first frame becomes it), then tracks and
  /// stabilises, with the frame's detections in dets_ / boxes_.
  void register_and_track(const cv::Mat& image, FrameIndex k, FrameResult& r) {
    carry_masks(r, boxes_);
    const auto t0 = detail::Clock::now();
    if (!has_reference_) {
      start_reference(image, std::span<const Box>(boxes_), k, r);
    } else if (options_.stabilize) {
      const registration::RegistrationReport rep = registrar_.register_frame(image, std::span<const Box>(boxes_));
      r.ref_from_cur = rep.ref_from_cur;
      r.registration_status = rep.status;
      r.good_matches = rep.good_matches, r.inliers = rep.inliers, r.fallback = rep.fallback;
      r.registration_error_px = rep.error_px;
    }
    r.ms.register_ms = detail::ms_since(t0);
    track_and_stabilize(image, k, r);
  }
  /// Frames per detector call: a batch detector's preferred batch size, else 1.
  [[nodiscard]] std::size_t detector_group_size() const {
    if constexpr (detection::BatchObjectDetector<TDetector>)
      return std::max<std::size_t>(1, static_cast<std::size_t>(detector_.batch_size()));
    else
      return 1;
  }
  [[nodiscard]] std::size_t registration_batch_size() const {
    if constexpr (registration::SharedReferenceRegistrar<TRegistrar>)
      return 2 * static_cast<std::size_t>(runner_->options().threads);
    else
      return 1;
  }

  /// Detects a group of frames (on the detection thread with detect_ahead > 0): one
  /// detect_batch call for a batch detector given several frames, else frame by frame.
  /// @throws Error when a batch detector returns a wrong number of results.
  void detect_group(std::span<PendingFrame* const> fs) {
    if constexpr (detection::BatchObjectDetector<TDetector>) {
      // The frames detect_every skips are not given to the detector.
      std::vector<PendingFrame*> todo;
      for (PendingFrame* f : fs) {
        f->boxes.clear();
        f->result.detected = detects(f->frame.index);
        if (f->result.detected)
          todo.push_back(f);
        else
          f->detections.clear();
      }
      if (todo.size() > 1) {
        std::vector<cv::Mat> images;
        std::vector<FrameIndex> ks;
        for (const PendingFrame* f : todo) images.push_back(f->frame.image), ks.push_back(f->frame.index);
        const auto t0 = detail::Clock::now();
        std::vector<Detections> out =
            detector_.detect_batch(std::span<const cv::Mat>(images), std::span<const FrameIndex>(ks));
        const double ms = detail::ms_since(t0) / static_cast<double>(todo.size());
        if (out.size() != todo.size())
          throw make_error({"", 0, "detect_batch"}, "the detector returned " + std::to_string(out.size()) +
                                                        " results for " + std::to_string(todo.size()) +
                                                        " frames (frames " + std::to_string(ks.front()) + " to " +
                                                        std::to_string(ks.back()) + ")");
        for (std::size_t i = 0; i < todo.size(); ++i) {
          todo[i]->detections = std::move(out[i]);
          for (const auto& d : todo[i]->detections) todo[i]->boxes.push_back(d.box);
          todo[i]->result.ms.detect_ms = ms;
        }
        return;
      }
      for (PendingFrame* f : todo) detect(f->frame.image, f->frame.index, f->detections, f->boxes, f->result);
    } else {
      for (PendingFrame* f : fs) detect(f->frame.image, f->frame.index, f->detections, f->boxes, f->result);
    }
  }

  /// Reads frames into the queue until it holds feed.capacity or the source ends; the source's
  /// error is kept (feed.error) for when the frames before it are delivered.
  template <class TSource>
  void fill(TSource& source, DetectAhead& queue, detail::FrameFeed& feed) {
    while (feed.more && queue.size() < feed.capacity) {
      VideoFrame f;
      const auto t0 = detail::Clock::now();
      bool ok = false;
      try {
        ok = source.next(f);
      } catch (...) {
        feed.error = std::current_exception();
      }
      if (!ok) {
        feed.more = false;
        queue.close();
        break;
      }
      queue.push(std::move(f), detail::ms_since(t0));
    }
  }
  /// The oldest queued frame once detected; the time waited for the detection thread goes to
  /// its detect_wait_ms.
  static PendingFrame& take(DetectAhead& queue, const detail::FrameFeed& feed) {
    const auto t0 = detail::Clock::now();
    PendingFrame& f = queue.front();
    if (feed.threaded) f.result.ms.detect_wait_ms = detail::ms_since(t0);
    return f;
  }

  /// The serial run loop: per frame, its detections (detected ahead or here), registration,
  /// tracking, sink, checkpoint.
  template <class TSource, class TDeliver>
  void run_serial(TSource& source, DetectAhead& queue, detail::FrameFeed& feed, TDeliver& deliver) {
    while (true) {
      fill(source, queue, feed);
      if (queue.size() == 0) break;
      PendingFrame& f = take(queue, feed);  // rethrows the detector's error of this frame
      VideoFrame frame = std::move(f.frame);
      FrameResult r = f.result;
      std::swap(dets_, f.detections);
      std::swap(boxes_, f.boxes);
      queue.pop_front();
      if (feed.threaded) fill(source, queue, feed);  // the detection thread goes on meanwhile
      r.image = &frame.image;
      register_and_track(frame.image, frame.index, r);
      deliver(r);
      maybe_checkpoint(r, 1);
    }
    if (feed.error) std::rethrow_exception(feed.error);
  }

  /// The run loop with registration workers: takes a batch of frames (2 per worker) with their
  /// detections in order, registers the batch concurrently, then tracks and delivers in order.
  /// A detector error ends the batch before its frame: the frames before it are delivered, then
  /// it is rethrown.
  template <class TSource, class TDeliver>
  void run_batched(TSource& source, DetectAhead& queue, detail::FrameFeed& feed, std::size_t batch_size,
                   TDeliver& deliver) {
    if constexpr (registration::SharedReferenceRegistrar<TRegistrar>) {
      using detail::Clock;
      std::vector<VideoFrame> frames(batch_size);
      std::vector<FrameResult> results(batch_size);
      std::vector<Detections> dets(batch_size);
      std::vector<std::vector<Box>> boxes(batch_size);
      std::vector<cv::Mat> images;
      std::exception_ptr detect_error;
      while (!detect_error) {
        fill(source, queue, feed);
        std::size_t n = 0;
        for (; n < batch_size && queue.size() > 0; ++n) {
          try {
            PendingFrame& f = take(queue, feed);
            frames[n] = std::move(f.frame);
            results[n] = f.result;
            std::swap(dets[n], f.detections);
            std::swap(boxes[n], f.boxes);
          } catch (...) {
            detect_error = std::current_exception();
            break;
          }
          queue.pop_front();
        }
        if (feed.threaded) fill(source, queue, feed);  // the detection thread goes on meanwhile
        if (n == 0) break;
        for (std::size_t i = 0; i < n; ++i) results[i].image = &frames[i].image, carry_masks(results[i], boxes[i]);
        std::size_t first = 0;
        if (!has_reference_) {  // the video's first frame becomes the reference
          const auto t0 = Clock::now();
          start_reference(frames[0].image, std::span<const Box>(boxes[0]), frames[0].index, results[0]);
          results[0].ms.register_ms = detail::ms_since(t0);
          first = 1;
        }
        images.clear();
        for (std::size_t i = first; i < n; ++i) images.push_back(frames[i].image);
        const auto reps =
            runner_->register_frames(images, std::span<const std::vector<Box>>(boxes).subspan(first, n - first));
        for (std::size_t i = first; i < n; ++i) {
          results[i].ref_from_cur = reps[i - first].ref_from_cur;
          results[i].registration_status = reps[i - first].status;
          results[i].good_matches = reps[i - first].good_matches, results[i].inliers = reps[i - first].inliers;
          results[i].fallback = reps[i - first].fallback;
          results[i].registration_error_px = reps[i - first].error_px;
          results[i].ms.register_ms = reps[i - first].ms.total_ms;
        }
        for (std::size_t i = 0; i < n; ++i) {
          std::swap(dets_, dets[i]);
          track_and_stabilize(frames[i].image, frames[i].index, results[i]);
          deliver(results[i]);
        }
        maybe_checkpoint(results[n - 1], static_cast<FrameIndex>(n));
      }
      if (detect_error) std::rethrow_exception(detect_error);
      if (feed.error) std::rethrow_exception(feed.error);
    } else {
      (void)source, (void)queue, (void)feed, (void)batch_size, (void)deliver;
    }
  }

  /// Updates the tracker with the frame's detections and camera-motion input, or lets it coast
  /// on a frame that was not detected.
  std::span<const tracking::TrackOutput> update_tracker(const cv::Mat& image, FrameIndex k,
                                                        const Homography& ref_from_cur, bool detected) {
    const std::span<const Detection> d(dets_);
    const auto feed = [&](const typename TTracker::Input* in) {
      if constexpr (CoastingTracker<TTracker>)
        if (!detected) return tracker_.coast(in);
      return call_tracker(d, in, image, k, ref_from_cur);
    };
    if constexpr (GmcFromImage<TTracker>) {
      return feed(&image);
    } else if constexpr (GmcFromFrameIndex<TTracker>) {
      return feed(&k);
    } else if constexpr (GmcFromRegistration<TTracker>) {
      return feed(&ref_from_cur);
    } else if constexpr (!GmcNone<TTracker> && GmcFromFrame<TTracker>) {
      const typename TTracker::Input in = GmcInputFrom<typename TTracker::Input>::make({image, k, ref_from_cur});
      return feed(&in);
    } else {
      return feed(static_cast<const typename TTracker::Input*>(nullptr));
    }
  }
  /// Calls the tracker with its camera-motion input and, for a tracker with appearance
  /// (tracking::AppearanceTracker), its embedder's input made like a camera-motion input.
  std::span<const tracking::TrackOutput> call_tracker(std::span<const Detection> d, const typename TTracker::Input* in,
                                                      const cv::Mat& image, const FrameIndex& k,
                                                      const Homography& ref_from_cur) {
    if constexpr (tracking::AppearanceTracker<TTracker>) {
      using E = typename TTracker::EmbedderInput;
      if constexpr (std::same_as<E, cv::Mat>) {
        return tracker_.update(d, in, &image);
      } else if constexpr (std::same_as<E, FrameIndex>) {
        return tracker_.update(d, in, &k);
      } else if constexpr (std::same_as<E, Homography>) {
        return tracker_.update(d, in, &ref_from_cur);
      } else if constexpr (std::same_as<E, tracking::NoEmbedder::Input>) {
        return tracker_.update(d, in);
      } else {
        const E e = GmcInputFrom<E>::make({image, k, ref_from_cur});
        return tracker_.update(d, in, &e);
      }
    } else {
      (void)image, (void)k, (void)ref_from_cur;
      return tracker_.update(d, in);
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
  FrameIndex detect_origin_ = -1;         ///< the first detected frame (detect_every > 1)
  std::vector<Box> last_detected_boxes_;  ///< the masks of frames detect_every skips
  std::vector<TrackRow> rows_;
  std::vector<Box> track_boxes_;
  std::unique_ptr<Runner> runner_;  ///< registration workers (set_registration_workers), or none
  FrameIndex checkpoint_every_ = 0, since_checkpoint_ = 0;
  std::function<void(const FrameResult&)> checkpoint_hook_;
};

}  // namespace geotrack::pipeline
