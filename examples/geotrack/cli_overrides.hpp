// SPDX-License-Identifier: MIT
/// @file Command-line overrides of the pipeline configuration shared by extract, batch and
/// config: each option is bound to a variable and applied only when it was given.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pipeline_config.hpp"

namespace geotrack::cli {

/// Registers `--flag`-style overrides on a subcommand; `apply` copies the given ones into a config.
class ConfigOverrides {
 public:
  void add(CLI::App* cmd) {
    auto s = state_;
    // First, so that any explicit option given with it is applied after it (declaration order).
    flag(cmd, "--fast",
         "Every measured fast choice at once: --fast-registration --gmc registrar --decode grey (docs/fast-mode.md; "
         "options given next to it win); default off (the paper's mode)",
         [](PipelineConfig& c) {
           registration::apply_fast_registration(c.stabilo);
           c.tracker.gmc_method = "registrar";
           c.extraction.decode = "grey";
         });
    opt(cmd, "--decode", s->decode,
        "Decoded frames: bgr (the paper's pixels) or grey (4:2:0 video, yuv420p or yuvj420p: the decoder's luma plane, "
        "no colour "
        "conversion unless the detector needs colour; other formats decode to BGR); default bgr (extraction.decode)",
        [s](PipelineConfig& c) { c.extraction.decode = s->decode; })
        ->check(CLI::IsMember({"bgr", "grey"}));
    opt(cmd, "--cut-frame-left", s->cut_left,
        "First frame processed = frames skipped at the start (frames); default 0 (processing.cut_frame_left)",
        [s](PipelineConfig& c) { c.processing.cut_frame_left = s->cut_left; });
    opt(cmd, "--cut-frame-right", s->cut_right,
        "Last frame processed, inclusive (frame index); default: to the end (processing.cut_frame_right)",
        [s](PipelineConfig& c) { c.processing.cut_frame_right = s->cut_right; });
    opt(cmd, "-o,--output-folder", s->folder,
        "Output folder: a bare name is created next to the video, an absolute path is used as is; default 'results' "
        "(output.folder)",
        [s](PipelineConfig& c) { c.output.folder = s->folder; });
    opt(cmd, "--model", s->model,
        "YOLOv8 ONNX detection model (instead of --detections); default none (extraction.model)",
        [s](PipelineConfig& c) { c.extraction.model = s->model; });
    opt(cmd, "--imgsz", s->imgsz,
        "Square network input of the ONNX model (px, multiple of 32); default 1920 (ultralytics.imgsz)",
        [s](PipelineConfig& c) { c.detection.imgsz = s->imgsz; });
    opt(cmd, "--conf", s->conf,
        "Detection confidence threshold, keep score > this ([0, 1]); default 0.25 (ultralytics.conf)",
        [s](PipelineConfig& c) { c.detection.conf = s->conf; });
    opt(cmd, "--iou", s->iou, "NMS IoU threshold ([0, 1]); default 0.7 (ultralytics.iou)",
        [s](PipelineConfig& c) { c.detection.iou = s->iou; });
    opt(cmd, "--max-det", s->max_det, "Detections kept per frame after NMS (count); default 300 (ultralytics.max_det)",
        [s](PipelineConfig& c) { c.detection.max_det = s->max_det; });
    opt(cmd, "--classes", s->classes,
        "Detected classes kept (class ids, e.g. 0 1 2 3); default all (ultralytics.classes)",
        [s](PipelineConfig& c) { c.detection.classes = s->classes; });
    opt(cmd, "--slice", s->slice,
        "Sliced inference: run the model on overlapping SIZE x SIZE tiles (px, >= 16) and merge (small vehicles at "
        "high altitude); default 0 = off (docs/sliced_inference.md)",
        [s](PipelineConfig& c) { c.detection.slice = s->slice; });
    opt(cmd, "--slice-overlap", s->slice_overlap, "Overlap fraction of neighbouring tiles ([0, 0.9]); default 0.2",
        [s](PipelineConfig& c) { c.detection.slice_overlap = s->slice_overlap; });
    opt(cmd, "--slice-merge", s->slice_merge,
        "Merge of the tiles' boxes: nmm (SAHI's greedy merging) or nms; default nmm",
        [s](PipelineConfig& c) { c.detection.slice_merge = s->slice_merge; })
        ->check(CLI::IsMember({"nmm", "nms"}));
    flag(cmd, "--no-slice-full-frame",
         "With --slice: no extra pass of the model on the whole frame; default: the pass runs",
         [](PipelineConfig& c) { c.detection.slice_full_frame = false; });
    flag(cmd, "--per-class-nms",
         "Per-class NMS instead of class-agnostic; default off (ultralytics.agnostic_nms: true)",
         [](PipelineConfig& c) { c.detection.agnostic_nms = false; });
    opt(cmd, "--tracker", s->tracker,
        "Tracker: botsort, bytetrack, ocsort, deepocsort, fasttrack or tracktrack (docs/tracking.md); default botsort "
        "(tracker.active)",
        [s](PipelineConfig& c) { c.tracker.active = s->tracker; })
        ->check(CLI::IsMember({"botsort", "bytetrack", "ocsort", "deepocsort", "fasttrack", "tracktrack"}));
    opt(cmd, "--gmc", s->gmc,
        "Camera-motion compensation of the active tracker (BoT-SORT, Deep OC-SORT, TrackTrack): sparseOptFlow, none, "
        "or "
        "registrar (reuse the stabilisation homographies: one registration per frame); default sparseOptFlow for "
        "BoT-SORT (paper) and TrackTrack, registrar for Deep OC-SORT (tracker.<name>.gmc_method)",
        [s](PipelineConfig& c) {
          if (c.tracker.active == "deepocsort")
            c.tracker.deepocsort_gmc = s->gmc;
          else if (c.tracker.active == "tracktrack")
            c.tracker.tracktrack_gmc = s->gmc;
          else
            c.tracker.gmc_method = s->gmc;
        })
        ->check(CLI::IsMember({"sparseOptFlow", "none", "registrar"}));
    opt(cmd, "--track-high-thresh", s->high,
        "High-detection score threshold of every tracker ([0, 1]); default per tracker: 0.5 BoT-SORT/ByteTrack, 0.6 "
        "OC-SORT, "
        "0.25 FastTracker, 0.6 TrackTrack (tracker.<name>.track_high_thresh)",
        [s](PipelineConfig& c) {
          auto& t = c.tracker;
          t.botsort.track_high_thresh = t.bytetrack.track_high_thresh = t.fasttrack.track_high_thresh =
              t.tracktrack.track_high_thresh = s->high;
          t.ocsort.det_thresh = t.deepocsort.det_thresh = s->high;
        });
    opt(cmd, "--track-low-thresh", s->low,
        "Low-detection score threshold of every tracker ([0, 1]); default 0.1 (0.25 TrackTrack)",
        [s](PipelineConfig& c) {
          auto& t = c.tracker;
          t.botsort.track_low_thresh = t.bytetrack.track_low_thresh = t.fasttrack.track_low_thresh =
              t.tracktrack.track_low_thresh = s->low;
          t.ocsort.low_thresh = t.deepocsort.low_thresh = s->low;
        });
    opt(cmd, "--new-track-thresh", s->newt,
        "Score needed to start a track ([0, 1]); default 0.6 (OC-SORT 0: any high detection)", [s](PipelineConfig& c) {
          auto& t = c.tracker;
          t.botsort.new_track_thresh = t.bytetrack.new_track_thresh = t.fasttrack.new_track_thresh =
              t.tracktrack.new_track_thresh = s->newt;
          t.ocsort.new_track_thresh = t.deepocsort.new_track_thresh = s->newt;
        });
    opt(cmd, "--track-buffer", s->buffer, "Frames a lost track is kept (frames at 30 fps; OC-SORT max_age); default 30",
        [s](PipelineConfig& c) {
          auto& t = c.tracker;
          t.botsort.track_buffer = t.bytetrack.track_buffer = t.fasttrack.track_buffer = t.tracktrack.track_buffer =
              s->buffer;
          t.ocsort.max_age = t.deepocsort.max_age = s->buffer;
        });
    opt(cmd, "--match-thresh", s->match,
        "First-association cost limit ((0, 1]; 1 - IoU*score, for OC-SORT 1 - the IoU threshold); default 0.8 (OC-SORT "
        "0.7, TrackTrack 0.7)",
        [s](PipelineConfig& c) {
          auto& t = c.tracker;
          t.botsort.match_thresh = t.bytetrack.match_thresh = t.fasttrack.match_thresh = t.tracktrack.match_thresh =
              s->match;
          t.ocsort.iou_threshold = t.deepocsort.iou_threshold = 1 - s->match;
        });
    flag(cmd, "--no-stabilize",
         "Do not register frames; stabilised columns repeat the raw boxes; default: stabilise (extraction.stabilize)",
         [](PipelineConfig& c) { c.extraction.stabilize = false; });
    flag(cmd, "--no-save-stab", "Do not write <stem>_vid_transf.txt; default: write it (extraction.save_stab)",
         [](PipelineConfig& c) { c.extraction.save_stab = false; });
    opt(cmd, "--min-track-length", s->min_len,
        "Drop tracks with fewer rows (rows, >= 1); default 3 (extraction.min_track_length)",
        [s](PipelineConfig& c) { c.extraction.min_track_length = s->min_len; });
    opt(cmd, "--checkpoint-every", s->checkpoint_every,
        "Write a checkpoint every N frames (atomic; a rerun of the same command resumes from it, outputs identical); "
        "0 = none; default 0 (extraction.checkpoint_every)",
        [s](PipelineConfig& c) { c.extraction.checkpoint_every = s->checkpoint_every; })
        ->check(CLI::NonNegativeNumber);
    flag(cmd, "--interpolate",
         "Fill track gaps up to track_buffer frames by linear interpolation (adds is_interp); default off",
         [](PipelineConfig& c) { c.extraction.interpolate = true; });
    opt(cmd, "--detector", s->feat,
        "Registration features: orb, sift, rsift, brisk, kaze, akaze; default orb (stabilo.detector_name)",
        [s](PipelineConfig& c) {
          registration::set_config_value(c.stabilo, "detector", s->feat, {"", 0, "--detector"});
        });
    opt(cmd, "--max-features", s->max_features,
        "Registration features per frame K (count); default 2000 (stabilo.max_features)",
        [s](PipelineConfig& c) { c.stabilo.max_features = s->max_features; });
    opt(cmd, "--downsample", s->downsample,
        "Registration resize ratio ((0, 1]); default 0.5 (stabilo.downsample_ratio)",
        [s](PipelineConfig& c) { c.stabilo.downsample = s->downsample; });
    opt(cmd, "--matcher", s->matcher,
        "Registration matcher: bf, flann, or simd (geotrack's exact SIMD Hamming or L2 k-NN, same matches as bf); "
        "default bf",
        [s](PipelineConfig& c) {
          registration::set_config_value(c.stabilo, "matcher", s->matcher, {"", 0, "--matcher"});
        })
        ->check(CLI::IsMember({"bf", "flann", "simd"}));
    opt(cmd, "--estimator", s->estimator,
        "Registration robust fitter: opencv (cv::findHomography) or geotrack (own MAGSAC++); default opencv",
        [s](PipelineConfig& c) {
          registration::set_config_value(c.stabilo, "estimator", s->estimator, {"", 0, "--estimator"});
        })
        ->check(CLI::IsMember({"opencv", "geotrack"}));
    opt(cmd, "--orb", s->orb,
        "Registration ORB: opencv (cv::ORB) or geotrack (own SIMD ORB, identical keypoints and descriptors, ~2.5x less "
        "CPU); default opencv (stabilo.orb_impl)",
        [s](PipelineConfig& c) {
          registration::set_config_value(c.stabilo, "orb", s->orb, {"", 0, "--orb"});
        })
        ->check(CLI::IsMember({"opencv", "geotrack"}));
    flag(cmd, "--fast-registration",
         "Same as --matcher simd --estimator geotrack --orb geotrack (the fast registration policies); default off",
         [](PipelineConfig& c) {
           c.stabilo.matcher = registration::MatcherKind::simd;
           c.stabilo.estimator = registration::EstimatorKind::geotrack;
           c.stabilo.orb = registration::OrbImpl::geotrack;
         });
    opt(cmd, "--ransac-method", s->method,
        "OpenCV robust method code (8 RANSAC, 38 MAGSAC++, ...); default 38 (stabilo.ransac_method)",
        [s](PipelineConfig& c) { c.stabilo.method = s->method; });
    opt(cmd, "--ransac-threshold", s->thr,
        "Reprojection threshold (px); default 2.0 (stabilo.ransac_epipolar_threshold)",
        [s](PipelineConfig& c) { c.stabilo.threshold_px = s->thr; });
  }

