// SPDX-License-Identifier: MIT
/// @file The named overrides of the extraction configuration: one typed table that the program's
/// options (`geotrack extract --tracker bytetrack`) and the Python keyword arguments
/// (`geotrack.extract(..., tracker="bytetrack")`) are both made from, so that a name, its type,
/// its check and what it sets are written once. Each override is applied only when given, in the
/// table's order (so `fast` first, and an explicit choice given next to it wins).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "geotrack/app/config.hpp"
#include "geotrack/core/error.hpp"

namespace geotrack::app {

/// The kind of value an override takes.
enum class OverrideType : std::uint8_t {
  flag,          ///< no value: giving it applies it (`--fast`; Python `fast=True`)
  integer,       ///< a whole number
  real,          ///< a number
  text,          ///< a word, one of `choices` when they are listed
  integer_list,  ///< whole numbers (`--classes 0 1 2`)
};
/// A value of an override (bool for flags).
using OverrideValue = std::variant<bool, std::int64_t, double, std::string, std::vector<std::int64_t>>;

/// One named override of a PipelineConfig.
struct ConfigOverride {
  const char* name;                  ///< snake_case name (Python keyword); the program's option is --name-with-dashes
  const char* short_name;            ///< one-letter program option ("" = none)
  OverrideType type;                 ///< the value it takes
  const char* help;                  ///< what it sets, with unit, range, default and configuration key
  std::vector<const char*> choices;  ///< text: the accepted words (empty: any)
  void (*apply)(PipelineConfig& c, const OverrideValue& v);             ///< sets the configuration from a checked value
  std::int64_t min_integer = std::numeric_limits<std::int64_t>::min();  ///< integer: smallest accepted value
};

namespace detail {
inline std::int64_t as_int(const OverrideValue& v) { return std::get<std::int64_t>(v); }
inline int as_int32(const OverrideValue& v) { return static_cast<int>(std::get<std::int64_t>(v)); }
inline double as_real(const OverrideValue& v) { return std::get<double>(v); }
inline const std::string& as_text(const OverrideValue& v) { return std::get<std::string>(v); }
/// Sets a tracking threshold of every tracker (OC-SORT's own names where they differ).
template <class F>
void every_tracker(PipelineConfig& c, F f) {
  auto& t = c.tracker;
  f(t.botsort), f(t.bytetrack), f(t.fasttrack), f(t.tracktrack);
}
}  // namespace detail

/// The overrides of `extract`, `batch` and `config`, in the order they are applied.
[[nodiscard]] inline std::span<const ConfigOverride> config_overrides() {
  using T = OverrideType;
  using V = const OverrideValue&;
  using namespace detail;
  static const std::vector<ConfigOverride> table = {
      {"fast",
       "",
       T::flag,
       "Every measured fast choice at once: --fast-registration --gmc registrar --decode grey (docs/fast-mode.md; "
       "options given next to it win); default off (the paper's mode)",
       {},
       [](PipelineConfig& c, V) {
         registration::apply_fast_registration(c.stabilo);
         c.tracker.gmc_method = GmcMethod::registrar;
         c.extraction.decode = pipeline::FrameDecode::grey;
       }},
      {"decode",
       "",
       T::text,
       "Decoded frames: bgr (the paper's pixels) or grey (4:2:0 video, yuv420p or yuvj420p: the decoder's luma plane, "
       "no colour conversion unless the detector needs colour; other formats decode to BGR); default bgr "
       "(extraction.decode)",
       {"bgr", "grey"},
       [](PipelineConfig& c, V v) {
         c.extraction.decode = parse_frame_decode(as_text(v), {"", 0, "--decode"});
       }},
      {"cut_frame_left",
       "",
       T::integer,
       "First frame processed = frames skipped at the start (frames); default 0 (processing.cut_frame_left)",
       {},
       [](PipelineConfig& c, V v) { c.processing.cut_frame_left = as_int(v); }},
      {"cut_frame_right",
       "",
       T::integer,
       "Last frame processed, inclusive (frame index); default: to the end (processing.cut_frame_right)",
       {},
       [](PipelineConfig& c, V v) { c.processing.cut_frame_right = as_int(v); }},
      {"output_folder",
       "o",
       T::text,
       "Output folder: a bare name is created next to the video, an absolute path is used as is; default 'results' "
       "(output.folder)",
       {},
       [](PipelineConfig& c, V v) { c.output.folder = as_text(v); }},
      {"model",
       "",
       T::text,
       "YOLOv8 ONNX detection model (instead of --detections); default none (extraction.model)",
       {},
       [](PipelineConfig& c, V v) { c.extraction.model = as_text(v); }},
      {"imgsz",
       "",
       T::integer,
       "Square network input of the ONNX model (px, multiple of 32); default 1920 (ultralytics.imgsz)",
       {},
       [](PipelineConfig& c, V v) { c.detection.imgsz = as_int32(v); }},
      {"conf",
       "",
       T::real,
       "Detection confidence threshold, keep score > this ([0, 1]); default 0.25 (ultralytics.conf)",
       {},
       [](PipelineConfig& c, V v) { c.detection.conf = as_real(v); }},
      {"iou",
       "",
       T::real,
       "NMS IoU threshold ([0, 1]); default 0.7 (ultralytics.iou)",
       {},
       [](PipelineConfig& c, V v) { c.detection.iou = as_real(v); }},
      {"max_det",
       "",
       T::integer,
       "Detections kept per frame after NMS (count); default 300 (ultralytics.max_det)",
       {},
       [](PipelineConfig& c, V v) { c.detection.max_det = as_int32(v); }},
      {"classes",
       "",
       T::integer_list,
       "Detected classes kept (class ids, e.g. 0 1 2 3); default all (ultralytics.classes)",
       {},
       [](PipelineConfig& c, V v) {
         const auto& l = std::get<std::vector<std::int64_t>>(v);
         c.detection.classes.assign(l.begin(), l.end());
       }},
      {"slice",
       "",
       T::integer,
       "Sliced inference: run the model on overlapping SIZE x SIZE tiles (px, >= 16) and merge (small vehicles at "
       "high altitude); default 0 = off (docs/sliced_inference.md)",
       {},
       [](PipelineConfig& c, V v) { c.detection.slice = as_int32(v); }},
      {"slice_overlap",
       "",
       T::real,
       "Overlap fraction of neighbouring tiles ([0, 0.9]); default 0.2",
       {},
       [](PipelineConfig& c, V v) { c.detection.slice_overlap = as_real(v); }},
      {"slice_merge",
       "",
       T::text,
       "Merge of the tiles' boxes: nmm (SAHI's greedy merging) or nms; default nmm",
       {"nmm", "nms"},
       [](PipelineConfig& c, V v) {
         c.detection.slice_merge = parse_slice_merge(as_text(v), {"", 0, "--slice-merge"});
       }},
      {"no_slice_full_frame",
       "",
       T::flag,
       "With --slice: no extra pass of the model on the whole frame; default: the pass runs",
       {},
       [](PipelineConfig& c, V) { c.detection.slice_full_frame = false; }},
      {"per_class_nms",
       "",
       T::flag,
       "Per-class NMS instead of class-agnostic; default off (ultralytics.agnostic_nms: true)",
       {},
       [](PipelineConfig& c, V) { c.detection.agnostic_nms = false; }},
      {"tracker",
       "",
       T::text,
       "Tracker: botsort, bytetrack, ocsort, deepocsort, fasttrack or tracktrack (docs/tracking.md); default botsort "
       "(tracker.active)",
       {std::begin(kTrackerNames), std::end(kTrackerNames)},
       [](PipelineConfig& c, V v) {
         c.tracker.active = parse_tracker_kind(as_text(v), {"", 0, "--tracker"});
       }},
      {"gmc",
       "",
       T::text,
       "Camera-motion compensation of the active tracker (BoT-SORT, Deep OC-SORT, TrackTrack): sparseOptFlow, none, "
       "or registrar (reuse the stabilisation homographies: one registration per frame); default sparseOptFlow for "
       "BoT-SORT (paper) and TrackTrack, registrar for Deep OC-SORT (tracker.<name>.gmc_method)",
       {std::begin(kGmcNames), std::end(kGmcNames)},
       [](PipelineConfig& c, V v) {
         c.tracker.set_active_gmc(parse_gmc_method(as_text(v), {"", 0, "--gmc"}));
       }},
      {"track_high_thresh",
       "",
       T::real,
       "High-detection score threshold of every tracker ([0, 1]); default per tracker: 0.5 BoT-SORT/ByteTrack, 0.6 "
       "OC-SORT, 0.25 FastTracker, 0.6 TrackTrack (tracker.<name>.track_high_thresh)",
       {},
       [](PipelineConfig& c, V v) {
         every_tracker(c, [&](auto& o) { o.track_high_thresh = as_real(v); });
         c.tracker.ocsort.det_thresh = c.tracker.deepocsort.det_thresh = as_real(v);
       }},
      {"track_low_thresh",
       "",
       T::real,
       "Low-detection score threshold of every tracker ([0, 1]); default 0.1 (0.25 TrackTrack)",
       {},
       [](PipelineConfig& c, V v) {
         every_tracker(c, [&](auto& o) { o.track_low_thresh = as_real(v); });
         c.tracker.ocsort.low_thresh = c.tracker.deepocsort.low_thresh = as_real(v);
       }},
      {"new_track_thresh",
       "",
       T::real,
       "Score needed to start a track ([0, 1]); default 0.6 (OC-SORT 0: any high detection)",
       {},
       [](PipelineConfig& c, V v) {
         every_tracker(c, [&](auto& o) { o.new_track_thresh = as_real(v); });
         c.tracker.ocsort.new_track_thresh = c.tracker.deepocsort.new_track_thresh = as_real(v);
       }},
      {"track_buffer",
       "",
       T::integer,
       "Frames a lost track is kept (frames at 30 fps; OC-SORT max_age); default 30",
       {},
       [](PipelineConfig& c, V v) {
         every_tracker(c, [&](auto& o) { o.track_buffer = as_int32(v); });
         c.tracker.ocsort.max_age = c.tracker.deepocsort.max_age = as_int32(v);
       }},
      {"match_thresh",
       "",
       T::real,
       "First-association cost limit ((0, 1]; 1 - IoU*score, for OC-SORT 1 - the IoU threshold); default 0.8 (OC-SORT "
       "0.7, TrackTrack 0.7)",
       {},
       [](PipelineConfig& c, V v) {
         every_tracker(c, [&](auto& o) { o.match_thresh = as_real(v); });
         c.tracker.ocsort.iou_threshold = c.tracker.deepocsort.iou_threshold = 1 - as_real(v);
       }},
      {"no_stabilize",
       "",
       T::flag,
       "Do not register frames; stabilised columns repeat the raw boxes; default: stabilise (extraction.stabilize)",
       {},
       [](PipelineConfig& c, V) { c.extraction.stabilize = false; }},
      {"no_save_stab",
       "",
       T::flag,
       "Do not write <stem>_vid_transf.txt; default: write it (extraction.save_stab)",
       {},
       [](PipelineConfig& c, V) { c.extraction.save_stab = false; }},
      {"min_track_length",
       "",
       T::integer,
       "Drop tracks with fewer rows (rows, >= 1); default 3 (extraction.min_track_length)",
       {},
       [](PipelineConfig& c, V v) { c.extraction.min_track_length = as_int(v); }},
      {"checkpoint_every",
       "",
       T::integer,
       "Write a checkpoint every N frames (atomic; a rerun of the same command resumes from it, outputs identical); "
       "0 = none; default 0 (extraction.checkpoint_every)",
       {},
       [](PipelineConfig& c, V v) { c.extraction.checkpoint_every = as_int(v); },
       0},
      {"detect_every",
       "",
       T::integer,
       "Run the detector on every N-th frame only (>= 1); the tracker's prediction and the camera motion carry the "
       "vehicles between, rows on every frame (every tracker); changes the output (accuracy per N: "
       "docs/performance.md); default 1 (extraction.detect_every)",
       {},
       [](PipelineConfig& c, V v) { c.extraction.detect_every = static_cast<int>(as_int(v)); },
       1},
      {"interpolate",
       "",
       T::flag,
       "Fill track gaps up to track_buffer frames by linear interpolation (adds is_interp); default off",
       {},
       [](PipelineConfig& c, V) { c.extraction.interpolate = true; }},
      {"detector",
       "",
       T::text,
       "Registration features: orb, sift, rsift, brisk, kaze, akaze; default orb (stabilo.detector_name)",
       {},
       [](PipelineConfig& c, V v) {
         registration::set_config_value(c.stabilo, "detector", as_text(v), {"", 0, "--detector"});
       }},
      {"max_features",
       "",
       T::integer,
       "Registration features per frame K (count); default 2000 (stabilo.max_features)",
       {},
       [](PipelineConfig& c, V v) { c.stabilo.max_features = as_int32(v); }},
      {"downsample",
       "",
       T::real,
       "Registration resize ratio ((0, 1]); default 0.5 (stabilo.downsample_ratio)",
       {},
       [](PipelineConfig& c, V v) { c.stabilo.downsample = as_real(v); }},
      {"matcher",
       "",
       T::text,
       "Registration matcher: bf (brute force, run as --matcher-impl says), flann, or simd (geotrack's exact SIMD "
       "Hamming or L2 k-NN whatever --matcher-impl says); default bf (stabilo.matcher_name)",
       {"bf", "flann", "simd"},
       [](PipelineConfig& c, V v) {
         registration::set_config_value(c.stabilo, "matcher", as_text(v), {"", 0, "--matcher"});
       }},
      {"estimator",
       "",
       T::text,
       "Registration robust fitter: opencv (cv::findHomography) or geotrack (own MAGSAC++); default opencv",
       {"opencv", "geotrack"},
       [](PipelineConfig& c, V v) {
         registration::set_config_value(c.stabilo, "estimator", as_text(v), {"", 0, "--estimator"});
       }},
      {"orb",
       "",
       T::text,
       "Registration ORB: geotrack (own SIMD ORB, cv::ORB's keypoints and descriptors bit for bit, ~2.5x less CPU), "
       "opencv (cv::ORB) or automatic (geotrack on CPUs with AVX2, else opencv); default automatic (stabilo.orb_impl)",
       {"opencv", "geotrack", "automatic"},
       [](PipelineConfig& c, V v) {
         registration::set_config_value(c.stabilo, "orb", as_text(v), {"", 0, "--orb"});
       }},
      {"matcher_impl",
       "",
       T::text,
       "What runs --matcher bf: geotrack (own exact SIMD k-NN, cv::BFMatcher's matches bit for bit), opencv "
       "(cv::BFMatcher) or automatic (geotrack on CPUs with AVX2, else opencv); default automatic "
       "(stabilo.matcher_impl)",
       {"opencv", "geotrack", "automatic"},
       [](PipelineConfig& c, V v) {
         registration::set_config_value(c.stabilo, "matcher_impl", as_text(v), {"", 0, "--matcher-impl"});
       }},
      {"fast_registration",
       "",
       T::flag,
       "Same as --matcher simd --estimator geotrack --orb geotrack (the fast registration policies); default off",
       {},
       [](PipelineConfig& c, V) { registration::apply_fast_registration(c.stabilo); }},
      {"ransac_method",
       "",
       T::integer,
       "OpenCV robust method code (8 RANSAC, 38 MAGSAC++, ...); default 38 (stabilo.ransac_method)",
       {},
       [](PipelineConfig& c, V v) { c.stabilo.method = as_int32(v); }},
      {"ransac_threshold",
       "",
       T::real,
       "Reprojection threshold (px); default 2.0 (stabilo.ransac_epipolar_threshold)",
       {},
       [](PipelineConfig& c, V v) { c.stabilo.threshold_px = as_real(v); }},
  };
  return table;
}

/// The override called `name`, or nullptr.
[[nodiscard]] inline const ConfigOverride* find_override(std::string_view name) {
  for (const auto& o : config_overrides())
    if (name == o.name) return &o;
  return nullptr;
}

/// Checks a value against its override (the text choices, the integer minimum).
/// @throws Error naming the option and the value.
inline void check_override(const ConfigOverride& o, const OverrideValue& v) {
  const SourceLocation where{"", 0, std::string(o.name)};
  constexpr const char* kinds[] = {"a flag (true or false)", "a whole number", "a number", "a word",
                                   "a list of whole numbers"};
  if (v.index() != static_cast<std::size_t>(o.type))
    throw make_error(where, std::string("expected ") + kinds[static_cast<int>(o.type)]);
  if (o.type == OverrideType::text && !o.choices.empty()) {
    const auto& s = std::get<std::string>(v);
    if (std::none_of(o.choices.begin(), o.choices.end(), [&](const char* c) { return s == c; })) {
      std::string list;
      for (const char* c : o.choices) list += (list.empty() ? "" : ", ") + std::string(c);
      throw make_error(where, "expected one of " + list, s);
    }
  }
  if (o.type == OverrideType::integer && std::get<std::int64_t>(v) < o.min_integer)
    throw make_error(where, "must be >= " + std::to_string(o.min_integer), std::to_string(std::get<std::int64_t>(v)));
}

/// Applies the given overrides to `cfg` in the table's order (not the order given).
/// @throws Error for an unknown name, a value of the wrong kind or outside its choices.
inline void apply_overrides(PipelineConfig& cfg, const std::vector<std::pair<std::string, OverrideValue>>& given) {
  for (const auto& [name, value] : given) {
    const ConfigOverride* o = find_override(name);
    if (o == nullptr) throw make_error({"", 0, name}, "unknown option");
    check_override(*o, value);
  }
  for (const auto& o : config_overrides())
    for (const auto& [name, value] : given)
      if (name == o.name && (o.type != OverrideType::flag || std::get<bool>(value))) o.apply(cfg, value);
}

}  // namespace geotrack::app
