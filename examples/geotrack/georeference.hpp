// SPDX-License-Identifier: MIT
/// @file The command-line edge of the georeference stage (`geotrack georeference`): the CLI11
/// options (names, help, defaults) that fill app::GeoreferenceConfig, converting text (frame
/// size, enums) where it is parsed. The stage itself is app::georeference
/// (include/geotrack/app/georeference.hpp); Python binds the struct (python/src/bind_georeference.cpp).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include "command.hpp"
#include "geotrack/app/georeference.hpp"

namespace geotrack::cli {

/// "WxH" -> (W, H) in pixels. @throws Error naming `option`.
[[nodiscard]] inline std::pair<double, double> parse_frame_size(const std::string& s,
                                                                const char* option = "--frame-size") {
  const auto x = s.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument(s);
    const double w = std::stod(s.substr(0, x)), h = std::stod(s.substr(x + 1));
    if (!(w > 0 && h > 0)) throw std::invalid_argument(s);
    return {w, h};
  } catch (const std::exception&) {
    throw make_error({"", 0, option}, "expected WxH in pixels", s);
  }
}

namespace detail {
/// An option storing its text as a path.
inline CLI::Option* add_path_option(CLI::App* c, const std::string& name, std::filesystem::path& out,
                                    const std::string& help) {
  return c->add_option_function<std::string>(
      name, [&out](const std::string& v) { out = v; }, help);
}
/// An option storing `parse(text)` in `out`.
template <class T, class F>
CLI::Option* add_parsed_option(CLI::App* c, const std::string& name, T& out, F parse, const std::string& help) {
  return c->add_option_function<std::string>(
      name, [&out, parse](const std::string& v) { out = parse(v); }, help);
}
}  // namespace detail

/// Adds the stage's input files to `c`: --vid-transf, --geo-transf, --ortho-params, --flight-log,
/// --segmentation.
inline void add_georeference_input_options(CLI::App* c, GeoreferenceConfig& g) {
  detail::add_path_option(
      c, "--vid-transf", g.vid_transf,
      "Per-frame homographies <video>_vid_transf.txt (checked against the track frames; default: none)");
  detail::add_path_option(c, "--geo-transf", g.geo_transf,
                          "ortho: H_ref->ortho file <video>_geo_transf.txt (9 values); default none");
  detail::add_path_option(
      c, "--ortho-params", g.ortho_params,
      "ortho: orthophoto parameters: text file, large-orthophoto text file (center), or GeoTIFF; default none");
  detail::add_path_option(
      c, "--flight-log", g.flight_log,
      "Flight log, CSV or DJI .srt: the Timestamp column, and the telemetry tier's camera (default: none = "
      "no Timestamp)");
  detail::add_path_option(c, "--segmentation", g.segmentation,
                          "Road segmentation CSV for Road_Section/Lane_Number (ortho px; default: none = omitted)");
}

/// Adds --geo-source (the tier) to `c`.
inline void add_geo_source_option(CLI::App* c, GeoreferenceConfig& g) {
  detail::add_parsed_option(
      c, "--geo-source", g.geo_source, [](const std::string& s) { return parse_geo_tier(s); },
      "Georeferencing tier: ortho | telemetry | gcp | scale | auto (default auto: ortho when --geo-transf and "
      "--ortho-params are given, else gcp with --gcp, else telemetry with --flight-log, else scale)");
}

