// SPDX-License-Identifier: MIT
/// @file `geotrack georeference`: a geo-trax track file -> the dataset CSV (the post-processing
/// chain of reference/postprocessing.md, traffic::postprocess with geo::Chain).
#include <chrono>
#include <cstdio>

#include "command.hpp"
#include "pipeline_config.hpp"
#include "geotrack/core/homography_check.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/geotiff.hpp"
#include "geotrack/io/ortho_params.hpp"
#include "geotrack/io/segmentation.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/unlocated.hpp"

namespace {

struct Args {
  std::string tracks, vid_transf, geo_transf, ortho_params, ortho_format, ortho_center, flight_log, segmentation;
  std::string config, out, frame_size = "3840x2160", crs, smoother, boundary;
  double fps = 29.97002997;
  double ortho_width_px = 0;
  int min_traj_length = -1;
  bool interpolate = false, recompute = false, naive = false, inclusive = false, pixel_is_area = false;
};

std::pair<double, double> parse_size(const std::string& s) {
  const auto x = s.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument(s);
    const double w = std::stod(s.substr(0, x)), h = std::stod(s.substr(x + 1));
    if (!(w > 0 && h > 0)) throw std::invalid_argument(s);
    return {w, h};
  } catch (const std::exception&) {
    throw geotrack::make_error({"", 0, "--frame-size"}, "expected WxH in pixels", s);
  }
}

template <class S, class E>
geotrack::traffic::DatasetTable run_with(const geotrack::TrackTable& t, const geotrack::geo::Chain& chain,
                                         const geotrack::traffic::PostprocessOptions& o,
                                         const geotrack::traffic::PostprocessInputs& in, const S& s, const E& e) {
  return geotrack::traffic::postprocess(t, chain, o, in, s, e);
}

