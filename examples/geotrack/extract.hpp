// SPDX-License-Identifier: MIT
/// @file The extract stage as a function (used by `geotrack extract` and, through it, `batch`):
/// video -> Pipeline (detect, register, track, stabilise) -> post-processing of the extraction
/// (short tracks, class vote, pixel dimensions, optional interpolation) -> track file and
/// `_vid_transf.txt`, written atomically.
#pragma once

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <variant>

#include "geotrack/detection.hpp"
#include "geotrack/io/registration_log.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/pipeline.hpp"
#include "geotrack/registration/make_registrar.hpp"
#include "geotrack/traffic/class_vote.hpp"
#include "geotrack/traffic/dimensions.hpp"
#include "geotrack/traffic/interpolation.hpp"
#include "geotrack/traffic/short_tracks.hpp"
#include "outputs.hpp"
#include "pipeline_config.hpp"
#include "progress.hpp"

namespace geotrack::cli {

/// A detector given as a function (a host's own inference: the Python module's `detector` callback).
struct FunctionDetector {
  std::function<Detections(const cv::Mat&, FrameIndex)> fn;
  [[nodiscard]] Detections detect(const cv::Mat& frame, FrameIndex k) { return fn(frame, k); }
};

/// The program's run-time choice of detector (replayed files, an ONNX model, or a host's function).
struct CliDetector {
  std::variant<detection::ReplayDetector, detection::OnnxYoloDetector, FunctionDetector> impl;
  [[nodiscard]] Detections detect(const cv::Mat& frame, FrameIndex k) {
    return std::visit([&](auto& d) { return Detections(d.detect(frame, k)); }, impl);
  }
  /// The replay detector, if that is what runs.
  [[nodiscard]] const detection::ReplayDetector* replay() const { return std::get_if<detection::ReplayDetector>(&impl); }
};

/// After a run over YOLO label files: an error when no frame found its file (a wrong
/// --yolo-offset, or files of another clip), a warning when only some did (frames without a
/// file are read as frames without detections, as YOLO writers leave them out).
/// @throws Error naming the video, the folder, the pattern and the file numbers present.
inline void check_label_coverage(const CliDetector& det, const std::filesystem::path& video) {
  const detection::ReplayDetector* r = det.replay();
  if (r == nullptr || r->format() != detection::ReplayFormat::yolo_folder) return;
  const auto& c = r->coverage();
  const long long off = r->options().file_number_offset;
  if (c.frames > 0 && c.labelled == 0)
    throw make_error({video.string(), 0, "--detections"},
                     "none of the " + std::to_string(c.frames) + " frames found its label file '" + r->options().pattern +
                         "' (frame k reads file number k + " + std::to_string(off) + "); the folder's files are numbered " +
                         std::to_string(c.first_number) + " to " + std::to_string(c.last_number) +
                         ": check --yolo-offset and --yolo-pattern");
  if (c.labelled < c.frames && !global_options().quiet)
    std::fprintf(stderr, "geotrack extract: warning: %zu of %zu frames of %s have no label file (read as frames without detections)\n",
                 c.frames - c.labelled, c.frames, video.string().c_str());
}
static_assert(detection::ObjectDetector<CliDetector>);

/// Where detections come from.
struct DetectionSource {
  std::filesystem::path detections;  ///< replayed detections ('' = use the model)
  std::string format = "auto";       ///< auto, mot, yolo, tracks
  std::string yolo_pattern;          ///< YOLO file pattern ('' = '<stem>_%d.txt')
  std::int64_t yolo_offset = 1;      ///< YOLO file number = frame + this
  /// A host's detector, used when set (instead of the files or the model).
  std::function<Detections(const cv::Mat&, FrameIndex)> function;
};

/// Guesses the replay format: a folder is YOLO labels; a file whose first row has >= 14
/// comma-separated fields is a geo-trax track file; otherwise MOTChallenge.
[[nodiscard]] inline std::string detect_replay_format(const std::filesystem::path& p) {
  if (std::filesystem::is_directory(p)) return "yolo";
  io::LineReader r(p);
  std::string_view line;
  while (r.next(line))
    if (!io::trim(line).empty()) return io::split(line, ',').size() >= 14 ? "tracks" : "mot";
  return "mot";
}

[[nodiscard]] inline CliDetector make_detector(const DetectionSource& src, const PipelineConfig& cfg,
                                               const std::filesystem::path& video) {
  if (src.function) return {FunctionDetector{src.function}};
  if (!src.detections.empty()) {
    const std::string f = src.format == "auto" ? detect_replay_format(src.detections) : src.format;
    if (f == "mot") return {detection::ReplayDetector::from_mot_file(src.detections)};
    if (f == "tracks") return {detection::ReplayDetector::from_track_file(src.detections)};
    if (f == "yolo") {
      detection::ReplayOptions o;
      o.pattern = src.yolo_pattern.empty() ? video.stem().string() + "_%d.txt" : src.yolo_pattern;
      o.file_number_offset = src.yolo_offset;
      return {detection::ReplayDetector::from_yolo_folder(src.detections, o)};
    }
    throw make_error({"", 0, "--detections-format"}, "expected auto, mot, yolo or tracks", f);
  }
  if (cfg.extraction.model.empty())
    throw make_error({"", 0, "extraction.model"}, "no detector: give --detections FILE|FOLDER or --model MODEL.onnx");
  if (std::filesystem::path(cfg.extraction.model).extension() != ".onnx")
    throw make_error({"", 0, "extraction.model"}, "geotrack runs ONNX models (export YOLOv8 with format=onnx)", cfg.extraction.model);
  const auto& d = cfg.detection;
  detection::OnnxYoloDetector::Options o;
  o.model = cfg.extraction.model, o.input_size = d.imgsz, o.conf_threshold = d.conf, o.iou_threshold = d.iou;
  o.class_agnostic = d.agnostic_nms, o.max_detections = static_cast<std::size_t>(d.max_det), o.classes = d.classes;
  return {detection::OnnxYoloDetector(o)};
}

/// How an extract run uses the machine (the output does not depend on it).
struct ExtractRunOptions {
  std::size_t prefetch = 3;      ///< frames decoded ahead on the second thread, >= 1
  int registration_threads = 0;  ///< frames registered at once; 0 = one per hardware thread (at most 8)
  bool write_outputs = true;     ///< write the track file and `_vid_transf.txt` (false: only return them)
  /// The thread count `registration_threads` stands for on this machine.
  [[nodiscard]] int resolved_registration_threads() const {
    if (registration_threads > 0) return registration_threads;
    return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1U, 8U));
  }
};

