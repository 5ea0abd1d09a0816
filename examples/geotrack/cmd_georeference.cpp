// SPDX-License-Identifier: MIT
/// @file `geotrack georeference`: a geo-trax track file -> the dataset CSV (the post-processing
/// chain of geo-trax, traffic::postprocess) through one of four georeferencing
/// tiers (docs/georeferencing.md): `ortho` (geo::Chain, the reference's chain), `telemetry` (the
/// flight log's camera over a flat ground), `gcp` (ground control points or known distances) or
/// `scale` (metres per pixel); optionally with the uncertainty columns (docs/uncertainty.md). The
/// tier and its inputs are written to `<out>.georef.json` (provenance).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <variant>

#include "command.hpp"
#include "georeference.hpp"
#include "geotrack/app/config.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/gcp.hpp"
#include "geotrack/geo/geotiff.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/geo/planar.hpp"
#include "geotrack/geo/telemetry.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/gcp.hpp"
#include "geotrack/io/reg_sigma.hpp"
#include "geotrack/io/segmentation.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/uncertainty.hpp"
#include "geotrack/version.hpp"

namespace cmd_georeference {  // not anonymous: the program is a unity build (CMakeLists.txt)

/// The options of the ortho chain (georeference.hpp, shared with the Python module) and the tiers'.
struct Args : geotrack::cli::GeoreferenceArgs {
  // tiers
  std::string geo_source = "auto";
  std::string camera, sensor_mm, gcp, gcp_model = "auto", reg_sigma_file;
  double focal_mm = 0, focal_35mm = 0, altitude_m = 0, ground_height_m = 0, video_fraction = 0;
  double yaw_deg = std::nan(""), pitch_deg = std::nan(""), roll_deg = std::nan("");
  double scale_m_per_px = 0, scale_sigma = 0.02;
  std::int64_t telemetry_frame = -1;
  // uncertainty
  bool uncertainty = false, focal_is_real = false;
  geotrack::geo::TelemetryTolerances tol{};
  geotrack::geo::GcpOptions gcp_opt{};
  geotrack::traffic::UncertaintyOptions unc{};
  double reg_sigma_px = 0.3, ortho_sigma_px = 1.04, ortho_abs_sigma_m = 0;
};

/// "WxH" -> (W, H) for `option` in `unit`. @throws Error naming the option.
std::pair<double, double> parse_wxh(const std::string& s, const char* option, const char* unit) {
  const auto x = s.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument(s);
    const double w = std::stod(s.substr(0, x)), h = std::stod(s.substr(x + 1));
    if (!(w > 0 && h > 0)) throw std::invalid_argument(s);
    return {w, h};
  } catch (const std::exception&) {
    throw geotrack::make_error({"", 0, option}, std::string("expected WxH in ") + unit, s);
  }
}

template <class G, class S, class E>
geotrack::traffic::DatasetTable run_with(const geotrack::TrackTable& t, const G& geo,
                                         const geotrack::traffic::PostprocessOptions& o,
                                         const geotrack::traffic::PostprocessInputs& in, const S& s, const E& e) {
  return geotrack::traffic::postprocess(t, geo, o, in, s, e);
}

geotrack::io::FlightLog read_any_log(const std::string& path, double fps) {
  const auto ext = std::filesystem::path(path).extension().string();
  if (ext == ".srt" || ext == ".SRT") return geotrack::io::read_dji_srt(path, {.fps = fps});
  return geotrack::io::read_flight_log(path);
}

/// A tier ready to run: its georeferencer, error model and provenance.
struct Tier {
  std::string name, reason;
  std::variant<geotrack::geo::Chain, geotrack::geo::PlanarGeoreferencer> geo;
  geotrack::traffic::PositionModel error;
  nlohmann::ordered_json provenance;
  std::string crs_label;
};