void run(const Args& a) {
  using namespace geotrack;
  const auto t0 = std::chrono::steady_clock::now();
  cli::PipelineConfig cfg = cli::load_pipeline_config(a.config);
  if (!a.crs.empty()) cfg.georef.target_crs = a.crs;
  if (a.min_traj_length >= 0) cfg.georef.min_traj_length = a.min_traj_length;
  if (a.interpolate) cfg.extraction.interpolate = true;
  if (!a.smoother.empty()) cfg.georef.filter_type = a.smoother;
  const auto [W, H] = parse_size(a.frame_size);
  traffic::PostprocessOptions opt = cli::postprocess_options(cfg, W, H, a.fps);
  opt.run_extraction = a.recompute;
  opt.output_filter.inclusive = a.inclusive;

  TrackTable tracks = io::read_tracks(a.tracks);
  if (!a.vid_transf.empty()) {  // the stabilised boxes are in the track file; check the file matches it
    const auto hs = io::read_vid_transf(a.vid_transf);
    for (std::size_t i = 0; i < tracks.size(); ++i)
      if (tracks.frame[i] != cfg.georef.ref_frame && !hs.count(tracks.frame[i]) && hs.size() > 0) {
        std::fprintf(stderr, "geotrack: warning: %s has no homography for frame %lld of %s\n", a.vid_transf.c_str(),
                     static_cast<long long>(tracks.frame[i]), a.tracks.c_str());
        break;
      }
  }
  const Homography h = io::read_geo_transf(a.geo_transf);
  if (const auto chk = check_frame_homography(h, W, H); !chk)  // docs/security.md: degenerate geometry
    throw make_error({a.geo_transf}, "cannot georeference a " + a.frame_size + " frame: " + chk.reason);
  std::string format = a.ortho_format;
  if (format.empty() && cfg.georef.geo_source) {
    const auto& g = *cfg.georef.geo_source;
    format = g == "metadata-tif" ? "geotiff" : g == "center-text-file" ? "center" : g == "text-file" ? "text" : g;
  }
  if (format.empty()) {
    const auto ext = std::filesystem::path(a.ortho_params).extension().string();
    format = ext == ".tif" || ext == ".tiff" ? "geotiff" : !a.ortho_center.empty() ? "center" : "text";
  }
  geo::OrthoAffine affine;
  if (format == "text") {
    affine = io::read_ortho_text(a.ortho_params);
  } else if (format == "center") {
    if (a.ortho_center.empty()) throw make_error({"", 0, "--ortho-center"}, "the center format needs the cut-out's centre file");
    if (!(a.ortho_width_px > 0)) throw make_error({"", 0, "--ortho-width"}, "the center format needs the cut-out image width (px)");
    const double original = cfg.georef.cutout_width_px.value_or(a.ortho_width_px);
    affine = geo::affine_from_center(io::read_ortho_text(a.ortho_params), io::read_ortho_center(a.ortho_center), original,
                                     a.ortho_width_px);
  } else if (format == "geotiff") {
    try {
      affine = geo::affine_from_geotiff(io::read_geotiff_tags(a.ortho_params), a.pixel_is_area);
    } catch (const Error& e) {
      if (std::string_view(e.what()).find(a.ortho_params) != std::string_view::npos) throw;
      throw Error(a.ortho_params + ": " + e.what());
    }
  } else {
    throw make_error({"", 0, "--ortho-format"}, "expected text, center or geotiff", format);
  }
  const geo::Chain chain(h, affine, geo::crs_from_name(cfg.georef.target_crs));

  std::optional<traffic::FrameTimestamps> stamps;
  if (!a.flight_log.empty()) stamps = io::frame_timestamps(io::read_flight_log(a.flight_log));
  std::optional<traffic::RoadSegmentation> seg;
  if (!a.segmentation.empty()) seg = io::read_segmentation(a.segmentation);
  const traffic::PostprocessInputs in{stamps ? &*stamps : nullptr, seg ? &*seg : nullptr};

  traffic::DatasetTable d;
  const auto dim = cli::dimension_options(cfg, W, H);
  auto with_estimator = [&](const auto& smoother) {
    if (a.naive) return run_with(tracks, chain, opt, in, smoother, traffic::NaiveDimensionEstimator({.visibility = dim.visibility}));
    return run_with(tracks, chain, opt, in, smoother, traffic::AzimuthFilterEstimator(dim));
  };
  using traffic::smoothing::parse_boundary;
  if (cfg.georef.filter_type == "savgol") {
    traffic::smoothing::SavitzkyGolay::Options so{.window = cli::savgol_window(cfg), .order = 2};
    if (!a.boundary.empty()) so.boundary = parse_boundary(a.boundary);
    d = with_estimator(traffic::smoothing::SavitzkyGolay(so));
  } else {
    traffic::smoothing::Gaussian::Options go{.sigma = cfg.georef.kernel_size};
    if (!a.boundary.empty()) go.boundary = parse_boundary(a.boundary);
    d = with_estimator(traffic::smoothing::Gaussian(go));
  }
  // Rows the chain could not place (NaN positions) are left out of the CSV, with a warning.
  if (const auto u = traffic::drop_unlocated_rows(d); u.dropped > 0)
    std::fprintf(stderr,
                 "geotrack: warning: %zu rows left out: their position maps to infinity under %s (degenerate geometry; "
                 "first: vehicle %lld, frame %lld)\n",
                 u.dropped, a.geo_transf.c_str(), static_cast<long long>(u.first_vehicle), static_cast<long long>(u.first_frame));
  io::write_dataset(a.out, d);
  if (!cli::global_options().quiet) {
    std::size_t ids = 0;
    std::vector<TrackId> v = d.vehicle_id;
    std::sort(v.begin(), v.end());
    ids = static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "geotrack georeference: %zu track rows -> %zu CSV rows, %zu vehicles, %s, %.3f s -> %s\n",
                 tracks.size(), d.size(), ids, chain.crs().options().name.c_str(), s, a.out.c_str());
  }
}

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* c = app.add_subcommand("georeference", "Georeference a geo-trax track file and write the dataset CSV");
  c->add_option("tracks", args->tracks, "Track file <video>.txt (14 or 15 columns)")->required()->check(CLI::ExistingFile);
  c->add_option("--vid-transf", args->vid_transf, "Per-frame homographies <video>_vid_transf.txt (checked against the track frames; default: none)");
  c->add_option("--geo-transf", args->geo_transf, "H_ref->ortho file <video>_geo_transf.txt (9 values)")->required();
  c->add_option("--ortho-params", args->ortho_params, "Orthophoto parameters: text file, large-orthophoto text file (center), or GeoTIFF")->required();
  c->add_option("--ortho-format", args->ortho_format, "text | center | geotiff (default: georef.processing.geo_source, else from the file)");
  c->add_option("--ortho-center", args->ortho_center, "Cut-out centre file <loc>_center.txt (px; needed by --ortho-format center); default none");
  c->add_option("--ortho-width", args->ortho_width_px, "Width of the cut-out image used (px; center format; default: none)");
  c->add_flag("--pixel-is-area", args->pixel_is_area, "GeoTIFF PixelIsPoint: shift the origin half a pixel like GDAL (default: off, as the reference)");
  c->add_option("--flight-log", args->flight_log, "Flight log CSV for the Timestamp column (default: none = column omitted)");
  c->add_option("--segmentation", args->segmentation, "Road segmentation CSV for Road_Section/Lane_Number (default: none = omitted)");
  c->add_option("--fps", args->fps, "Video frame rate (frames/s; default 29.97002997)");
  c->add_option("--frame-size", args->frame_size, "Video frame size WxH (px; default 3840x2160)");
  c->add_option("--config", args->config, "YAML configuration (geotrax_default.yaml key names; default: built-in defaults)");
  c->add_option("--crs", args->crs, "Local CRS: epsg:5186 (default), epsg:5185..5188, epsg:326zz/327zz, tmerc:a,inv_f,lat0,lon0,k0,FE,FN");
  c->add_option("--smoother", args->smoother, "Speed smoother gaussian | savgol (default: georef.filtering.filter_type = gaussian)");
  c->add_option("--boundary", args->boundary, "Smoother boundary: reflect (Gaussian default), mirror, nearest (Savitzky-Golay default), constant, interp");
  c->add_option("--min-traj-length", args->min_traj_length, "Drop vehicles with fewer non-interpolated rows (rows; default 15)");
  c->add_flag("--inclusive-min-traj", args->inclusive, "Also drop vehicles with exactly min-traj-length rows (the paper's wording; default off)");
  c->add_flag("--interpolate", args->interpolate, "Fill track gaps and add Is_Interpolated (default: extraction.interpolate = false)");
  c->add_flag("--recompute", args->recompute, "Re-run min_track_length, class vote and pixel dimensions on the input (default off)");
  c->add_flag("--naive-dimensions", args->naive, "With --recompute: mean box sides instead of the azimuth filter (paper §4.1 baseline)");
  c->add_option("--out,-o", args->out, "Output CSV (written atomically)")->required();
  c->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("georeference", setup);

}  // namespace
