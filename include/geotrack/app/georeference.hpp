// SPDX-License-Identifier: MIT
/// @file The georeference stage as a typed library call (docs/georeferencing.md): a track table ->
/// the dataset table through one of four tiers, `ortho` (geo::Chain, paper §3.5), `telemetry`
/// (the flight log's camera over a flat ground), `gcp` (control points or known distances) or
/// `scale` (metres per pixel), with the post-processing chain of reference/postprocessing.md,
/// the optional uncertainty columns (docs/uncertainty.md) and the provenance document.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "geotrack/app/config.hpp"
#include "geotrack/core/homography_check.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/gcp.hpp"
#include "geotrack/geo/planar.hpp"
#include "geotrack/geo/telemetry.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/gcp.hpp"
#include "geotrack/geo/geotiff.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/io/reg_sigma.hpp"
#include "geotrack/io/segmentation.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/error_draws.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/uncertainty.hpp"
#include "geotrack/traffic/unlocated.hpp"
#include "geotrack/version.hpp"

namespace geotrack::app {

/// The georeferencing tier (`--geo-source`): `automatic` picks the best one the inputs allow.
enum class GeoTier : std::uint8_t { automatic, ortho, telemetry, gcp, scale };
/// The kind of the orthophoto parameters (`--ortho-format`): a parameter text file, a large
/// orthophoto's text file plus a cut-out's centre file, or a GeoTIFF's tags.
enum class OrthoFormat : std::uint8_t { text, center, geotiff };

namespace detail {
inline constexpr const char* kGeoTierNames[] = {"auto", "ortho", "telemetry", "gcp", "scale"};
inline constexpr const char* kOrthoFormatNames[] = {"text", "center", "geotiff"};
inline constexpr const char* kBoundaryNames[] = {"reflect", "mirror", "nearest", "constant", "interp"};
}  // namespace detail

[[nodiscard]] constexpr std::string_view to_string(GeoTier t) noexcept {
  return detail::kGeoTierNames[static_cast<int>(t)];
}
[[nodiscard]] constexpr std::string_view to_string(OrthoFormat f) noexcept {
  return detail::kOrthoFormatNames[static_cast<int>(f)];
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline GeoTier parse_geo_tier(std::string_view s, const SourceLocation& where = {"", 0, "--geo-source"}) {
  return detail::parse_enum<GeoTier>(detail::kGeoTierNames, s, where, "expected auto, ortho, telemetry, gcp or scale");
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline OrthoFormat parse_ortho_format(std::string_view s,
                                                    const SourceLocation& where = {"", 0, "--ortho-format"}) {
  return detail::parse_enum<OrthoFormat>(detail::kOrthoFormatNames, s, where, "expected text, center or geotiff");
}

/// Everything one georeferencing run needs. Defaults are the program's (and the paper's); an
/// empty path or an unset optional means "not given". Keys in error messages are the program's
/// option names (`--scale`, `--frame-size`, ...). In Python this is geotrack.GeoreferenceConfig,
/// whose attributes are the field names (geotrack.georeference also takes the option names).
struct GeoreferenceConfig {
  // --- the pipeline configuration and its overrides
  PipelineConfig pipeline{};                             ///< the YAML configuration (georef, extraction sections)
  std::string crs;                                       ///< local CRS (geo::crs_from_name); '' = georef.target_crs
  std::optional<std::int64_t> min_traj_length;           ///< rows; unset = georef.filtering.min_traj_length
  std::optional<SpeedSmoother> smoother;                 ///< unset = georef.filtering.filter_type
  std::optional<traffic::smoothing::Boundary> boundary;  ///< unset = the smoother's default
  bool interpolate = false;                              ///< fill track gaps (sets extraction.interpolate)
  bool zero_standing = false;       ///< standing vehicles read 0 km/h (sets georef.filtering.zero_standing)
  bool recompute = false;           ///< rerun min_track_length, class vote and pixel dimensions
  bool naive_dimensions = false;    ///< with recompute: mean box sides (paper §4.1 baseline)
  bool inclusive_min_traj = false;  ///< also drop vehicles with exactly min_traj_length rows
  // --- the video
  int frame_width_px = 3840, frame_height_px = 2160;  ///< video frame size (px), > 0
  double fps = 29.97002997;                           ///< video frame rate (frames/s), > 0
  // --- inputs
  std::filesystem::path tracks;        ///< the track file the table came from (provenance, _reg_sigma.txt beside it)
  std::filesystem::path vid_transf;    ///< per-frame homographies, checked against the track frames
  std::filesystem::path flight_log;    ///< CSV or DJI .srt: Timestamp and the telemetry tier's camera
  std::filesystem::path segmentation;  ///< road segmentation CSV (orthophoto px)
  GeoTier geo_source = GeoTier::automatic;  ///< the tier
  // --- ortho tier
  std::filesystem::path geo_transf;         ///< H_ref->ortho file (9 values)
  std::optional<Homography> ref_to_ortho;   ///< H_ref->ortho in memory (replaces geo_transf)
  std::filesystem::path ortho_params;       ///< text file, large-orthophoto text file (center) or GeoTIFF
  std::optional<OrthoFormat> ortho_format;  ///< unset = georef.processing.geo_source, else from the file
  std::filesystem::path ortho_center;       ///< the cut-out's centre file (center format)
  double ortho_width_px = 0;                ///< width of the cut-out image used (px; center format)
  bool pixel_is_area = false;               ///< GeoTIFF PixelIsPoint: shift the origin half a pixel like GDAL
  double ortho_sigma_px = 1.04;             ///< corner error of H_ref->ortho (ortho px, per axis)
  double ortho_abs_sigma_m = 0;             ///< the orthophoto's own absolute error (m, per axis)
  // --- telemetry tier (0 / unset = from the flight log or the camera table)
  std::string camera;                          ///< camera model name (geo::camera tables); '' = the log's, else mavic3
  double sensor_w_mm = 0, sensor_h_mm = 0;     ///< sensor size (mm), both > 0 to override the table
  double focal_mm = 0;                         ///< real focal length (mm)
  double focal_35mm = 0;                       ///< 35 mm-equivalent focal length (mm)
  bool focal_is_real = false;                  ///< the log's focal_len is the real focal length
  double video_fraction = 0;                   ///< fraction of the sensor width the video spans, (0, 1]
  double altitude_m = 0;                       ///< camera height above the ground (m)
  double ground_height_m = 0;                  ///< height of the road above the take-off point (m)
  std::optional<double> yaw_deg;               ///< bearing of the image's up direction (deg clockwise from north)
  std::optional<double> pitch_deg;             ///< gimbal pitch (deg, -90 = nadir)
  std::optional<double> roll_deg;              ///< tilt of the optical axis toward image right (deg)
  std::optional<FrameIndex> telemetry_frame;   ///< flight-log frame of the pose; unset = georef ref_frame
  geo::TelemetryTolerances telemetry_sigma{};  ///< the telemetry error model
  // --- gcp tier
  std::filesystem::path gcp;      ///< control-point or known-distance CSV
  geo::GcpOptions gcp_options{};  ///< model (auto), point and survey sd
  // --- scale tier
  double scale_m_per_px = 0;      ///< metres per reference-frame pixel, > 0
  double scale_sigma_rel = 0.02;  ///< relative sd of the scale
  // --- uncertainty columns
  bool uncertainty = false;                           ///< add Position/Speed/Length/Width_Sigma
  std::filesystem::path reg_sigma_file;               ///< per-frame registration error; '' = beside the track file
  double reg_sigma_px = 0.3;                          ///< registration error of frames without an estimate (px)
  traffic::UncertaintyOptions uncertainty_options{};  ///< detector noise (fps is the run's)
  /// Realisations of the errors (traffic::draw_errors; GeoreferenceResult::draws, written to
  /// `<out>.draws.csv`); 0 = none. Implies `uncertainty`. 12 bytes per row and draw in memory.
  std::size_t error_draws = 0;
  std::uint32_t error_draw_seed = 1;  ///< seed of the draws
};

/// Checks the configuration's own values (the pipeline configuration's are checked by
/// effective_pipeline). @throws Error naming the key and the value.
inline void validate(const GeoreferenceConfig& c) {
  if (!(c.frame_width_px > 0 && c.frame_height_px > 0))
    throw make_error({"", 0, "--frame-size"}, "expected WxH in pixels",
                     std::to_string(c.frame_width_px) + "x" + std::to_string(c.frame_height_px));
  if (!(c.fps > 0)) throw make_error({"", 0, "--fps"}, "must be > 0 frames/s", value_text(c.fps));
  if (c.error_draws > 100000)
    throw make_error({"", 0, "--error-draws"}, "must be in [0, 100000]", std::to_string(c.error_draws));
  if (c.ortho_width_px < 0) throw make_error({"", 0, "--ortho-width"}, "must be >= 0 px", value_text(c.ortho_width_px));
  if (c.video_fraction < 0 || c.video_fraction > 1)
    throw make_error({"", 0, "--video-fraction"}, "must be in (0, 1]", value_text(c.video_fraction));
  if (c.scale_m_per_px < 0) throw make_error({"", 0, "--scale"}, "must be > 0 m/px", value_text(c.scale_m_per_px));
  if ((c.sensor_w_mm > 0) != (c.sensor_h_mm > 0))
    throw make_error({"", 0, "--sensor-mm"}, "expected WxH in millimetres",
                     value_text(c.sensor_w_mm) + "x" + value_text(c.sensor_h_mm));
}

/// The pipeline configuration with the run's overrides (crs, min_traj_length, interpolate,
/// zero_standing, smoother) applied. @throws Error naming the YAML key and the value.
[[nodiscard]] inline PipelineConfig effective_pipeline(const GeoreferenceConfig& c) {
  PipelineConfig cfg = c.pipeline;
  if (!c.crs.empty()) cfg.georef.target_crs = c.crs;
  if (c.min_traj_length) cfg.georef.min_traj_length = *c.min_traj_length;
  if (c.interpolate) cfg.extraction.interpolate = true;
  if (c.zero_standing) cfg.georef.zero_standing = true;
  if (c.smoother) cfg.georef.filter_type = *c.smoother;
  validate(cfg);
  return cfg;
}

/// The first frame of `tracks` (other than the reference frame) without a homography in `hs`,
/// or -1 when every frame has one (or `hs` is empty).
[[nodiscard]] inline FrameIndex first_frame_without_homography(const TrackTable& tracks,
                                                               const io::FrameHomographies& hs, FrameIndex ref_frame) {
  if (hs.empty()) return -1;
  for (std::size_t i = 0; i < tracks.size(); ++i)
    if (tracks.frame[i] != ref_frame && !hs.count(tracks.frame[i])) return tracks.frame[i];
  return -1;
}

/// A flight log: a DJI .srt (at `fps`) or a CSV flight log. @throws Error naming the file.
[[nodiscard]] inline io::FlightLog read_any_flight_log(const std::filesystem::path& path, double fps) {
  const auto ext = path.extension().string();
  if (ext == ".srt" || ext == ".SRT") return io::read_dji_srt(path.string(), {.fps = fps});
  return io::read_flight_log(path.string());
}

/// The ortho tier's chain: H_ref->ortho (ref_to_ortho, else the geo_transf file), the
/// orthophoto affine (text, centre or GeoTIFF parameters, chosen by ortho_format, the
/// configuration's geo_source or the file) and the local CRS of `cfg` (effective_pipeline).
/// @throws Error naming the file or option; for a homography that degenerates over the frame.
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
[[nodiscard]] geo::Chain ortho_chain(const GeoreferenceConfig& a, const PipelineConfig& cfg) {
  const Homography h = a.ref_to_ortho ? *a.ref_to_ortho : io::read_geo_transf(a.geo_transf.string());
  const double W = a.frame_width_px, H = a.frame_height_px;
  if (const auto chk = check_frame_homography(h, W, H); !chk)  // docs/security.md: degenerate geometry
    throw make_error({a.ref_to_ortho ? std::string("the reference -> orthophoto homography") : a.geo_transf.string()},
                     "cannot georeference a " + std::to_string(a.frame_width_px) + "x" +
                         std::to_string(a.frame_height_px) + " frame: " + chk.reason);
  std::optional<OrthoFormat> format = a.ortho_format;
  if (!format && cfg.georef.geo_source) {
    const GeoSource g = *cfg.georef.geo_source;
    format = g == GeoSource::metadata_tif       ? OrthoFormat::geotiff
             : g == GeoSource::center_text_file ? OrthoFormat::center
                                                : OrthoFormat::text;
  }
  if (!format) {
    const auto ext = a.ortho_params.extension().string();
    format = ext == ".tif" || ext == ".tiff" ? OrthoFormat::geotiff
             : !a.ortho_center.empty()       ? OrthoFormat::center
                                             : OrthoFormat::text;
  }
  const std::string params = a.ortho_params.string();
  geo::OrthoAffine affine;
  switch (*format) {
    case OrthoFormat::text:
      affine = geo::read_ortho_text(params);
      break;
    case OrthoFormat::center: {
      if (a.ortho_center.empty())
        throw make_error({"", 0, "--ortho-center"}, "the center format needs the cut-out's centre file");
      if (!(a.ortho_width_px > 0))
        throw make_error({"", 0, "--ortho-width"}, "the center format needs the cut-out image width (px)");
      const double original = cfg.georef.cutout_width_px.value_or(a.ortho_width_px);
      affine = geo::affine_from_center(geo::read_ortho_text(params), geo::read_ortho_center(a.ortho_center.string()),
                                       original, a.ortho_width_px);
      break;
    }
    case OrthoFormat::geotiff:
      try {
        affine = geo::affine_from_geotiff(geo::read_geotiff_tags(params), a.pixel_is_area);
      } catch (const Error& e) {  // the tags' checks name no file
        if (std::string_view(e.what()).find(params) != std::string_view::npos) throw;
        throw Error(params + ": " + e.what());
      }
      break;
  }
  return geo::Chain(h, affine, geo::crs_from_name(cfg.georef.target_crs));
}

/// A tier ready to run: its georeferencer, error model and provenance (why it was chosen, its
/// inputs and model). `crs_label` names the frame of Local_X/Local_Y.
struct Georeferencer {
  GeoTier tier = GeoTier::ortho;  ///< the tier chosen (never automatic)
  std::string reason;             ///< why it was chosen
  std::variant<geo::Chain, geo::PlanarGeoreferencer> geo;
  traffic::PositionModel error;
  nlohmann::ordered_json provenance;
  std::string crs_label;
};

namespace detail {

/// The orthophoto tier: the chain H_ref->ortho, the orthophoto's affine, WGS84 and the local CRS.
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
void ortho_tier(Georeferencer& t, const GeoreferenceConfig& a, const PipelineConfig& cfg,
                const geo::TransverseMercatorCrs& crs) {
  auto& p = t.provenance;
  const double W = a.frame_width_px, H = a.frame_height_px;
  const geo::Chain chain = ortho_chain(a, cfg);
  t.error = geo::ortho_error_model(chain, W, H, a.ortho_sigma_px, a.ortho_abs_sigma_m);
  t.geo = chain;
  p["local_frame"] = crs.options().name;
  p["inputs"] = {{"geo_transf", a.geo_transf.string()}, {"ortho_params", a.ortho_params.string()}};
  p["error_model"] = {{"ortho_sigma_px", a.ortho_sigma_px}, {"ortho_abs_sigma_m", a.ortho_abs_sigma_m}};
  p["lat_lon"] = "known";
}

/// The telemetry tier: the camera's pose at frame `ref` from the flight log (or the options).
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
void telemetry_tier(Georeferencer& t, const GeoreferenceConfig& a, const io::FlightLog* log, FrameIndex ref,
                    const geo::TransverseMercatorCrs& crs) {
  auto& p = t.provenance;
  const double W = a.frame_width_px, H = a.frame_height_px;
  geo::TelemetryOptions to;
  to.camera = a.camera;
  if (a.sensor_w_mm > 0 && a.sensor_h_mm > 0) to.sensor_w_mm = a.sensor_w_mm, to.sensor_h_mm = a.sensor_h_mm;
  if (a.focal_mm > 0) to.focal_mm = a.focal_mm;
  if (a.focal_35mm > 0) to.focal_35mm = a.focal_35mm;
  to.log_focal_is_35mm = !a.focal_is_real;
  if (a.video_fraction > 0) to.video_width_fraction = a.video_fraction;
  if (a.altitude_m > 0) to.height_m = a.altitude_m;
  to.ground_height_m = a.ground_height_m;
  if (a.yaw_deg && std::isfinite(*a.yaw_deg)) to.yaw_deg = *a.yaw_deg;
  if (a.pitch_deg && std::isfinite(*a.pitch_deg)) to.pitch_deg = *a.pitch_deg;
  if (a.roll_deg && std::isfinite(*a.roll_deg)) to.roll_deg = *a.roll_deg;
  const io::FlightLog empty;
  const geo::TelemetryInputs in = geo::telemetry_inputs(log ? *log : empty, ref, W, H, to);
  if (in.status != Status::ok)
    throw make_error({a.flight_log.string(), 0, "rel_alt"},
                     "the telemetry tier cannot run: " + in.notes.back() + " (give --altitude M)");
  geo::TelemetryTolerances tol = a.telemetry_sigma;
  tol.position_decimals = in.position_decimals;
  const geo::TelemetryTier tt = geo::telemetry_tier(in.pose, crs, tol);
  if (tt.status != Status::ok) throw make_error({"", 0, "telemetry"}, tt.note);
  t.geo = tt.georeferencer;
  t.error = tt.error;
  p["local_frame"] =
      tt.frame == geo::LocalFrame::crs
          ? nlohmann::ordered_json(crs.options().name)
          : nlohmann::ordered_json("image: x right, y up (m), origin at the ground point of the frame centre");
  p["lat_lon"] = tt.frame == geo::LocalFrame::crs ? "known" : "empty: " + tt.note;
  p["frame"] = ref;
  p["camera"] = {{"name", in.camera.name},
                 {"description", in.camera.description},
                 {"sensor_mm", {in.camera.sensor_w_mm, in.camera.sensor_h_mm}},
                 {"video_width_fraction", in.camera.video_width_fraction}};
  p["pose"] = {{"lat_deg", in.pose.lat_deg ? nlohmann::ordered_json(*in.pose.lat_deg) : nullptr},
               {"lon_deg", in.pose.lon_deg ? nlohmann::ordered_json(*in.pose.lon_deg) : nullptr},
               {"height_m", in.pose.height_m},
               {"focal_mm", in.focal_mm},
               {"focal_px", in.pose.focal_px},
               {"yaw_deg", in.pose.yaw_deg ? nlohmann::ordered_json(*in.pose.yaw_deg) : nullptr},
               {"pitch_deg", in.pose.pitch_deg},
               {"roll_deg", in.pose.roll_deg}};
  p["gsd_m_per_px"] = tt.gsd_m_per_px;
  p["sources"] = in.notes;
  p["error_model"] = {{"height_m", tol.height_m},     {"focal_rel", tol.focal_rel},
                      {"yaw_deg", tol.yaw_deg},       {"tilt_deg", tol.tilt_deg},
                      {"position_m", tol.position_m}, {"position_decimals", tol.position_decimals}};
  t.crs_label = tt.frame == geo::LocalFrame::crs ? crs.options().name : "image frame";
}

/// The ground-control tier: control points (a planar fit) or known distances (a scale).
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
void gcp_tier(Georeferencer& t, const GeoreferenceConfig& a, const geo::TransverseMercatorCrs& crs) {
  auto& p = t.provenance;
  const double W = a.frame_width_px, H = a.frame_height_px;
  if (a.gcp.empty()) throw make_error({"", 0, "--geo-source gcp"}, "needs --gcp FILE");
  const std::string gcp = a.gcp.string();
  const io::GcpFile file = io::read_gcp_file(gcp);
  const geo::GcpOptions go = a.gcp_options;
  if (!file.points.empty()) {
    std::vector<geo::ControlPoint> cps;
    for (const auto& r : file.points)
      cps.push_back({r.px, r.lonlat ? crs.forward(r.position.y(), r.position.x()) : r.position});
    const geo::GcpFit f = geo::fit_gcp(cps, go);
    if (f.status != Status::ok)
      throw make_error({gcp}, "the control points cannot be fitted (" + std::string(to_string(f.status)) + ": " +
                                  value_text(cps.size()) + " points for a " + std::string(to_string(f.model)) + ")");
    t.geo = geo::PlanarGeoreferencer(f.local_from_ref, crs);
    t.error = f.error;
    p["local_frame"] = crs.options().name;
    p["lat_lon"] = "known";
    p["model"] = to_string(f.model);
    p["points"] = cps.size();
    p["residuals_m"] = f.residuals_m;
    p["rms_m"] = f.rms_m;
    p["check_errors_m"] = f.check_errors_m;
    p["redundancy"] = f.redundancy;
    p["sigma_m"] = f.sigma_m;
  } else if (!file.distances.empty()) {
    std::vector<geo::KnownDistance> ds;
    for (const auto& r : file.distances) ds.push_back({r.a_px, r.b_px, r.metres});
    const geo::DistanceFit f = geo::fit_distances(ds, go);
    if (f.status != Status::ok) throw make_error({gcp}, "no usable distance (pixel length and distance must be > 0)");
    const geo::ScaleTier st = geo::scale_tier(f.m_per_px, W, H, f.rel_sigma);
    t.geo = st.georeferencer;
    t.error = st.error;
    p["local_frame"] = "image: x right, y up (m), origin at the frame centre";
    p["lat_lon"] = "empty: known distances give a scale, not a position";
    p["model"] = "scale";
    p["distances"] = ds.size();
    p["m_per_px"] = f.m_per_px;
    p["residuals_m"] = f.residuals_m;
    p["rms_m"] = f.rms_m;
    p["scale_sigma_rel"] = f.rel_sigma;
    t.crs_label = "image frame";
  } else {
    throw make_error({gcp}, "no control point and no distance in the file");
  }
  p["error_model"] = {{"gcp_sigma_px", go.sigma_px}, {"gcp_sigma_m", go.sigma_m}, {"prior_dof", go.prior_dof}};
  p["inputs"] = {{"gcp", gcp}};
}

/// The scale tier: metres per reference-frame pixel, no position.
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
void scale_tier(Georeferencer& t, const GeoreferenceConfig& a) {
  auto& p = t.provenance;
  const double W = a.frame_width_px, H = a.frame_height_px;
  if (!(a.scale_m_per_px > 0)) throw make_error({"", 0, "--geo-source scale"}, "needs --scale M_PER_PX (> 0)");
  const geo::ScaleTier st = geo::scale_tier(a.scale_m_per_px, W, H, a.scale_sigma_rel);
  t.geo = st.georeferencer;
  t.error = st.error;
  p["local_frame"] = "image: x right, y up (m), origin at the frame centre";
  p["lat_lon"] = "empty: a scale gives no position";
  p["m_per_px"] = a.scale_m_per_px;
  p["error_model"] = {{"scale_sigma_rel", a.scale_sigma_rel}};
  t.crs_label = "image frame";
}

}  // namespace detail

/// The tier of a run (config.geo_source; `automatic`: the orthophoto chain, then ground
/// control, then the flight log, then a scale), with `cfg` = effective_pipeline(config) and the
/// flight log when one was read.
/// @throws Error when the tier's inputs are missing or cannot be fitted (naming the option or file).
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
[[nodiscard]] Georeferencer make_georeferencer(const GeoreferenceConfig& a, const PipelineConfig& cfg,
                                               const io::FlightLog* log) {
  const bool has_ortho = (a.ref_to_ortho || !a.geo_transf.empty()) && !a.ortho_params.empty();
  GeoTier src = a.geo_source;
  std::string reason = "--geo-source " + std::string(to_string(a.geo_source));
  if (src == GeoTier::automatic) {
    if (has_ortho)
      src = GeoTier::ortho, reason = "auto: --geo-transf and --ortho-params given";
    else if (!a.gcp.empty())
      src = GeoTier::gcp, reason = "auto: no orthophoto; --gcp given";
    else if (log != nullptr || a.altitude_m > 0)
      src = GeoTier::telemetry, reason = "auto: no orthophoto or control points; flight log given";
    else if (a.scale_m_per_px > 0)
      src = GeoTier::scale, reason = "auto: only --scale given";
    else
      throw make_error({"", 0, "--geo-source"},
                       "nothing to georeference with: give --geo-transf and --ortho-params (ortho), --gcp FILE (gcp), "
                       "--flight-log LOG (telemetry) or --scale M_PER_PX (scale)");
  }
  const geo::TransverseMercatorCrs crs = geo::crs_from_name(cfg.georef.target_crs);
  const FrameIndex ref = a.telemetry_frame ? *a.telemetry_frame : cfg.georef.ref_frame;
  Georeferencer t{src, reason, geo::Chain(Homography::Identity(), {}, crs), {}, {}, crs.options().name};
  auto& p = t.provenance;
  p["geo_source"] = std::string(to_string(src));
  p["chosen_because"] = reason;
  switch (src) {
    case GeoTier::automatic:
    case GeoTier::ortho:
      if (!has_ortho) throw make_error({"", 0, "--geo-source ortho"}, "needs --geo-transf and --ortho-params");
      detail::ortho_tier(t, a, cfg, crs);
      break;
    case GeoTier::telemetry:
      detail::telemetry_tier(t, a, log, ref, crs);
      break;
    case GeoTier::gcp:
      detail::gcp_tier(t, a, crs);
      break;
    case GeoTier::scale:
      detail::scale_tier(t, a);
      break;
  }
  return t;
}

/// What a georeferencing run gives beyond the dataset table: the tier, the provenance, what
/// was left out, and the warnings a caller should show.
struct GeoreferenceResult {
  traffic::DatasetTable dataset;      ///< the dataset CSV's table (unrounded)
  GeoTier tier = GeoTier::ortho;      ///< the tier chosen
  std::string reason;                 ///< why it was chosen
  std::string crs_label;              ///< the frame of Local_X/Local_Y (a CRS name or "image frame")
  nlohmann::ordered_json provenance;  ///< the tier's provenance (provenance_document adds the run's keys)
  /// Rows the ortho chain could not place (a position at infinity: degenerate geometry), left
  /// out of `dataset` so that the CSV never has an empty position (traffic/unlocated.hpp).
  traffic::UnlocatedRows unlocated{};
  traffic::UncertaintyReport uncertainty{};  ///< medians of the sigma columns (when config.uncertainty)
  traffic::ErrorDraws draws{};               ///< config.error_draws realisations of the rows' errors
  std::filesystem::path reg_sigma_file;      ///< the per-frame registration error file used ('' = constant)
  /// The first track frame without a homography in config.vid_transf (-1: none, or no file).
  FrameIndex frame_without_homography = -1;
  std::vector<std::string> warnings;  ///< messages for the user (without a "warning:" prefix)
};

namespace detail {
template <class G, class S, class E>
traffic::DatasetTable postprocess_with(const TrackTable& t, const G& geo, const traffic::PostprocessOptions& o,
                                       const traffic::PostprocessInputs& in, const S& s, const E& e) {
  return traffic::postprocess(t, geo, o, in, s, e);
}
}  // namespace detail

/// Georeferences a track table: the tier (make_georeferencer), visibility, kinematics, metric
/// dimensions, timestamps from the flight log, sections and lanes from the segmentation, the
/// output filter and, with config.uncertainty, the sigma columns (paper §3.5-3.6).
/// @throws Error for bad options or unreadable inputs (naming the file, line and key); nothing
/// is written.
template <class = void>  // deferred: instantiated where it is called (docs/architecture.md, "Compile cost")
[[nodiscard]] GeoreferenceResult georeference(const TrackTable& tracks, const GeoreferenceConfig& a) {
  validate(a);
  const PipelineConfig cfg = effective_pipeline(a);
  const double W = a.frame_width_px, H = a.frame_height_px;
  traffic::PostprocessOptions opt = postprocess_options(cfg, W, H, a.fps);
  opt.run_extraction = a.recompute;
  opt.output_filter.inclusive = a.inclusive_min_traj;

  GeoreferenceResult r;
  if (!a.vid_transf.empty())  // the stabilised boxes are in the track file; check the file matches it
    r.frame_without_homography =
        first_frame_without_homography(tracks, io::read_vid_transf(a.vid_transf.string()), cfg.georef.ref_frame);
  std::optional<io::FlightLog> log;
  if (!a.flight_log.empty()) log = read_any_flight_log(a.flight_log, a.fps);
  const Georeferencer tier = make_georeferencer(a, cfg, log ? &*log : nullptr);

  std::optional<traffic::FrameTimestamps> stamps;
  if (log) stamps = io::frame_timestamps(*log);
  std::optional<traffic::RoadSegmentation> seg;
  if (!a.segmentation.empty()) {
    if (tier.tier != GeoTier::ortho)
      r.warnings.push_back("--segmentation is in orthophoto pixels; the " + std::string(to_string(tier.tier)) +
                           " tier has none, so Road_Section and Lane_Number stay empty");
    seg = io::read_segmentation(a.segmentation.string());
  }
  const traffic::PostprocessInputs in{stamps ? &*stamps : nullptr, seg ? &*seg : nullptr};

  traffic::DatasetTable& d = r.dataset;
  const auto dim = dimension_options(cfg, W, H);
  auto with_smoother = [&](const auto& smoother) {
    std::visit(
        [&](const auto& geo) {
          if (a.naive_dimensions)
            d = detail::postprocess_with(tracks, geo, opt, in, smoother,
                                         traffic::NaiveDimensionEstimator({.visibility = dim.visibility}));
          else
            d = detail::postprocess_with(tracks, geo, opt, in, smoother, traffic::AzimuthFilterEstimator(dim));
        },
        tier.geo);
    // the other tiers leave Ortho_X/Y (and maybe lat/lon) empty by design
    if (tier.tier == GeoTier::ortho) r.unlocated = traffic::drop_unlocated_rows(d);
    if (!a.uncertainty && a.error_draws == 0) return traffic::UncertaintyReport{};
    // the rows' reference-frame points come from the track table postprocess used
    TrackTable used = tracks;
    if (opt.run_extraction) {  // the extraction stages change the table: rerun them the same way on a copy
      traffic::drop_short_tracks(used, opt.min_track);
      traffic::apply_class_vote(used);
    }
    if (opt.interpolate) (void)traffic::interpolate_gaps(used, opt.interpolation);
    traffic::RegistrationSigma reg;
    reg.fallback_px = a.reg_sigma_px;
    reg.reference_frame = cfg.georef.ref_frame;
    std::filesystem::path reg_file = a.reg_sigma_file;
    if (reg_file.empty() && !a.tracks.empty()) {
      const auto guess = a.tracks.parent_path() / (a.tracks.stem().string() + "_reg_sigma.txt");
      if (std::filesystem::exists(guess)) reg_file = guess;
    }
    if (!reg_file.empty())
      for (const auto& [k, s] : io::read_reg_sigma(reg_file.string())) reg.per_frame_px[k] = s;
    traffic::UncertaintyOptions uo = a.uncertainty_options;
    uo.fps = a.fps;
    r.reg_sigma_file = reg_file;
    const traffic::UncertaintyReport u = traffic::add_uncertainty(d, used, tier.error, reg, smoother, uo);
    if (a.error_draws > 0)
      r.draws = traffic::draw_errors(d, used, tier.error, reg, smoother, uo,
                                     {.draws = a.error_draws, .seed = a.error_draw_seed});
    return u;
  };
  if (cfg.georef.filter_type == SpeedSmoother::savgol) {
    traffic::smoothing::SavitzkyGolay::Options so{.window = savgol_window(cfg), .order = 2};
    if (a.boundary) so.boundary = *a.boundary;
    r.uncertainty = with_smoother(traffic::smoothing::SavitzkyGolay(so));
  } else {
    traffic::smoothing::Gaussian::Options go{.sigma = cfg.georef.kernel_size};
    if (a.boundary) go.boundary = *a.boundary;
    r.uncertainty = with_smoother(traffic::smoothing::Gaussian(go));
  }
  if (r.unlocated.dropped > 0)
    r.warnings.push_back(
        std::to_string(r.unlocated.dropped) + " rows left out: their position maps to infinity under " +
        (a.ref_to_ortho ? std::string("the reference -> orthophoto homography") : a.geo_transf.string()) +
        " (degenerate geometry; first: vehicle " + std::to_string(r.unlocated.first_vehicle) + ", frame " +
        std::to_string(r.unlocated.first_frame) + ")");
  r.tier = tier.tier;
  r.reason = tier.reason;
  r.crs_label = tier.crs_label;
  r.provenance = tier.provenance;
  return r;
}

/// The error draws' file beside the dataset CSV `csv`: `<csv stem>.draws.csv`.
[[nodiscard]] inline std::filesystem::path error_draws_path(const std::filesystem::path& csv) {
  return csv.parent_path() / (csv.stem().string() + ".draws.csv");
}

/// The provenance document `<out>.georef.json`: the tier's provenance, the generator, the
/// track file, the dataset file `dataset`, the row count and, with uncertainty, its model.
[[nodiscard]] inline nlohmann::ordered_json provenance_document(const GeoreferenceResult& r,
                                                                const GeoreferenceConfig& a,
                                                                const std::filesystem::path& dataset) {
  nlohmann::ordered_json prov = r.provenance;
  prov["generator"] = std::string("geotrack ") + GEOTRACK_VERSION_STRING;
  prov["tracks"] = a.tracks.string();
  prov["dataset"] = dataset.string();
  prov["rows"] = r.dataset.size();
  prov["ortho_xy"] = r.tier == GeoTier::ortho ? "known" : "empty: no orthophoto";
  if (a.uncertainty || a.error_draws > 0) {
    const auto& u = a.uncertainty_options;
    prov["uncertainty"] = {
        {"columns", {"Position_Sigma (m, per axis)", "Speed_Sigma (km/h)", "Length_Sigma (m)", "Width_Sigma (m)"}},
        {"detector_sigma_px", u.detector_sigma_px},
        {"detector_correlation_s", u.detector_correlation_s},
        {"speed_bias_term", u.speed_bias_term},
        {"smoother_bias_term", u.smoother_bias_term},
        {"truncation_term", u.truncation_term},
        {"registration", r.reg_sigma_file.empty()
                             ? "constant " + value_text(a.reg_sigma_px) + " px (no _reg_sigma.txt)"
                             : "per frame from the registration's estimate (" + r.reg_sigma_file.string() + ")"},
        {"median_position_sigma_m", r.uncertainty.median_position_sigma_m},
        {"median_speed_sigma_kmh", r.uncertainty.median_speed_sigma_kmh},
        {"median_scale_sigma_rel", r.uncertainty.median_scale_sigma},
        {"median_registration_sigma_px", r.uncertainty.median_registration_sigma_px}};
    if (a.error_draws > 0)
      prov["uncertainty"]["error_draws"] = {
          {"draws", a.error_draws}, {"seed", a.error_draw_seed}, {"file", error_draws_path(dataset).string()}};
  }
  return prov;
}

/// Writes the dataset CSV `csv`, the provenance `<csv stem>.georef.json` and, with error draws,
/// `<csv stem>.draws.csv` beside it, each atomically. @throws Error naming the file that cannot be written.
inline void write_georeference(const GeoreferenceResult& r, const GeoreferenceConfig& a,
                               const std::filesystem::path& csv) {
  io::write_dataset(csv.string(), r.dataset);
  if (r.draws.draws > 0) io::write_error_draws(error_draws_path(csv), r.dataset, r.draws);
  io::write_file_atomic(csv.parent_path() / (csv.stem().string() + ".georef.json"),
                        provenance_document(r, a, csv).dump(2) + "\n");
}

}  // namespace geotrack::app