Tier make_tier(const Args& a, const geotrack::cli::PipelineConfig& cfg, double W, double H,
               const geotrack::io::FlightLog* log) {
  using namespace geotrack;
  const bool has_ortho = !a.geo_transf.empty() && !a.ortho_params.empty();
  std::string src = a.geo_source, reason = "--geo-source " + a.geo_source;
  if (src == "auto") {
    // the best available: the orthophoto chain, then ground control, then the flight log, then a scale
    if (has_ortho)
      src = "ortho", reason = "auto: --geo-transf and --ortho-params given";
    else if (!a.gcp.empty())
      src = "gcp", reason = "auto: no orthophoto; --gcp given";
    else if (log != nullptr || a.altitude_m > 0)
      src = "telemetry", reason = "auto: no orthophoto or control points; flight log given";
    else if (a.scale_m_per_px > 0)
      src = "scale", reason = "auto: only --scale given";
    else
      throw make_error({"", 0, "--geo-source"},
                       "nothing to georeference with: give --geo-transf and --ortho-params (ortho), --gcp FILE (gcp), "
                       "--flight-log LOG (telemetry) or --scale M_PER_PX (scale)");
  }
  const geo::TransverseMercatorCrs crs = geo::crs_from_name(cfg.georef.target_crs);
  const FrameIndex ref = a.telemetry_frame >= 0 ? a.telemetry_frame : cfg.georef.ref_frame;
  Tier t{src, reason, geo::Chain(Homography::Identity(), {}, crs), {}, {}, crs.options().name};
  auto& p = t.provenance;
  p["geo_source"] = src;
  p["chosen_because"] = reason;
  if (src == "ortho") {
    if (!has_ortho) throw make_error({"", 0, "--geo-source ortho"}, "needs --geo-transf and --ortho-params");
    const geo::Chain chain = cli::georeference_chain(a, cfg);  // today's chain, unchanged
    t.error = geo::ortho_error_model(chain, W, H, a.ortho_sigma_px, a.ortho_abs_sigma_m);
    t.geo = chain;
    p["local_frame"] = crs.options().name;
    p["inputs"] = {{"geo_transf", a.geo_transf}, {"ortho_params", a.ortho_params}};
    p["error_model"] = {{"ortho_sigma_px", a.ortho_sigma_px}, {"ortho_abs_sigma_m", a.ortho_abs_sigma_m}};
    p["lat_lon"] = "known";
  } else if (src == "telemetry") {
    geo::TelemetryOptions to;
    to.camera = a.camera;
    if (!a.sensor_mm.empty()) {
      const auto [sw, sh] = parse_wxh(a.sensor_mm, "--sensor-mm", "millimetres");
      to.sensor_w_mm = sw, to.sensor_h_mm = sh;
    }
    if (a.focal_mm > 0) to.focal_mm = a.focal_mm;
    if (a.focal_35mm > 0) to.focal_35mm = a.focal_35mm;
    to.log_focal_is_35mm = !a.focal_is_real;
    if (a.video_fraction > 0) to.video_width_fraction = a.video_fraction;
    if (a.altitude_m > 0) to.height_m = a.altitude_m;
    to.ground_height_m = a.ground_height_m;
    if (std::isfinite(a.yaw_deg)) to.yaw_deg = a.yaw_deg;
    if (std::isfinite(a.pitch_deg)) to.pitch_deg = a.pitch_deg;
    if (std::isfinite(a.roll_deg)) to.roll_deg = a.roll_deg;
    const io::FlightLog empty;
    const geo::TelemetryInputs in = geo::telemetry_inputs(log ? *log : empty, ref, W, H, to);
    if (in.status != Status::ok)
      throw make_error({a.flight_log, 0, "rel_alt"},
                       "the telemetry tier cannot run: " + in.notes.back() + " (give --altitude M)");
    geo::TelemetryTolerances tol = a.tol;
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
  } else if (src == "gcp") {
    if (a.gcp.empty()) throw make_error({"", 0, "--geo-source gcp"}, "needs --gcp FILE");
    const io::GcpFile file = io::read_gcp_file(a.gcp);
    geo::GcpOptions go = a.gcp_opt;
    go.model = geo::parse_gcp_model(a.gcp_model);
    if (!file.points.empty()) {
      std::vector<geo::ControlPoint> cps;
      for (const auto& r : file.points)
        cps.push_back({r.px, r.lonlat ? crs.forward(r.position.y(), r.position.x()) : r.position});
      const geo::GcpFit f = geo::fit_gcp(cps, go);
      if (f.status != Status::ok)
        throw make_error({a.gcp}, "the control points cannot be fitted (" + std::string(to_string(f.status)) + ": " +
                                      value_text(cps.size()) + " points for a " + std::string(to_string(f.model)) +
                                      ")");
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
      if (f.status != Status::ok)
        throw make_error({a.gcp}, "no usable distance (pixel length and distance must be > 0)");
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
      throw make_error({a.gcp}, "no control point and no distance in the file");
    }
    p["error_model"] = {{"gcp_sigma_px", go.sigma_px}, {"gcp_sigma_m", go.sigma_m}, {"prior_dof", go.prior_dof}};
    p["inputs"] = {{"gcp", a.gcp}};
  } else if (src == "scale") {
    if (!(a.scale_m_per_px > 0)) throw make_error({"", 0, "--geo-source scale"}, "needs --scale M_PER_PX (> 0)");
    const geo::ScaleTier st = geo::scale_tier(a.scale_m_per_px, W, H, a.scale_sigma);
    t.geo = st.georeferencer;
    t.error = st.error;
    p["local_frame"] = "image: x right, y up (m), origin at the frame centre";
    p["lat_lon"] = "empty: a scale gives no position";
    p["m_per_px"] = a.scale_m_per_px;
    p["error_model"] = {{"scale_sigma_rel", a.scale_sigma}};
    t.crs_label = "image frame";
  } else {
    throw make_error({"", 0, "--geo-source"}, "expected auto, ortho, telemetry, gcp or scale", src);
  }
  return t;
}