/// Adds the chain's and post-processing's options to `c` (the track file, --geo-transf,
/// --ortho-params, --vid-transf, --flight-log, --segmentation and --out are the caller's);
/// --config goes to `config_file` (the caller loads it into g.pipeline).
inline void add_georeference_options(CLI::App* c, GeoreferenceConfig& g, std::string& config_file) {
  detail::add_parsed_option(
      c, "--ortho-format", g.ortho_format, [](const std::string& s) { return parse_ortho_format(s); },
      "text | center | geotiff (default: georef.processing.geo_source, else from the file)");
  detail::add_path_option(c, "--ortho-center", g.ortho_center,
                          "Cut-out centre file <loc>_center.txt (px; needed by --ortho-format center); default none");
  c->add_option("--ortho-width", g.ortho_width_px,
                "Width of the cut-out image used (px; center format; default: none)");
  c->add_flag("--pixel-is-area", g.pixel_is_area,
              "GeoTIFF PixelIsPoint: shift the origin half a pixel like GDAL (default: off, as the reference)");
  c->add_option("--fps", g.fps, "Video frame rate (frames/s; default 29.97002997)");
  c->add_option_function<std::string>(
      "--frame-size",
      [&g](const std::string& s) {
        const auto [w, h] = parse_frame_size(s);
        if (w != std::floor(w) || h != std::floor(h) || w > 1e6 || h > 1e6)
          throw make_error({"", 0, "--frame-size"}, "expected WxH in pixels", s);
        g.frame_width_px = static_cast<int>(w), g.frame_height_px = static_cast<int>(h);
      },
      "Video frame size WxH (px; default 3840x2160)");
  c->add_option("-c,--config", config_file,
                "YAML configuration (geotrax_default.yaml key names) or preset name (default, confident, lenient, "
                "stable); default: built-in defaults");
  c->add_option("--crs", g.crs,
                "Local CRS: epsg:5186 (default), epsg:5185..5188, epsg:326zz/327zz, tmerc:a,inv_f,lat0,lon0,k0,FE,FN");
  detail::add_parsed_option(
      c, "--smoother", g.smoother,
      [](const std::string& s) {
        return parse_speed_smoother(s, {"", 0, "--smoother"});
      },
      "Speed smoother gaussian | savgol (default: georef.filtering.filter_type = gaussian)");
  detail::add_parsed_option(
      c, "--boundary", g.boundary, [](const std::string& s) { return traffic::smoothing::parse_boundary(s); },
      "Smoother boundary: reflect (Gaussian default), mirror, nearest (Savitzky-Golay default), constant, interp");
  c->add_option_function<std::int64_t>(
      "--min-traj-length",
      [&g](std::int64_t v) {
        if (v >= 0) g.min_traj_length = v;  // a negative value keeps the configuration's
      },
      "Drop vehicles with fewer non-interpolated rows (rows; default 15)");
  c->add_flag("--inclusive-min-traj", g.inclusive_min_traj,
              "Also drop vehicles with exactly min-traj-length rows (the paper's wording; default off)");
  c->add_flag("--interpolate", g.interpolate,
              "Fill track gaps and add Is_Interpolated (default: extraction.interpolate = false)");
  c->add_flag("--zero-standing", g.zero_standing,
              "Standing vehicles read 0 km/h instead of the smoothed magnitude of their position noise (a "
              "standstill detector on the positions, docs/traffic.md; default off: georef.filtering.zero_standing = "
              "false, the reference's speeds)");
  c->add_flag("--recompute", g.recompute,
              "Re-run min_track_length, class vote and pixel dimensions on the input (default off)");
  c->add_flag("--naive-dimensions", g.naive_dimensions,
              "With --recompute: mean box sides instead of the azimuth filter (paper §4.1 baseline)");
}