/// What an extract run produced.
struct ExtractResult {
  pipeline::RunReport run;
  std::size_t rows_written = 0, tracks_written = 0;
  double post_ms = 0, write_ms = 0;
  pipeline::VideoInfo info;
  TrackTable tracks;                   ///< the track table written (post-processed)
  io::FrameHomographies ref_from_cur;  ///< the stabilisation homographies (`_vid_transf.txt`)
};

namespace detail {
template <class TTracker>
pipeline::RunReport run_pipeline(CliDetector det, TTracker tracker, const PipelineConfig& cfg, const std::filesystem::path& video,
                                 const ExtractRunOptions& run, pipeline::TableSink& table, pipeline::VideoInfo& info,
                                 io::RegistrationLog& reglog) {
  pipeline::Pipeline<CliDetector, TTracker, registration::AnyRegistrar> p(
      std::move(det), std::move(tracker), registration::make_registrar(cfg.stabilo), {.stabilize = cfg.extraction.stabilize});
  const int threads = run.resolved_registration_threads();
  p.set_registration_workers(threads, [&cfg] { return registration::make_registrar(cfg.stabilo); });
  // The batch of frames being registered is read ahead of the workers: decode at least that far.
  const std::size_t prefetch = std::max(run.prefetch, static_cast<std::size_t>(threads > 1 ? 2 * threads : 1));
  pipeline::PrefetchSource src(pipeline::VideoFileSource(video, cfg.processing), prefetch);
  info = src.info();
  Progress progress("extract", info.frame_count > 0 ? info.frame_count : 0, "frames");
  pipeline::CallbackSink tick{[&](const pipeline::FrameResult& r) {
    reglog.push_back({r.frame, r.is_reference ? std::string("reference") : std::string(to_string(r.registration_status)),
                      r.good_matches, r.inliers, std::string(registration::to_string(r.fallback))});
    progress.advance();
  }};
  pipeline::TeeSink<pipeline::TableSink, pipeline::CallbackSink> sink{table, tick};
  auto rep = p.run(src, sink);
  progress.finish();
  check_label_coverage(p.detector(), video);
  return rep;
}
}  // namespace detail