void run(const Args& a) {
  using namespace geotrack;
  const auto t0 = std::chrono::steady_clock::now();
  const cli::PipelineConfig cfg = cli::georeference_config(a);
  const auto [W, H] = cli::parse_frame_size(a.frame_size);
  traffic::PostprocessOptions opt = cli::postprocess_options(cfg, W, H, a.fps);
  opt.run_extraction = a.recompute;
  opt.output_filter.inclusive = a.inclusive;

  const TrackTable tracks = io::read_tracks(a.tracks);
  if (!a.vid_transf.empty()) {  // the stabilised boxes are in the track file; check the file matches it
    const FrameIndex k =
        cli::first_frame_without_homography(tracks, io::read_vid_transf(a.vid_transf), cfg.georef.ref_frame);
    if (k >= 0)
      std::fprintf(stderr, "geotrack: warning: %s has no homography for frame %lld of %s\n", a.vid_transf.c_str(),
                   static_cast<long long>(k), a.tracks.c_str());
  }
  std::optional<io::FlightLog> log;
  if (!a.flight_log.empty()) log = read_any_log(a.flight_log, a.fps);
  const Tier tier = make_tier(a, cfg, W, H, log ? &*log : nullptr);

  std::optional<traffic::FrameTimestamps> stamps;
  if (log) stamps = io::frame_timestamps(*log);
  std::optional<traffic::RoadSegmentation> seg;
  if (!a.segmentation.empty()) {
    if (tier.name != "ortho")
      std::fprintf(
          stderr,
          "geotrack: warning: --segmentation is in orthophoto pixels; the %s tier has none, so Road_Section and "
          "Lane_Number stay empty\n",
          tier.name.c_str());
    seg = io::read_segmentation(a.segmentation);
  }
  const traffic::PostprocessInputs in{stamps ? &*stamps : nullptr, seg ? &*seg : nullptr};

  traffic::DatasetTable d;
  std::string reg_sigma_used;
  const auto dim = cli::dimension_options(cfg, W, H);
  auto with_smoother = [&](const auto& smoother) {
    std::visit(
        [&](const auto& geo) {
          if (a.naive)
            d = run_with(tracks, geo, opt, in, smoother,
                         traffic::NaiveDimensionEstimator({.visibility = dim.visibility}));
          else
            d = run_with(tracks, geo, opt, in, smoother, traffic::AzimuthFilterEstimator(dim));
        },
        tier.geo);
    if (!a.uncertainty) return traffic::UncertaintyReport{};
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
    std::string reg_file = a.reg_sigma_file;
    if (reg_file.empty()) {
      const auto p = std::filesystem::path(a.tracks);
      const auto guess = p.parent_path() / (p.stem().string() + "_reg_sigma.txt");
      if (std::filesystem::exists(guess)) reg_file = guess.string();
    }
    if (!reg_file.empty())
      for (const auto& [k, s] : io::read_reg_sigma(reg_file)) reg.per_frame_px[k] = s;
    traffic::UncertaintyOptions uo = a.unc;
    uo.fps = a.fps;
    reg_sigma_used = reg_file;
    return traffic::add_uncertainty(d, used, tier.error, reg, smoother, uo);
  };
  using traffic::smoothing::parse_boundary;
  traffic::UncertaintyReport urep;
  if (cfg.georef.filter_type == app::SpeedSmoother::savgol) {
    traffic::smoothing::SavitzkyGolay::Options so{.window = cli::savgol_window(cfg), .order = 2};
    if (!a.boundary.empty()) so.boundary = parse_boundary(a.boundary);
    urep = with_smoother(traffic::smoothing::SavitzkyGolay(so));
  } else {
    traffic::smoothing::Gaussian::Options go{.sigma = cfg.georef.kernel_size};
    if (!a.boundary.empty()) go.boundary = parse_boundary(a.boundary);
    urep = with_smoother(traffic::smoothing::Gaussian(go));
  }
  io::write_dataset(a.out, d);

  nlohmann::ordered_json prov = tier.provenance;
  prov["generator"] = std::string("geotrack ") + GEOTRACK_VERSION_STRING;
  prov["tracks"] = a.tracks;
  prov["dataset"] = a.out;
  prov["rows"] = d.size();
  prov["ortho_xy"] = tier.name == "ortho" ? "known" : "empty: no orthophoto";
  if (a.uncertainty) {
    prov["uncertainty"] = {
        {"columns", {"Position_Sigma (m, per axis)", "Speed_Sigma (km/h)", "Length_Sigma (m)", "Width_Sigma (m)"}},
        {"detector_sigma_px", a.unc.detector_sigma_px},
        {"detector_correlation_s", a.unc.detector_correlation_s},
        {"registration", reg_sigma_used.empty()
                             ? "constant " + value_text(a.reg_sigma_px) + " px (no _reg_sigma.txt)"
                             : "per frame from the registration's estimate (" + reg_sigma_used + ")"},
        {"median_position_sigma_m", urep.median_position_sigma_m},
        {"median_speed_sigma_kmh", urep.median_speed_sigma_kmh},
        {"median_scale_sigma_rel", urep.median_scale_sigma},
        {"median_registration_sigma_px", urep.median_registration_sigma_px}};
  }
  const auto outp = std::filesystem::path(a.out);
  io::write_file_atomic(outp.parent_path() / (outp.stem().string() + ".georef.json"), prov.dump(2) + "\n");
  if (!cli::global_options().quiet) {
    std::vector<TrackId> v = d.vehicle_id;
    std::sort(v.begin(), v.end());
    const auto ids = static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr,
                 "geotrack georeference: %zu track rows -> %zu CSV rows, %zu vehicles, %s tier (%s), %.3f s -> %s\n",
                 tracks.size(), d.size(), ids, tier.name.c_str(), tier.crs_label.c_str(), s, a.out.c_str());
    if (tier.provenance.contains("lat_lon") && tier.provenance["lat_lon"] != "known")
      std::fprintf(stderr, "geotrack georeference: Latitude/Longitude %s\n",
                   tier.provenance["lat_lon"].get<std::string>().c_str());
  }
}

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* c = app.add_subcommand("georeference",
                               "Georeference a geo-trax track file and write the dataset CSV (docs/georeferencing.md)");
  c->add_option("tracks", args->tracks, "Track file <video>.txt (14 or 15 columns)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option(
      "--geo-source", args->geo_source,
      "Georeferencing tier: ortho | telemetry | gcp | scale | auto (default auto: ortho when --geo-transf and "
      "--ortho-params are given, else gcp with --gcp, else telemetry with --flight-log, else scale)");
  c->add_option("--vid-transf", args->vid_transf,
                "Per-frame homographies <video>_vid_transf.txt (checked against the track frames; default: none)");
  c->add_option("--geo-transf", args->geo_transf,
                "ortho: H_ref->ortho file <video>_geo_transf.txt (9 values); default none");
  c->add_option(
      "--ortho-params", args->ortho_params,
      "ortho: orthophoto parameters: text file, large-orthophoto text file (center), or GeoTIFF; default none");
  c->add_option("--flight-log", args->flight_log,
                "Flight log, CSV or DJI .srt: the Timestamp column, and the telemetry tier's camera (default: none = "
                "no Timestamp)");
  c->add_option("--segmentation", args->segmentation,
                "Road segmentation CSV for Road_Section/Lane_Number (ortho px; default: none = omitted)");
  geotrack::cli::add_georeference_options(c, *args);
  // telemetry
  c->add_option("--camera", args->camera,
                "telemetry: camera model (mavic3, mavic3e, mavic3pro, mavic2pro, mavic2zoom, phantom4pro, air2s, "
                "mavicair2, air3, "
                "mini2, mini3pro, m30); default: the log's camera column, else mavic3");
  c->add_option("--sensor-mm", args->sensor_mm,
                "telemetry: sensor size WxH (mm), overrides the camera table; default: the table's");
  c->add_option("--focal-mm", args->focal_mm,
                "telemetry: real focal length (mm), overrides the log; default: from the log's focal_len");
  c->add_option("--focal-35mm", args->focal_35mm,
                "telemetry: 35 mm-equivalent focal length (mm), overrides the log; default: the log's");
  c->add_flag("--focal-is-real", args->focal_is_real,
              "telemetry: the log's focal_len is the real focal length, not DJI's 35 mm equivalent (default off)");
  c->add_option("--video-fraction", args->video_fraction,
                "telemetry: fraction of the sensor width the video spans, (0, 1]; default 1 (the table's)");
  c->add_option("--altitude", args->altitude_m,
                "telemetry: camera height above the ground (m), overrides the log's rel_alt; default: rel_alt");
  c->add_option("--ground-height", args->ground_height_m,
                "telemetry: height of the road above the take-off point (m); default 0");
  c->add_option("--yaw", args->yaw_deg,
                "telemetry: camera yaw, bearing of the image's up direction (deg clockwise from north); default: the "
                "log's gb_yaw, else unknown");
  c->add_option("--pitch", args->pitch_deg,
                "telemetry: gimbal pitch (deg, -90 = nadir); default: the log's gb_pitch, else -90");
  c->add_option("--roll", args->roll_deg,
                "telemetry: tilt of the optical axis toward image right (deg); default: the log's gb_roll, else 0");
  c->add_option(
      "--telemetry-frame", args->telemetry_frame,
      "telemetry: flight-log frame of the camera pose; default: the reference frame (georef.processing.ref_frame)");
  // gcp and scale
  c->add_option("--gcp", args->gcp,
                "gcp: control-point CSV (x_px,y_px,lon_deg,lat_deg | x_px,y_px,easting_m,northing_m | "
                "x1_px,y1_px,x2_px,y2_px,distance_m); default none");
  c->add_option(
      "--gcp-model", args->gcp_model,
      "gcp: auto (2 points similarity, 3 affine, 4+ homography) | similarity | affine | homography; default auto");
  c->add_option("--scale", args->scale_m_per_px, "scale: metres per reference-frame pixel; default none");
  c->add_option("--scale-sigma", args->scale_sigma,
                "scale: relative sd of --scale for the uncertainty (0.02 = 2 %); default 0.02");
  // uncertainty
  c->add_flag("--uncertainty", args->uncertainty,
              "Add Position_Sigma (m), Speed_Sigma (km/h), Length_Sigma and Width_Sigma (m) columns "
              "(docs/uncertainty.md; default off)");
  c->add_option("--reg-sigma", args->reg_sigma_file,
                "Per-frame registration error file <video>_reg_sigma.txt; default: beside the track file when present");
  c->add_option("--reg-sigma-px", args->reg_sigma_px,
                "Registration error of frames without an estimate (px, per axis); default 0.3");
  c->add_option("--detector-sigma", args->unc.detector_sigma_px,
                "Detector box-centre noise (px, per axis); default 1.76 (the paper's 2.21 px mean error)");
  c->add_option("--detector-correlation", args->unc.detector_correlation_s,
                "Correlation time of a vehicle's box errors (s, 0 = independent); default 1");
  c->add_option("--ortho-sigma-px", args->ortho_sigma_px,
                "ortho: corner error of the reference -> orthophoto homography (ortho px, per axis); default 1.04");
  c->add_option("--ortho-abs-sigma", args->ortho_abs_sigma_m,
                "ortho: the orthophoto's own absolute error (m, per axis); default 0");
  c->add_option("--altitude-sigma", args->tol.height_m, "telemetry: sd of the height above the road (m); default 1");
  c->add_option("--focal-sigma", args->tol.focal_rel, "telemetry: relative sd of the focal length; default 0.015");
  c->add_option("--yaw-sigma", args->tol.yaw_deg, "telemetry: sd of the yaw (deg); default 2");
  c->add_option("--tilt-sigma", args->tol.tilt_deg,
                "telemetry: sd of the gimbal tilt about each image axis (deg); default 0.3");
  c->add_option("--position-sigma", args->tol.position_m,
                "telemetry: sd of the GNSS position (m, per axis; logged decimals add their rounding); default 1.5");
  c->add_option("--gcp-sigma-px", args->gcp_opt.sigma_px,
                "gcp: sd of a point's pixel position (px, per axis); default 1");
  c->add_option("--gcp-sigma-m", args->gcp_opt.sigma_m,
                "gcp: sd of a point's surveyed position or a distance (m); default 0.05");
  c->add_option("--out,-o", args->out, "Output CSV (written atomically); the provenance goes to <out>.georef.json")
      ->required();
  c->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("georeference", setup);

}  // namespace cmd_georeference