/// Adds the telemetry, gcp, scale and uncertainty options to `c`.
inline void add_tier_options(CLI::App* c, GeoreferenceConfig& g) {
  // telemetry
  c->add_option("--camera", g.camera,
                "telemetry: camera model (mavic3, mavic3e, mavic3pro, mavic2pro, mavic2zoom, phantom4pro, air2s, "
                "mavicair2, air3, "
                "mini2, mini3pro, m30); default: the log's camera column, else mavic3");
  c->add_option_function<std::string>(
      "--sensor-mm",
      [&g](const std::string& s) {
        const auto x = s.find('x');
        try {
          if (x == std::string::npos) throw std::invalid_argument(s);
          const double w = std::stod(s.substr(0, x)), h = std::stod(s.substr(x + 1));
          if (!(w > 0 && h > 0)) throw std::invalid_argument(s);
          g.sensor_w_mm = w, g.sensor_h_mm = h;
        } catch (const std::exception&) {
          throw make_error({"", 0, "--sensor-mm"}, "expected WxH in millimetres", s);
        }
      },
      "telemetry: sensor size WxH (mm), overrides the camera table; default: the table's");
  c->add_option("--focal-mm", g.focal_mm,
                "telemetry: real focal length (mm), overrides the log; default: from the log's focal_len");
  c->add_option("--focal-35mm", g.focal_35mm,
                "telemetry: 35 mm-equivalent focal length (mm), overrides the log; default: the log's");
  c->add_flag("--focal-is-real", g.focal_is_real,
              "telemetry: the log's focal_len is the real focal length, not DJI's 35 mm equivalent (default off)");
  c->add_option("--video-fraction", g.video_fraction,
                "telemetry: fraction of the sensor width the video spans, (0, 1]; default 1 (the table's)");
  c->add_option("--altitude", g.altitude_m,
                "telemetry: camera height above the ground (m), overrides the log's rel_alt; default: rel_alt");
  c->add_option("--ground-height", g.ground_height_m,
                "telemetry: height of the road above the take-off point (m); default 0");
  c->add_option_function<double>(
      "--yaw", [&g](double v) { g.yaw_deg = v; },
      "telemetry: camera yaw, bearing of the image's up direction (deg clockwise from north); default: the "
      "log's gb_yaw, else unknown");
  c->add_option_function<double>(
      "--pitch", [&g](double v) { g.pitch_deg = v; },
      "telemetry: gimbal pitch (deg, -90 = nadir); default: the log's gb_pitch, else -90");
  c->add_option_function<double>(
      "--roll", [&g](double v) { g.roll_deg = v; },
      "telemetry: tilt of the optical axis toward image right (deg); default: the log's gb_roll, else 0");
  c->add_option_function<std::int64_t>(
      "--telemetry-frame",
      [&g](std::int64_t v) {
        if (v >= 0) g.telemetry_frame = v;  // a negative value keeps the reference frame
      },
      "telemetry: flight-log frame of the camera pose; default: the reference frame (georef.processing.ref_frame)");
  // gcp and scale
  detail::add_path_option(c, "--gcp", g.gcp,
                          "gcp: control-point CSV (x_px,y_px,lon_deg,lat_deg | x_px,y_px,easting_m,northing_m | "
                          "x1_px,y1_px,x2_px,y2_px,distance_m); default none");
  detail::add_parsed_option(
      c, "--gcp-model", g.gcp_options.model, [](const std::string& s) { return geo::parse_gcp_model(s); },
      "gcp: auto (2 points similarity, 3 affine, 4+ homography) | similarity | affine | homography; default auto");
  c->add_option("--scale", g.scale_m_per_px, "scale: metres per reference-frame pixel; default none");
  c->add_option("--scale-sigma", g.scale_sigma_rel,
                "scale: relative sd of --scale for the uncertainty (0.02 = 2 %); default 0.02");
  // uncertainty
  c->add_flag("--uncertainty", g.uncertainty,
              "Add Position_Sigma (m), Speed_Sigma (km/h), Length_Sigma and Width_Sigma (m) columns "
              "(docs/uncertainty.md; default off)");
  detail::add_path_option(
      c, "--reg-sigma", g.reg_sigma_file,
      "Per-frame registration error file <video>_reg_sigma.txt; default: beside the track file when present");
  c->add_option("--reg-sigma-px", g.reg_sigma_px,
                "Registration error of frames without an estimate (px, per axis); default 0.3");
  c->add_option("--detector-sigma", g.uncertainty_options.detector_sigma_px,
                "Detector box-centre noise (px, per axis); default 1.76 (the paper's 2.21 px mean error)");
  c->add_option("--detector-correlation", g.uncertainty_options.detector_correlation_s,
                "Correlation time of a vehicle's box errors (s, 0 = independent); default 1");
  c->add_flag_callback(
      "--no-speed-bias", [&g] { g.uncertainty_options.speed_bias_term = false; },
      "Leave the low-speed bias of |diff(position)| out of Speed_Sigma (docs/uncertainty.md); default: in");
  c->add_flag_callback(
      "--no-smoother-bias", [&g] { g.uncertainty_options.smoother_bias_term = false; },
      "Leave the smoother's bias (acceleration x the row weights' time offset) out of Speed_Sigma; default: in");
  c->add_flag_callback(
      "--no-truncation-term", [&g] { g.uncertainty_options.truncation_term = false; },
      "Leave the truncation of boxes at the frame's edge (rows with Visibility 0) out of Position_Sigma; default: in");
  c->add_option("--error-draws", g.error_draws,
                "Write N realisations of the rows' errors to <out>.draws.csv (Draw,Vehicle_ID,Frame_Number,Local_X,"
                "Local_Y,Vehicle_Speed), drawn with the dependence a per-row sigma cannot show (the georeferencing "
                "per clip, the registration per frame, the detector per vehicle): compute a derived quantity on "
                "each draw for its spread (docs/uncertainty.md); implies --uncertainty; default 0 (none)");
  c->add_option("--error-draw-seed", g.error_draw_seed, "Seed of --error-draws; default 1");
  c->add_option("--ortho-sigma-px", g.ortho_sigma_px,
                "ortho: corner error of the reference -> orthophoto homography (ortho px, per axis); default 1.04");
  c->add_option("--ortho-abs-sigma", g.ortho_abs_sigma_m,
                "ortho: the orthophoto's own absolute error (m, per axis); default 0");
  c->add_option("--altitude-sigma", g.telemetry_sigma.height_m,
                "telemetry: sd of the height above the road (m); default 1");
  c->add_option("--focal-sigma", g.telemetry_sigma.focal_rel,
                "telemetry: relative sd of the focal length; default 0.015");
  c->add_option("--yaw-sigma", g.telemetry_sigma.yaw_deg, "telemetry: sd of the yaw (deg); default 2");
  c->add_option("--tilt-sigma", g.telemetry_sigma.tilt_deg,
                "telemetry: sd of the gimbal tilt about each image axis (deg); default 0.3");
  c->add_option("--position-sigma", g.telemetry_sigma.position_m,
                "telemetry: sd of the GNSS position (m, per axis; logged decimals add their rounding); default 1.5");
  c->add_option("--gcp-sigma-px", g.gcp_options.sigma_px,
                "gcp: sd of a point's pixel position (px, per axis); default 1");
  c->add_option("--gcp-sigma-m", g.gcp_options.sigma_m,
                "gcp: sd of a point's surveyed position or a distance (m); default 0.05");
}

/// Adds every option of `geotrack georeference` but the track file and --out to `c`: the tier, the
/// input files, the chain's and post-processing's options, the tiers' and uncertainty's (the
/// command's and `batch --georeference-arg`'s parser).
inline void add_georeference_stage_options(CLI::App* c, GeoreferenceConfig& g, std::string& config_file) {
  add_geo_source_option(c, g);
  add_georeference_input_options(c, g);
  add_georeference_options(c, g, config_file);
  add_tier_options(c, g);
}

}  // namespace geotrack::cli