  /// Copies every override given on the command line into `cfg`, in declaration order.
  void apply(PipelineConfig& cfg) const {
    for (const auto& [o, fn] : state_->setters)
      if (o->count() > 0) fn(cfg);
  }

 private:
  struct State {
    std::int64_t cut_left = 0, cut_right = -1;
    std::string decode = "bgr", folder, model, tracker, gmc, feat, matcher, estimator, orb, slice_merge = "nmm";
    int slice = 0;
    double slice_overlap = 0.2;
    int imgsz = 1920, max_det = 300, buffer = 30, max_features = 2000, method = 38;
    double conf = 0.25, iou = 0.7, high = 0.5, low = 0.1, newt = 0.6, match = 0.8, downsample = 0.5, thr = 2.0;
    std::int64_t min_len = 3;
    std::int64_t checkpoint_every = 0;
    std::vector<ClassId> classes;
    std::vector<std::pair<CLI::Option*, std::function<void(PipelineConfig&)>>> setters;
  };
  template <class T>
  CLI::Option* opt(CLI::App* cmd, const char* name, T& var, const char* help, std::function<void(PipelineConfig&)> fn) {
    auto* o = cmd->add_option(name, var, help);
    state_->setters.emplace_back(o, std::move(fn));
    return o;
  }
  CLI::Option* flag(CLI::App* cmd, const char* name, const char* help, std::function<void(PipelineConfig&)> fn) {
    auto* o = cmd->add_flag(std::string(name))->description(help);
    state_->setters.emplace_back(o, std::move(fn));
    return o;
  }
  std::shared_ptr<State> state_ = std::make_shared<State>();
};

}  // namespace geotrack::cli
