// SPDX-License-Identifier: MIT
/// @file The georeference stage as a function, shared by `geotrack georeference` and the Python
/// module (`geotrack.georeference`): its options (names, defaults), the orthophoto-parameter
/// formats, and the post-processing chain of geo-trax (traffic::postprocess
/// with geo::Chain) from a track table to the dataset table.
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "geotrack/core/homography_check.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/geotiff.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/segmentation.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/unlocated.hpp"
#include "command.hpp"
#include "geotrack/app/config.hpp"

namespace geotrack::cli {

/// The inputs and options of one georeferencing run (the program's options; defaults the paper's).
struct GeoreferenceArgs {
  std::string tracks, vid_transf, geo_transf, ortho_params, ortho_format, ortho_center, flight_log, segmentation;
  std::string config, out, frame_size = "3840x2160", crs, smoother, boundary;
  double fps = 29.97002997;
  double ortho_width_px = 0;
  int min_traj_length = -1;
  bool interpolate = false, recompute = false, naive = false, inclusive = false, pixel_is_area = false;
};

/// Adds the optional options of the stage to `cmd` (the track file, --geo-transf, --ortho-params,
/// --vid-transf, --flight-log, --segmentation and --out are the caller's).
inline void add_georeference_options(CLI::App* c, GeoreferenceArgs& a) {
  c->add_option("--ortho-format", a.ortho_format,
                "text | center | geotiff (default: georef.processing.geo_source, else from the file)");
  c->add_option("--ortho-center", a.ortho_center,
                "Cut-out centre file <loc>_center.txt (px; needed by --ortho-format center); default none");
  c->add_option("--ortho-width", a.ortho_width_px,
                "Width of the cut-out image used (px; center format; default: none)");
  c->add_flag("--pixel-is-area", a.pixel_is_area,
              "GeoTIFF PixelIsPoint: shift the origin half a pixel like GDAL (default: off, as the reference)");
  c->add_option("--fps", a.fps, "Video frame rate (frames/s; default 29.97002997)");
  c->add_option("--frame-size", a.frame_size, "Video frame size WxH (px; default 3840x2160)");
  c->add_option("-c,--config", a.config,
                "YAML configuration (geotrax_default.yaml key names) or preset name (default, confident, lenient, "
                "stable); default: built-in defaults");
  c->add_option("--crs", a.crs,
                "Local CRS: epsg:5186 (default), epsg:5185..5188, epsg:326zz/327zz, tmerc:a,inv_f,lat0,lon0,k0,FE,FN");
  c->add_option("--smoother", a.smoother,
                "Speed smoother gaussian | savgol (default: georef.filtering.filter_type = gaussian)");
  c->add_option(
      "--boundary", a.boundary,
      "Smoother boundary: reflect (Gaussian default), mirror, nearest (Savitzky-Golay default), constant, interp");
  c->add_option("--min-traj-length", a.min_traj_length,
                "Drop vehicles with fewer non-interpolated rows (rows; default 15)");
  c->add_flag("--inclusive-min-traj", a.inclusive,
              "Also drop vehicles with exactly min-traj-length rows (the paper's wording; default off)");
  c->add_flag("--interpolate", a.interpolate,
              "Fill track gaps and add Is_Interpolated (default: extraction.interpolate = false)");
  c->add_flag("--recompute", a.recompute,
              "Re-run min_track_length, class vote and pixel dimensions on the input (default off)");
  c->add_flag("--naive-dimensions", a.naive,
              "With --recompute: mean box sides instead of the azimuth filter (paper §4.1 baseline)");
}

/// "WxH" -> (W, H) in pixels. @throws Error naming --frame-size.
[[nodiscard]] inline std::pair<double, double> parse_frame_size(const std::string& s) {
  const auto x = s.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument(s);
    const double w = std::stod(s.substr(0, x)), h = std::stod(s.substr(x + 1));
    if (!(w > 0 && h > 0)) throw std::invalid_argument(s);
    return {w, h};
  } catch (const std::exception&) {
    throw make_error({"", 0, "--frame-size"}, "expected WxH in pixels", s);
  }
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

/// The configuration of a run: the --config file (or `base` when given: a configuration the
/// caller loaded, e.g. from a mapping) with the options applied.
[[nodiscard]] inline PipelineConfig georeference_config(const GeoreferenceArgs& a,
                                                        const PipelineConfig* base = nullptr) {
  PipelineConfig cfg = base ? *base : load_pipeline_config(a.config);
  if (!a.crs.empty()) cfg.georef.target_crs = a.crs;
  if (a.min_traj_length >= 0) cfg.georef.min_traj_length = a.min_traj_length;
  if (a.interpolate) cfg.extraction.interpolate = true;
  if (!a.smoother.empty()) cfg.georef.filter_type = parse_speed_smoother(a.smoother, {"", 0, "--smoother"});
  return cfg;
}

/// The georeferencing chain of a run: H_ref->ortho, the orthophoto affine (text, centre or GeoTIFF
/// parameters, chosen by --ortho-format, the configuration's geo_source or the file) and the
/// local CRS. `ref_to_ortho` replaces the --geo-transf file when given.
/// @throws Error naming the file or option.
[[nodiscard]] inline geo::Chain georeference_chain(const GeoreferenceArgs& a, const PipelineConfig& cfg,
                                                   const std::optional<Homography>& ref_to_ortho = std::nullopt) {
  const Homography h = ref_to_ortho ? *ref_to_ortho : io::read_geo_transf(a.geo_transf);
  const auto [W, H] = parse_frame_size(a.frame_size);
  if (const auto chk = check_frame_homography(h, W, H); !chk)  // docs/security.md: degenerate geometry
    throw make_error({ref_to_ortho ? std::string("the reference -> orthophoto homography") : a.geo_transf},
                     "cannot georeference a " + a.frame_size + " frame: " + chk.reason);
  std::string format = a.ortho_format;
  if (format.empty() && cfg.georef.geo_source) {
    const GeoSource g = *cfg.georef.geo_source;
    format = g == GeoSource::metadata_tif ? "geotiff" : g == GeoSource::center_text_file ? "center" : "text";
  }
  if (format.empty()) {
    const auto ext = std::filesystem::path(a.ortho_params).extension().string();
    format = ext == ".tif" || ext == ".tiff" ? "geotiff" : !a.ortho_center.empty() ? "center" : "text";
  }
  geo::OrthoAffine affine;
  if (format == "text") {
    affine = geo::read_ortho_text(a.ortho_params);
  } else if (format == "center") {
    if (a.ortho_center.empty())
      throw make_error({"", 0, "--ortho-center"}, "the center format needs the cut-out's centre file");
    if (!(a.ortho_width_px > 0))
      throw make_error({"", 0, "--ortho-width"}, "the center format needs the cut-out image width (px)");
    const double original = cfg.georef.cutout_width_px.value_or(a.ortho_width_px);
    affine = geo::affine_from_center(geo::read_ortho_text(a.ortho_params), geo::read_ortho_center(a.ortho_center),
                                     original, a.ortho_width_px);
  } else if (format == "geotiff") {
    try {
      affine = geo::affine_from_geotiff(geo::read_geotiff_tags(a.ortho_params), a.pixel_is_area);
    } catch (const Error& e) {  // the tags' checks name no file
      if (std::string_view(e.what()).find(a.ortho_params) != std::string_view::npos) throw;
      throw Error(a.ortho_params + ": " + e.what());
    }
  } else {
    throw make_error({"", 0, "--ortho-format"}, "expected text, center or geotiff", format);
  }
  return geo::Chain(h, affine, geo::crs_from_name(cfg.georef.target_crs));
}

namespace detail {
template <class S, class E>
traffic::DatasetTable postprocess_with(const TrackTable& t, const geo::Chain& chain,
                                       const traffic::PostprocessOptions& o, const traffic::PostprocessInputs& in,
                                       const S& s, const E& e) {
  return traffic::postprocess(t, chain, o, in, s, e);
}
}  // namespace detail

/// Georeferences a track table (the whole stage but reading the track file and writing the CSV):
/// the configuration `cfg` (georeference_config), the chain (georeference_chain), the flight log
/// and segmentation files of `a` when given, the smoother and dimension estimator of the options.
/// Rows the chain cannot place (a position at infinity: degenerate geometry) are left out, with a
/// warning on stderr, so that the CSV never has an empty position (traffic/unlocated.hpp).
/// @throws Error for bad options or unreadable inputs (naming the file, line and field).
[[nodiscard]] inline traffic::DatasetTable georeference_tracks(const TrackTable& tracks, const GeoreferenceArgs& a,
                                                               const PipelineConfig& cfg, const geo::Chain& chain) {
  const auto [W, H] = parse_frame_size(a.frame_size);
  traffic::PostprocessOptions opt = postprocess_options(cfg, W, H, a.fps);
  opt.run_extraction = a.recompute;
  opt.output_filter.inclusive = a.inclusive;

  std::optional<traffic::FrameTimestamps> stamps;
  if (!a.flight_log.empty()) stamps = io::frame_timestamps(io::read_flight_log(a.flight_log));
  std::optional<traffic::RoadSegmentation> seg;
  if (!a.segmentation.empty()) seg = io::read_segmentation(a.segmentation);
  const traffic::PostprocessInputs in{stamps ? &*stamps : nullptr, seg ? &*seg : nullptr};

  const auto dim = dimension_options(cfg, W, H);
  auto with_estimator = [&](const auto& smoother) {
    if (a.naive)
      return detail::postprocess_with(tracks, chain, opt, in, smoother,
                                      traffic::NaiveDimensionEstimator({.visibility = dim.visibility}));
    return detail::postprocess_with(tracks, chain, opt, in, smoother, traffic::AzimuthFilterEstimator(dim));
  };
  using traffic::smoothing::parse_boundary;
  traffic::DatasetTable d;
  if (cfg.georef.filter_type == SpeedSmoother::savgol) {
    traffic::smoothing::SavitzkyGolay::Options so{.window = savgol_window(cfg), .order = 2};
    if (!a.boundary.empty()) so.boundary = parse_boundary(a.boundary);
    d = with_estimator(traffic::smoothing::SavitzkyGolay(so));
  } else {
    traffic::smoothing::Gaussian::Options go{.sigma = cfg.georef.kernel_size};
    if (!a.boundary.empty()) go.boundary = parse_boundary(a.boundary);
    d = with_estimator(traffic::smoothing::Gaussian(go));
  }
  if (const auto u = traffic::drop_unlocated_rows(d); u.dropped > 0)
    std::fprintf(stderr,
                 "geotrack: warning: %zu rows left out: their position maps to infinity under %s (degenerate geometry; "
                 "first: vehicle %lld, frame %lld)\n",
                 u.dropped, a.geo_transf.c_str(), static_cast<long long>(u.first_vehicle),
                 static_cast<long long>(u.first_frame));
  return d;
}

}  // namespace geotrack::cli