/// Runs the extraction of one video and writes its outputs.
/// @throws Error for bad configuration, unreadable inputs, or a video without frames.
inline ExtractResult extract_video(const std::filesystem::path& video, const PipelineConfig& cfg, const DetectionSource& dsrc,
                                   const ExtractRunOptions& run = {}) {
  validate(cfg);
  // The video first: a missing file is the first thing to say (the detections are looked up by its name).
  if (!std::filesystem::is_regular_file(video)) throw make_error({video.string()}, "no such video file");
  ExtractResult res;
  pipeline::TableSink table;
  io::RegistrationLog reglog;  // per frame: status, matches, inliers, fallback (the report's registration view)
  CliDetector det = make_detector(dsrc, cfg, video);
  const tracking::TrackerOptions topt = cfg.tracker.active_options();
  try {  // the pipeline's errors (a featureless reference frame, ...) name the video (docs/security.md)
  if (cfg.tracker.active == "bytetrack") {
    res.run = detail::run_pipeline(std::move(det), tracking::ByteTrack(topt), cfg, video, run, table, res.info, reglog);
  } else if (cfg.tracker.gmc_method == "sparseOptFlow") {
    res.run = detail::run_pipeline(std::move(det), tracking::BotSort<tracking::SparseOptFlowGmc>(topt), cfg, video, run, table, res.info, reglog);
  } else if (cfg.tracker.gmc_method == "registrar") {
    res.run = detail::run_pipeline(std::move(det), tracking::BotSort<tracking::RegistrarGmc>(topt), cfg, video, run, table, res.info, reglog);
  } else {
    res.run = detail::run_pipeline(std::move(det), tracking::BotSort<tracking::NoGmc>(topt), cfg, video, run, table, res.info, reglog);
  }
  } catch (const Error& e) {
    if (std::string_view(e.what()).find(video.string()) != std::string_view::npos) throw;
    throw Error(video.string() + ": " + e.what());
  }
  if (res.run.frames == 0) throw make_error({video.string()}, "no frame decoded (check the video and cut_frame_left)");
  if (res.info.frame_count > 0 && res.run.frames < res.info.frame_count)  // docs/security.md: damaged media
    std::fprintf(stderr, "geotrack: warning: %s: decoding stopped at frame %lld, %lld of the %lld frames announced were read "
                 "(truncated or damaged video?)\n",
                 video.string().c_str(), static_cast<long long>(res.info.first_frame + res.run.frames),
                 static_cast<long long>(res.run.frames), static_cast<long long>(res.info.frame_count));
  // Post-processing of the extraction, in the reference's order (postprocessing.md, stages 1-4).
  const auto t0 = std::chrono::steady_clock::now();
  TrackTable t = std::move(table.tracks);
  traffic::drop_short_tracks(t, {.min_rows = cfg.extraction.min_track_length});
  traffic::apply_class_vote(t);
  auto dims = cfg.extraction.dimensions;
  dims.visibility.frame_width_px = res.info.width, dims.visibility.frame_height_px = res.info.height;
  traffic::estimate_dimensions(t, traffic::AzimuthFilterEstimator(dims));
  if (cfg.extraction.interpolate) (void)traffic::interpolate_gaps(t, {.max_gap_frames = cfg.tracker.active_options().track_buffer});
  const auto t1 = std::chrono::steady_clock::now();
  const OutputPaths out = output_paths(video, cfg.output);
  if (run.write_outputs) {
    if (cfg.extraction.save_stab && cfg.extraction.stabilize) {
      io::write_vid_transf(out.vid_transf, table.ref_from_cur);
      io::write_registration_log(out.registration, reglog);
    }
    io::write_tracks(out.tracks, t);  // last: its presence marks the extraction as finished
  }
  res.post_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  res.write_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  res.rows_written = t.size();
  res.tracks_written = t.index_by_id().size();
  res.tracks = std::move(t);
  res.ref_from_cur = std::move(table.ref_from_cur);
  return res;
}

}  // namespace geotrack::cli
