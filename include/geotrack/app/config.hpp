// SPDX-License-Identifier: MIT
/// @file The extraction pipeline's sections of the YAML configuration, with the reference's key
/// names (geotrax_default.yaml): `processing`, `output`, `extraction`, `stabilo`, `tracker`,
/// `ultralytics` (detection), `georef` and `visualization`: one loader for every subcommand. Loading checks every key
/// against the reference schema (unknown keys are errors naming file, line and key); `to_yaml` prints the effective
/// values (`geotrack config --print`). Defaults are the paper's (library defaults).
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/app/config_keys.hpp"
#include "geotrack/app/yaml_values.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/detection/sliced.hpp"
#include "geotrack/pipeline/ffmpeg_source.hpp"
#include "geotrack/pipeline/video.hpp"
#include "geotrack/registration/config.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "geotrack/traffic/dimensions.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "geotrack/app/outputs.hpp"
#include "geotrack/app/presets.hpp"
#include "geotrack/app/tracker.hpp"

namespace geotrack::app {

/// The speed smoother of the georeferencing stage (`georef.filtering.filter_type`).
enum class SpeedSmoother : std::uint8_t { gaussian, savgol };
/// Where the orthophoto's georeference comes from (`georef.processing.geo_source`, geo-trax's
/// names): the GeoTIFF's tags, a parameter text file, or a parameter file plus the cut-out's centre.
enum class GeoSource : std::uint8_t { metadata_tif, text_file, center_text_file };

namespace detail {
inline constexpr const char* kSmootherNames[] = {"gaussian", "savgol"};
inline constexpr const char* kGeoSourceNames[] = {"metadata-tif", "text-file", "center-text-file"};
inline constexpr const char* kDecodeNames[] = {"bgr", "grey"};
inline constexpr const char* kSliceMergeNames[] = {"nms", "nmm"};
}  // namespace detail

[[nodiscard]] constexpr std::string_view to_string(SpeedSmoother k) noexcept {
  return detail::kSmootherNames[static_cast<int>(k)];
}
[[nodiscard]] constexpr std::string_view to_string(GeoSource k) noexcept {
  return detail::kGeoSourceNames[static_cast<int>(k)];
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline SpeedSmoother parse_speed_smoother(std::string_view s,
                                                        const SourceLocation& where = {"", 0, "filter_type"}) {
  return detail::parse_enum<SpeedSmoother>(detail::kSmootherNames, s, where, "must be gaussian or savgol");
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline GeoSource parse_geo_source(std::string_view s,
                                                const SourceLocation& where = {"", 0, "geo_source"}) {
  return detail::parse_enum<GeoSource>(detail::kGeoSourceNames, s, where,
                                       "must be metadata-tif, text-file or center-text-file");
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline pipeline::FrameDecode parse_frame_decode(std::string_view s,
                                                              const SourceLocation& where = {"", 0, "decode"}) {
  return detail::parse_enum<pipeline::FrameDecode>(detail::kDecodeNames, s, where, "expected bgr or grey");
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline detection::SliceMerge parse_slice_merge(std::string_view s,
                                                             const SourceLocation& where = {"", 0, "slice_merge"}) {
  return detail::parse_enum<detection::SliceMerge>(detail::kSliceMergeNames, s, where, "expected nmm or nms");
}

/// Detection settings (the reference's `ultralytics:` keys that apply to inference).
struct DetectionConfig {
  int imgsz = 1920;              ///< square network input (px)
  double conf = 0.25;            ///< confidence threshold, [0, 1]
  double iou = 0.7;              ///< NMS IoU threshold, [0, 1]
  int max_det = 300;             ///< detections kept per frame (Ultralytics default 300; geotrax_default.yaml 1000)
  std::vector<ClassId> classes;  ///< class filter (empty = all)
  bool agnostic_nms = true;      ///< class-agnostic NMS (paper)
  // Sliced inference (command-line only: --slice, --slice-overlap, --slice-merge, --no-slice-full-frame).
  int slice = 0;                                                   ///< tile size (px); 0 = no slicing
  double slice_overlap = 0.2;                                      ///< tile overlap fraction, [0, 0.9]
  detection::SliceMerge slice_merge = detection::SliceMerge::nmm;  ///< nmm (SAHI) or nms
  bool slice_full_frame = true;                                    ///< also run the model on the whole frame
};

/// Extraction settings (`extraction:`).
struct ExtractionConfig {
  std::string model;                  ///< detector model (ONNX for geotrack); '' = none
  bool stabilize = true;              ///< register frames and stabilise boxes
  bool save_stab = true;              ///< write `<stem>_vid_transf.txt`
  std::int64_t min_track_length = 3;  ///< tracks with fewer rows are dropped
  bool interpolate = false;           ///< fill gaps by linear interpolation (adds the is_interp column)
  /// geotrack extension: write a checkpoint every this many frames, so that a killed run resumes
  /// (docs/cluster.md); 0 = no checkpoints. Does not change the outputs.
  std::int64_t checkpoint_every = 0;
  /// geotrack extension: run the detector on every N-th frame only; the tracker's prediction and
  /// the camera motion carry the vehicles between (every tracker coasts); rows on every frame.
  /// 1 = every frame (the paper, default). Changes the output (docs/performance.md, "Detecting
  /// every N-th frame").
  int detect_every = 1;
  /// geotrack extension: what the decoder gives the pipeline: bgr (the paper's mode, default) or
  /// grey (4:2:0 video: the decoder's luma plane, no colour conversion unless a consumer needs
  /// colour; other formats decode to BGR; part of --fast, docs/fast-mode.md). Changes the output.
  pipeline::FrameDecode decode = pipeline::FrameDecode::bgr;
  traffic::AzimuthFilterEstimator::Options dimensions{};  ///< gsd, eps, r0, theta_bar, tau_c
};

/// Visualization settings (`visualization:`), the subset geotrack draws.
struct VisualizationConfig {
  int tail_length = 30;            ///< trail length (frames)
  int line_width = 2;              ///< box and trail stroke (px)
  std::vector<int> viz_mode{0};    ///< 0 original, 1 stabilised, 2 reference frame, 3/4 oriented boxes on 0/1
  double heading_smoothing = 15;   ///< modes 3, 4: Gaussian sigma of the heading's velocity (frames)
  double heading_min_speed = 0.5;  ///< modes 3, 4: heading held below this speed (px/frame)
  double edge_clip_margin = 3;     ///< modes 3, 4: a box this close to an edge (px) is cut to its detection box
  double edge_clip_smoothing = 5;  ///< accepted for geo-trax compatibility; geotrack does not smooth the clip rectangle
  bool show_conf = false, show_class_names = false, hide_labels = false, hide_tracks = false, hide_speed = false;
  std::string speed_unit = "km/h";    ///< km/h or mi/h
  double speed_deadzone = 1;          ///< speeds <= this are shown as 0 (speed_unit)
  std::vector<ClassId> class_filter;  ///< classes not drawn
};

/// Georeferencing settings (`georef:` transformation, filtering, processing; its `matching:` keys
/// are the orthophoto registration's, accepted and left to `geotrack georegister`).
struct GeorefConfig {
  std::string source_crs = "epsg:4326";                 ///< CRS of the orthophoto affine; only WGS84 is supported
  std::string target_crs = "epsg:5186";                 ///< local CRS (geo::crs_from_name)
  std::optional<double> cutout_width_px = 15000;        ///< original cut-out width for the centre-file source (px)
  SpeedSmoother filter_type = SpeedSmoother::gaussian;  ///< speed smoother; default gaussian (the paper)
  double kernel_size = 14;                              ///< Gaussian sigma or Savitzky-Golay window (frames)
  std::int64_t min_traj_length = 15;                    ///< output filter (non-interpolated rows)
  double visibility_margin = 4;                         ///< visibility flag margin (px)
  /// geotrack extension (`filtering.zero_standing`): standing vehicles read 0 km/h
  /// (traffic/standstill.hpp); false (default, the reference: the smoothed |diff| of the noise).
  bool zero_standing = false;
  std::int64_t ref_frame = 0;                 ///< reference frame of the stabilisation
  bool use_master = true, recompute = false;  ///< master-frame registration options
  std::optional<GeoSource> geo_source;        ///< the orthophoto parameters' kind; none = from the file
};

/// Every section the pipeline reads.
struct PipelineConfig {
  pipeline::FrameRange processing{};
  OutputNaming output{};
  ExtractionConfig extraction{};
  registration::RegistrationConfig stabilo{};
  TrackerConfig tracker{};
  DetectionConfig detection{};
  VisualizationConfig visualization{};
  GeorefConfig georef{};
  std::filesystem::path source;  ///< the file it was loaded from ('' = built-in defaults)
};

namespace detail {

inline bool key_known(const char* const* first, const char* const* last, const std::string& path) {
  return std::any_of(first, last, [&](const char* k) { return path == k; });
}
template <std::size_t N>
bool key_known(const char* const (&keys)[N], const std::string& path) {
  return key_known(keys, keys + N, path);
}

/// Walks a mapping and throws for the first key path not in the schema.
template <std::size_t N>
void check_keys(const YAML::Node& n, const char* const (&keys)[N], const std::string& section, const std::string& file,
                const std::string& prefix = {}) {
  if (!n.IsMap()) return;
  for (const auto& kv : n) {
    if (!kv.first.IsScalar()) throw make_error({file, kv.first.Mark().line + 1, section}, "a key must be a plain name");
    const std::string key = kv.first.as<std::string>();
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    const bool tau = path.rfind("dimension_estimation.tau_c.", 0) == 0;
    if (!tau && !key_known(keys, path))
      throw make_error({file, kv.first.Mark().line + 1, section + "." + path}, "unknown configuration key");
    if (kv.second.IsMap()) check_keys(kv.second, keys, section, file, path);
  }
}

}  // namespace detail

/// Applies a YAML document over `cfg` (keys absent keep their value). The sections geotrack does
/// not read (input, batch, plotting) are accepted as a whole.
/// @throws Error naming file, line and key for an unknown key, a wrong type or an unsupported value.
inline void apply_yaml(PipelineConfig& cfg, const YAML::Node& root, const std::string& file) {
  using detail::read;
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw make_error({file, 1}, "the configuration must be a YAML mapping");
  static constexpr const char* other_sections[] = {"input", "batch", "plotting"};
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw make_error({file, kv.first.Mark().line + 1}, "a section name must be a plain name");
    const std::string s = kv.first.as<std::string>();
    const YAML::Node n = kv.second;
    if (s == "processing") {
      detail::check_keys(n, keys::kProcessingKeys, s, file);
      read(n, "cut_frame_left", cfg.processing.cut_frame_left, s, file);
      if (n["cut_frame_right"] && n["cut_frame_right"].IsNull()) cfg.processing.cut_frame_right = -1;
      read(n, "cut_frame_right", cfg.processing.cut_frame_right, s, file);
    } else if (s == "output") {
      detail::check_keys(n, keys::kOutputKeys, s, file);
      read(n, "folder", cfg.output.folder, s, file);
      read(n, "tracks_postfix", cfg.output.tracks_postfix, s, file);
      read(n, "georeferenced_postfix", cfg.output.georeferenced_postfix, s, file);
      read(n, "stab_transform_postfix", cfg.output.stab_transform_postfix, s, file);
      read(n, "geo_transform_postfix", cfg.output.geo_transform_postfix, s, file);
      read(n, "visualization_postfix", cfg.output.visualization_postfix, s, file);
    } else if (s == "extraction") {
      detail::check_keys(n, keys::kExtractionKeys, s, file);
      auto& e = cfg.extraction;
      read(n, "model", e.model, s, file);
      read(n, "stabilize", e.stabilize, s, file);
      read(n, "save_stab", e.save_stab, s, file);
      read(n, "min_track_length", e.min_track_length, s, file);
      read(n, "interpolate", e.interpolate, s, file);
      read(n, "checkpoint_every", e.checkpoint_every, s, file);
      read(n, "detect_every", e.detect_every, s, file);
      detail::read_enum(n, "decode", e.decode, s, file, parse_frame_decode);
      if (const auto d = n["dimension_estimation"]; d && d.IsMap()) {
        const std::string w = s + ".dimension_estimation";
        read(d, "gsd", e.dimensions.gsd_m_per_px, w, file);
        read(d, "eps", e.dimensions.visibility.margin_px, w, file);
        read(d, "r0", e.dimensions.r_m, w, file);
        read(d, "theta_bar", e.dimensions.theta_bar_deg, w, file);
        if (const auto t = d["tau_c"]; t && t.IsMap()) {
          for (const auto& c : t) {
            const int cls = detail::get<int>(c.first, w + ".tau_c", file);
            const double kappa = detail::get<double>(c.second, w + ".tau_c." + std::to_string(cls), file);
            if (cls < 0)
              e.dimensions.kappa_unknown = kappa;
            else
              e.dimensions.kappa[cls] = kappa;
          }
        }
      }
    } else if (s == "stabilo") {
      detail::check_keys(n, keys::kStabiloKeys, s, file);
      // Reference key -> registration::set_config_value key.
      static constexpr std::pair<const char*, const char*> map[] = {{"clahe", "clahe"},
                                                                    {"downsample_ratio", "downsample"},
                                                                    {"detector_name", "detector"},
                                                                    {"max_features", "max_features"},
                                                                    {"ref_multiplier", "ref_multiplier"},
                                                                    {"sift_enable_precise_upscale", "precise_upscale"},
                                                                    {"matcher_name", "matcher"},
                                                                    {"filter_type", "filter"},
                                                                    {"filter_ratio", "ratio"},
                                                                    {"transformation_type", "model"},
                                                                    {"ransac_method", "method"},
                                                                    {"ransac_epipolar_threshold", "threshold"},
                                                                    {"ransac_max_iter", "max_iterations"},
                                                                    {"ransac_confidence", "confidence"},
                                                                    {"mask_use", "mask"},
                                                                    {"mask_margin_ratio", "mask_margin"},
                                                                    {"estimator", "estimator"},
                                                                    {"orb_impl", "orb"},
                                                                    {"matcher_impl", "matcher_impl"}};
      for (const auto& [yk, rk] : map) {
        const auto v = n[yk];
        if (!v || v.IsNull()) continue;
        registration::set_config_value(cfg.stabilo, rk, v.Scalar(), {file, v.Mark().line + 1, s + "." + yk});
      }
      if (n["gpu"] && detail::get<bool>(n["gpu"], s + ".gpu", file))
        throw make_error({file, n["gpu"].Mark().line + 1, s + ".gpu"}, "GPU registration is not available in geotrack",
                         "true");
    } else if (s == "tracker") {
      detail::check_keys(n, keys::kTrackerKeys, s, file);
      read_tracking_yaml(n, cfg.tracker, file);
    } else if (s == "ultralytics") {
      detail::check_keys(n, keys::kUltralyticsKeys, s, file);
      auto& d = cfg.detection;
      read(n, "imgsz", d.imgsz, s, file);
      read(n, "conf", d.conf, s, file);
      read(n, "iou", d.iou, s, file);
      read(n, "max_det", d.max_det, s, file);
      read(n, "agnostic_nms", d.agnostic_nms, s, file);
      if (const auto c = n["classes"]; c && !c.IsNull()) {
        d.classes.clear();
        if (c.IsSequence())
          for (const auto& x : c) d.classes.push_back(detail::get<ClassId>(x, s + ".classes", file));
        else
          d.classes.push_back(detail::get<ClassId>(c, s + ".classes", file));
      }
    } else if (s == "visualization") {
      detail::check_keys(n, keys::kVisualizationKeys, s, file);
      auto& v = cfg.visualization;
      read(n, "tail_length", v.tail_length, s, file);
      read(n, "line_width", v.line_width, s, file);
      if (const auto m = n["viz_mode"]; m && !m.IsNull()) {
        v.viz_mode.clear();
        if (m.IsSequence())
          for (const auto& x : m) v.viz_mode.push_back(detail::get<int>(x, s + ".viz_mode", file));
        else
          v.viz_mode.push_back(detail::get<int>(m, s + ".viz_mode", file));
      }
      read(n, "heading_smoothing", v.heading_smoothing, s, file);
      read(n, "heading_min_speed", v.heading_min_speed, s, file);
      read(n, "edge_clip_margin", v.edge_clip_margin, s, file);
      read(n, "edge_clip_smoothing", v.edge_clip_smoothing, s, file);
      read(n, "show_conf", v.show_conf, s, file);
      read(n, "show_class_names", v.show_class_names, s, file);
      read(n, "hide_labels", v.hide_labels, s, file);
      read(n, "hide_tracks", v.hide_tracks, s, file);
      read(n, "hide_speed", v.hide_speed, s, file);
      read(n, "speed_unit", v.speed_unit, s, file);
      read(n, "speed_deadzone", v.speed_deadzone, s, file);
      read(n, "class_filter", v.class_filter, s, file);
    } else if (s == "georef") {
      detail::check_keys(n, keys::kGeorefKeys, s, file);
      auto& g = cfg.georef;
      if (const auto t = n["transformation"]; t && t.IsMap()) {
        const std::string w = s + ".transformation";
        read(t, "source_crs", g.source_crs, w, file);
        read(t, "target_crs", g.target_crs, w, file);
        read(t, "cutout_width_px", g.cutout_width_px, w, file);
      }
      if (const auto f = n["filtering"]; f && f.IsMap()) {
        const std::string w = s + ".filtering";
        detail::read_enum(f, "filter_type", g.filter_type, w, file, parse_speed_smoother);
        read(f, "kernel_size", g.kernel_size, w, file);
        read(f, "min_traj_length", g.min_traj_length, w, file);
        read(f, "visibility_margin", g.visibility_margin, w, file);
        read(f, "zero_standing", g.zero_standing, w, file);
      }
      if (const auto pr = n["processing"]; pr && pr.IsMap()) {
        const std::string w = s + ".processing";
        read(pr, "ref_frame", g.ref_frame, w, file);
        read(pr, "use_master", g.use_master, w, file);
        read(pr, "recompute", g.recompute, w, file);
        if (const auto v = pr["geo_source"]; v && v.IsNull())
          g.geo_source.reset();
        else if (v) {
          GeoSource src{};
          detail::read_enum(pr, "geo_source", src, w, file, parse_geo_source);
          g.geo_source = src;
        }
      }
    } else if (std::none_of(std::begin(other_sections), std::end(other_sections),
                            [&](const char* o) { return s == o; })) {
      throw make_error({file, kv.first.Mark().line + 1, s}, "unknown configuration section");
    }
  }
}

/// Checks the values that the policies' own validation does not cover.
/// @throws Error naming the key.
inline void validate(const PipelineConfig& c) {
  pipeline::validate(c.processing);
  validate(c.tracker, c.source.string());
  if (c.detection.slice != 0) {
    if (c.detection.slice < 16)
      throw make_error({"", 0, "--slice"}, "must be 0 (off) or >= 16 px", value_text(c.detection.slice));
    if (!(c.detection.slice_overlap >= 0 && c.detection.slice_overlap <= 0.9))
      throw make_error({"", 0, "--slice-overlap"}, "must be in [0, 0.9]", value_text(c.detection.slice_overlap));
  }
  if (c.extraction.checkpoint_every < 0)
    throw make_error({c.source.string(), 0, "extraction.checkpoint_every"}, "must be >= 0 (0 = no checkpoints)",
                     value_text(c.extraction.checkpoint_every));
  if (c.extraction.detect_every < 1)
    throw make_error({c.source.string(), 0, "extraction.detect_every"}, "must be >= 1 (1 = every frame)",
                     value_text(c.extraction.detect_every));
  if (c.extraction.min_track_length < 1)
    throw make_error({c.source.string(), 0, "extraction.min_track_length"}, "must be >= 1",
                     value_text(c.extraction.min_track_length));
  registration::validate(c.stabilo);
  traffic::AzimuthFilterEstimator::validate(c.extraction.dimensions);
  const auto& geo = c.georef;
  const std::string f = c.source.string();
  if (geo.min_traj_length < 0)
    throw make_error({f, 0, "georef.filtering.min_traj_length"}, "must be >= 0", value_text(geo.min_traj_length));
  if (!(geo.kernel_size >= 1 && geo.kernel_size <= 1000))
    throw make_error({f, 0, "georef.filtering.kernel_size"}, "must be in [1, 1000] frames",
                     value_text(geo.kernel_size));
  if (geo.source_crs != "epsg:4326" && geo.source_crs != "EPSG:4326")
    throw make_error({f, 0, "georef.transformation.source_crs"}, "only epsg:4326 (WGS84) is supported", geo.source_crs);
}

/// The post-processing options of the georeferencing stage (frame size and fps from the caller).
/// @throws Error for values outside their ranges (naming the YAML key).
[[nodiscard]] inline traffic::PostprocessOptions postprocess_options(const PipelineConfig& c, double width_px,
                                                                     double height_px, double fps) {
  validate(c);
  traffic::PostprocessOptions o;
  o.visibility = {width_px, height_px, c.georef.visibility_margin};
  o.kinematics.fps = fps;
  o.output_filter.min_rows = c.georef.min_traj_length;
  o.min_track.min_rows = c.extraction.min_track_length;
  o.interpolate = c.extraction.interpolate;
  o.zero_standing = c.georef.zero_standing;
  traffic::validate(o);
  return o;
}
/// The dimension estimator's options with the frame size filled in.
[[nodiscard]] inline traffic::AzimuthFilterEstimator::Options dimension_options(const PipelineConfig& c,
                                                                                double width_px, double height_px) {
  auto d = c.extraction.dimensions;
  d.visibility.frame_width_px = width_px, d.visibility.frame_height_px = height_px;
  return d;
}
/// Savitzky-Golay window from georef.filtering.kernel_size: the odd number at or above it.
[[nodiscard]] inline int savgol_window(const PipelineConfig& c) {
  const int k = static_cast<int>(std::lround(c.georef.kernel_size));
  return k % 2 == 1 ? k : k + 1;
}

/// Loads a YAML file, or a built-in preset by name (default, confident, lenient, stable; a file
/// of that name in the working folder wins), over the defaults.
/// @throws Error naming the file (and line, key).
[[nodiscard]] inline PipelineConfig load_pipeline_config(const std::filesystem::path& file) {
  PipelineConfig cfg;
  if (file.empty()) return cfg;
  if (!std::filesystem::exists(file) && is_preset_name(file.string())) {
    const Preset* p = find_preset(file.string());
    const std::string label = "preset:" + std::string(p->name);
    YAML::Node root;
    try {
      root = YAML::Load(std::string(p->text));
    } catch (const YAML::Exception& e) {
      throw make_error({label, e.mark.line + 1}, "YAML syntax error: " + e.msg);
    }
    apply_yaml(cfg, root, label);
    cfg.source = label;
    validate(cfg);
    return cfg;
  }
  if (!std::filesystem::exists(file))
    throw make_error({file.string()}, "configuration file not found (presets: default, confident, lenient, stable)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw make_error({file.string(), e.mark.line + 1}, "YAML syntax error: " + e.msg);
  }
  try {
    apply_yaml(cfg, root, file.string());
  } catch (const YAML::Exception& e) {  // what the checks above do not foresee still names the file
    throw make_error({file.string(), e.mark.line + 1}, "unusable configuration: " + e.msg);
  }
  cfg.source = file;
  try {
    validate(cfg);
  } catch (const Error& e) {  // the policies' own checks know the key, not the file
    if (std::string_view(e.what()).find(file.string()) != std::string_view::npos) throw;
    throw Error(file.string() + ": " + e.what());
  }
  return cfg;
}

/// The effective configuration as YAML with the reference's key names.
[[nodiscard]] inline std::string to_yaml(const PipelineConfig& c) {
  YAML::Emitter y;
  y.SetDoublePrecision(15);
  y << YAML::BeginMap;
  y << YAML::Key << "processing" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "cut_frame_left" << YAML::Value << c.processing.cut_frame_left;
  y << YAML::Key << "cut_frame_right" << YAML::Value;
  if (c.processing.cut_frame_right < 0)
    y << YAML::Null;
  else
    y << c.processing.cut_frame_right;
  y << YAML::EndMap;
  y << YAML::Key << "output" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "folder" << YAML::Value << c.output.folder;
  y << YAML::Key << "tracks_postfix" << YAML::Value << c.output.tracks_postfix;
  y << YAML::Key << "georeferenced_postfix" << YAML::Value << c.output.georeferenced_postfix;
  y << YAML::Key << "stab_transform_postfix" << YAML::Value << c.output.stab_transform_postfix;
  y << YAML::Key << "geo_transform_postfix" << YAML::Value << c.output.geo_transform_postfix;
  y << YAML::Key << "visualization_postfix" << YAML::Value << c.output.visualization_postfix;
  y << YAML::EndMap;
  const auto& e = c.extraction;
  y << YAML::Key << "extraction" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "model" << YAML::Value;
  if (e.model.empty())
    y << YAML::Null;
  else
    y << e.model;
  y << YAML::Key << "stabilize" << YAML::Value << e.stabilize << YAML::Key << "save_stab" << YAML::Value << e.save_stab;
  y << YAML::Key << "min_track_length" << YAML::Value << e.min_track_length;
  y << YAML::Key << "interpolate" << YAML::Value << e.interpolate;
  y << YAML::Key << "checkpoint_every" << YAML::Value << e.checkpoint_every;
  y << YAML::Key << "detect_every" << YAML::Value << e.detect_every;
  y << YAML::Key << "decode" << YAML::Value << std::string(pipeline::to_string(e.decode));
  y << YAML::Key << "dimension_estimation" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "gsd" << YAML::Value << e.dimensions.gsd_m_per_px << YAML::Key << "eps" << YAML::Value
    << e.dimensions.visibility.margin_px;
  y << YAML::Key << "r0" << YAML::Value << e.dimensions.r_m << YAML::Key << "theta_bar" << YAML::Value
    << e.dimensions.theta_bar_deg;
  y << YAML::Key << "tau_c" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : e.dimensions.kappa) y << YAML::Key << k << YAML::Value << v;
  y << YAML::Key << -1 << YAML::Value << e.dimensions.kappa_unknown << YAML::EndMap << YAML::EndMap << YAML::EndMap;
  const auto& s = c.stabilo;
  y << YAML::Key << "stabilo" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "clahe" << YAML::Value << s.clahe << YAML::Key << "downsample_ratio" << YAML::Value << s.downsample;
  y << YAML::Key << "detector_name" << YAML::Value << std::string(registration::to_string(s.detector));
  y << YAML::Key << "max_features" << YAML::Value << s.max_features << YAML::Key << "ref_multiplier" << YAML::Value
    << s.ref_multiplier;
  y << YAML::Key << "sift_enable_precise_upscale" << YAML::Value << s.sift_precise_upscale;
  y << YAML::Key << "matcher_name" << YAML::Value << std::string(registration::to_string(s.matcher));
  y << YAML::Key << "estimator" << YAML::Value << std::string(registration::to_string(s.estimator));
  y << YAML::Key << "orb_impl" << YAML::Value << std::string(registration::to_string(s.orb));
  y << YAML::Key << "matcher_impl" << YAML::Value << std::string(registration::to_string(s.matcher_impl));
  y << YAML::Key << "filter_type" << YAML::Value
    << std::string(s.filter == matching::FilterKind::ratio  ? "ratio"
                   : s.filter == matching::FilterKind::none ? "none"
                                                            : "distance");
  y << YAML::Key << "filter_ratio" << YAML::Value << s.ratio;
  y << YAML::Key << "transformation_type" << YAML::Value
    << std::string(s.model == robust::ModelKind::projective ? "projective"
                   : s.model == robust::ModelKind::affine   ? "affine"
                                                            : "similarity");
  y << YAML::Key << "ransac_method" << YAML::Value << s.method << YAML::Key << "ransac_epipolar_threshold"
    << YAML::Value << s.threshold_px;
  y << YAML::Key << "ransac_max_iter" << YAML::Value << s.max_iterations << YAML::Key << "ransac_confidence"
    << YAML::Value << s.confidence;
  y << YAML::Key << "mask_use" << YAML::Value << s.mask << YAML::Key << "mask_margin_ratio" << YAML::Value
    << s.mask_margin;
  y << YAML::EndMap;
  emit_tracking_yaml(y, c.tracker);
  const auto& d = c.detection;
  y << YAML::Key << "ultralytics" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "imgsz" << YAML::Value << d.imgsz << YAML::Key << "conf" << YAML::Value << d.conf;
  y << YAML::Key << "iou" << YAML::Value << d.iou << YAML::Key << "max_det" << YAML::Value << d.max_det;
  y << YAML::Key << "classes" << YAML::Value << YAML::Flow << d.classes;
  y << YAML::Key << "agnostic_nms" << YAML::Value << d.agnostic_nms << YAML::EndMap;
  const auto& g = c.georef;
  const auto null_or = [&y](const auto& opt) {
    if (opt)
      y << *opt;
    else
      y << YAML::Null;
  };
  y << YAML::Key << "georef" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "transformation" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "source_crs" << YAML::Value << g.source_crs << YAML::Key << "target_crs" << YAML::Value
    << g.target_crs;
  y << YAML::Key << "cutout_width_px" << YAML::Value;
  null_or(g.cutout_width_px);
  y << YAML::EndMap << YAML::Key << "filtering" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "filter_type" << YAML::Value << std::string(to_string(g.filter_type)) << YAML::Key << "kernel_size"
    << YAML::Value << g.kernel_size;
  y << YAML::Key << "min_traj_length" << YAML::Value << g.min_traj_length;
  y << YAML::Key << "visibility_margin" << YAML::Value << g.visibility_margin;
  y << YAML::Key << "zero_standing" << YAML::Value << g.zero_standing;
  y << YAML::EndMap << YAML::Key << "processing" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "ref_frame" << YAML::Value << g.ref_frame << YAML::Key << "use_master" << YAML::Value
    << g.use_master;
  y << YAML::Key << "recompute" << YAML::Value << g.recompute << YAML::Key << "geo_source" << YAML::Value;
  if (g.geo_source)
    y << std::string(to_string(*g.geo_source));
  else
    y << YAML::Null;
  y << YAML::EndMap << YAML::EndMap;
  const auto& v = c.visualization;
  y << YAML::Key << "visualization" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "tail_length" << YAML::Value << v.tail_length << YAML::Key << "line_width" << YAML::Value
    << v.line_width;
  y << YAML::Key << "viz_mode" << YAML::Value << YAML::Flow << v.viz_mode;
  y << YAML::Key << "heading_smoothing" << YAML::Value << v.heading_smoothing << YAML::Key << "heading_min_speed"
    << YAML::Value << v.heading_min_speed;
  y << YAML::Key << "edge_clip_margin" << YAML::Value << v.edge_clip_margin << YAML::Key << "edge_clip_smoothing"
    << YAML::Value << v.edge_clip_smoothing;
  y << YAML::Key << "show_conf" << YAML::Value << v.show_conf << YAML::Key << "show_class_names" << YAML::Value
    << v.show_class_names;
  y << YAML::Key << "hide_labels" << YAML::Value << v.hide_labels << YAML::Key << "hide_tracks" << YAML::Value
    << v.hide_tracks;
  y << YAML::Key << "hide_speed" << YAML::Value << v.hide_speed << YAML::Key << "speed_unit" << YAML::Value
    << v.speed_unit;
  y << YAML::Key << "speed_deadzone" << YAML::Value << v.speed_deadzone;
  y << YAML::Key << "class_filter" << YAML::Value << YAML::Flow << v.class_filter << YAML::EndMap;
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

}  // namespace geotrack::app
