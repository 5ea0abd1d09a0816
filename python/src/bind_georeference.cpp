// SPDX-License-Identifier: MIT
/// @file Binding of the georeference stage (paper §3.5-3.6): app::GeoreferenceConfig as the class
/// geotrack.GeoreferenceConfig (with its error models and enums), the keyword arguments of
/// geotrack.georeference as its fields or the program's option names (a table of aliases), and
/// app::georeference on a track table, with any of the four tiers; it returns the dataset
/// table's columns.
#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "common.hpp"
#include "config_class.hpp"
#include "geotrack/app/georeference.hpp"
#include "geotrack/app/synth.hpp"
#include "geotrack/io/tracks.hpp"
#include "track_table.hpp"

namespace geotrack::python {

namespace {

using app::GeoreferenceConfig;

/// The error models and the GCP options: classes of their own, fields of GeoreferenceConfig.
void bind_error_models(py::module_& m) {
  bind_enum<geo::GcpModel>(
      m, "GcpModel",
      {geo::GcpModel::automatic, geo::GcpModel::similarity, geo::GcpModel::affine, geo::GcpModel::homography},
      "The gcp tier's model: auto (2 points similarity, 3 affine, 4 or more homography), similarity, affine or "
      "homography.");
  using T = geo::TelemetryTolerances;
  ConfigClass<T>(m, "TelemetryTolerances", "The telemetry tier's error model (GeoreferenceConfig.telemetry_sigma).")
      .field("height_m", &T::height_m,
             "sd of the height above the road (m): barometric altitude and the take-off point's height; default 1.")
      .field("focal_rel", &T::focal_rel, "Relative sd of the focal length; default 0.015.")
      .field("yaw_deg", &T::yaw_deg, "sd of the compass / gimbal yaw (deg); default 2.")
      .field("tilt_deg", &T::tilt_deg, "sd of the gimbal tilt about each image axis (deg); default 0.3.")
      .field("position_m", &T::position_m,
             "sd of the drone's GNSS position (m, per axis; the logged decimals add their rounding); default 1.5.")
      .field("position_decimals", &T::position_decimals,
             "Decimals of the logged latitude/longitude (0 = unquantised); set from the flight log; default 0.");
  using G = geo::GcpOptions;
  ConfigClass<G>(m, "GcpOptions", "The gcp tier's model and error model (GeoreferenceConfig.gcp_options).")
      .field("model", &G::model, "The fitted model; default auto (2 points similarity, 3 affine, 4+ homography).")
      .field("sigma_px", &G::sigma_px, "sd of a point's pixel position (px, per axis): clicking precision; default 1.")
      .field("sigma_m", &G::sigma_m, "sd of a point's surveyed position or a distance (m); default 0.05.")
      .field("prior_dof", &G::prior_dof,
             "Prior degrees of freedom of the measurement sd (a minimal fit keeps the prior); default 4.");
  using U = traffic::UncertaintyOptions;
  ConfigClass<U>(m, "UncertaintyOptions",
                 "The detector noise of the uncertainty columns (GeoreferenceConfig.uncertainty_options; the frame "
                 "rate is the run's fps).")
      .field("detector_sigma_px", &U::detector_sigma_px,
             "Per-axis sd of a detected box centre (px); default 1.76 (the paper's 2.21 px mean error).")
      .field("detector_correlation_s", &U::detector_correlation_s,
             "Correlation time of a vehicle's box errors (s, AR(1); 0 = independent per frame); default 1.")
      .field("speed_bias_term", &U::speed_bias_term,
             "Include the low-speed bias of |diff(position)| in the speed sd; default True.")
      .field("smoother_bias_term", &U::smoother_bias_term,
             "Include the smoother's bias (acceleration x the row weights' mean time offset) in the speed sd; "
             "default True.")
      .field("truncation_term", &U::truncation_term,
             "Include the truncation of boxes at the frame's edge (rows with Visibility 0: half the hidden part of "
             "the vehicle's full box) in the position sd; default True.");
}

void bind_georeference_config(py::module_& m) {
  bind_enum<app::GeoTier>(
      m, "GeoTier",
      {app::GeoTier::automatic, app::GeoTier::ortho, app::GeoTier::telemetry, app::GeoTier::gcp, app::GeoTier::scale},
      "The georeferencing tier: auto, ortho, telemetry, gcp or scale (docs/georeferencing.md).");
  bind_enum<app::OrthoFormat>(m, "OrthoFormat",
                              {app::OrthoFormat::text, app::OrthoFormat::center, app::OrthoFormat::geotiff},
                              "The orthophoto parameters: a text file, a large orthophoto's text file with a cut-out's "
                              "centre file (center), or a GeoTIFF's tags.");
  bind_enum<app::SpeedSmoother>(m, "SpeedSmoother", {app::SpeedSmoother::gaussian, app::SpeedSmoother::savgol},
                                "The speed smoother: gaussian or savgol (Savitzky-Golay).");
  using traffic::smoothing::Boundary;
  bind_enum<Boundary>(m, "Boundary",
                      {Boundary::reflect, Boundary::mirror, Boundary::nearest, Boundary::constant, Boundary::interp},
                      "A smoother's boundary: reflect (Gaussian default), mirror, nearest (Savitzky-Golay default), "
                      "constant or interp.");
  bind_error_models(m);

  using C = GeoreferenceConfig;
  ConfigClass<C>(m, "GeoreferenceConfig",
                 "The options of a georeferencing run (app::GeoreferenceConfig, docs/georeferencing.md): the "
                 "keyword arguments of geotrack.georeference, which also takes the program's option names "
                 "(georeference_options). The input files are georeference's own arguments.")
      .field("crs", &C::crs,
             "Local CRS: epsg:5186, epsg:5185..5188, epsg:326zz/327zz, tmerc:a,inv_f,lat0,lon0,k0,FE,FN; "
             "'' = georef.target_crs (default epsg:5186).")
      .field("min_traj_length", &C::min_traj_length,
             "Drop vehicles with fewer non-interpolated rows; None = georef.filtering.min_traj_length (15).")
      .field("smoother", &C::smoother, "Speed smoother gaussian | savgol; None = georef.filtering.filter_type.")
      .field("boundary", &C::boundary, "The smoother's boundary; None = the smoother's default.")
      .field("interpolate", &C::interpolate, "Fill track gaps and add Is_Interpolated (sets extraction.interpolate).")
      .field("zero_standing", &C::zero_standing,
             "Standing vehicles read 0 km/h instead of the smoothed magnitude of their position noise (sets "
             "georef.filtering.zero_standing; default False, the reference's speeds).")
      .field("recompute", &C::recompute, "Rerun min_track_length, class vote and pixel dimensions on the input.")
      .field("naive_dimensions", &C::naive_dimensions,
             "With recompute: mean box sides instead of the azimuth filter (paper §4.1 baseline).")
      .field("inclusive_min_traj", &C::inclusive_min_traj,
             "Also drop vehicles with exactly min_traj_length rows (the paper's wording).")
      .field("frame_width_px", &C::frame_width_px, "Video frame width (px), > 0; default 3840.")
      .field("frame_height_px", &C::frame_height_px, "Video frame height (px), > 0; default 2160.")
      .field("fps", &C::fps, "Video frame rate (frames/s), > 0; default 29.97002997.")
      .field("geo_source", &C::geo_source,
             "The tier: ortho | telemetry | gcp | scale | auto (default: ortho with geo_transf and ortho_params, else "
             "gcp with a gcp file, else telemetry with a flight log, else scale).")
      .field("ortho_format", &C::ortho_format,
             "ortho: text | center | geotiff; None = georef.processing.geo_source, else from the file.")
      .field("ortho_center", &C::ortho_center, "ortho: the cut-out's centre file (center format); '' = none.")
      .field("ortho_width_px", &C::ortho_width_px, "ortho: width of the cut-out image used (px; center format).")
      .field("pixel_is_area", &C::pixel_is_area,
             "ortho: GeoTIFF PixelIsPoint, shift the origin half a pixel like GDAL (default off, as the reference).")
      .field("ortho_sigma_px", &C::ortho_sigma_px,
             "ortho: corner error of the reference -> orthophoto homography (ortho px, per axis); default 1.04.")
      .field("ortho_abs_sigma_m", &C::ortho_abs_sigma_m,
             "ortho: the orthophoto's own absolute error (m, per axis); default 0.")
      .field("camera", &C::camera,
             "telemetry: camera model (mavic3, air2s, ...: geo::camera tables); '' = the log's, else mavic3.")
      .field("sensor_w_mm", &C::sensor_w_mm, "telemetry: sensor width (mm); with sensor_h_mm overrides the table.")
      .field("sensor_h_mm", &C::sensor_h_mm, "telemetry: sensor height (mm); with sensor_w_mm overrides the table.")
      .field("focal_mm", &C::focal_mm, "telemetry: real focal length (mm); 0 = from the log's focal_len.")
      .field("focal_35mm", &C::focal_35mm, "telemetry: 35 mm-equivalent focal length (mm); 0 = the log's.")
      .field("focal_is_real", &C::focal_is_real,
             "telemetry: the log's focal_len is the real focal length, not DJI's 35 mm equivalent.")
      .field("video_fraction", &C::video_fraction,
             "telemetry: fraction of the sensor width the video spans, (0, 1]; 0 = the table's.")
      .field("altitude_m", &C::altitude_m, "telemetry: camera height above the ground (m); 0 = the log's rel_alt.")
      .field("ground_height_m", &C::ground_height_m,
             "telemetry: height of the road above the take-off point (m); default 0.")
      .field("yaw_deg", &C::yaw_deg,
             "telemetry: bearing of the image's up direction (deg clockwise from north); None = the log's gb_yaw.")
      .field("pitch_deg", &C::pitch_deg, "telemetry: gimbal pitch (deg, -90 = nadir); None = the log's, else -90.")
      .field("roll_deg", &C::roll_deg,
             "telemetry: tilt of the optical axis toward image right (deg); None = the log's, else 0.")
      .field("telemetry_frame", &C::telemetry_frame,
             "telemetry: flight-log frame of the camera pose; None = the reference frame.")
      .field("telemetry_sigma", &C::telemetry_sigma, "telemetry: the error model (TelemetryTolerances).")
      .field("gcp", &C::gcp,
             "gcp: control-point CSV (x_px,y_px,lon_deg,lat_deg | x_px,y_px,easting_m,northing_m) or known distances "
             "(x1_px,y1_px,x2_px,y2_px,distance_m); '' = none.")
      .field("gcp_options", &C::gcp_options, "gcp: the model and its error model (GcpOptions).")
      .field("scale_m_per_px", &C::scale_m_per_px, "scale: metres per reference-frame pixel, > 0; 0 = none.")
      .field("scale_sigma_rel", &C::scale_sigma_rel, "scale: relative sd of the scale; default 0.02.")
      .field("uncertainty", &C::uncertainty,
             "Add Position_Sigma (m), Speed_Sigma (km/h), Length_Sigma and Width_Sigma (m) (docs/uncertainty.md).")
      .field("reg_sigma_file", &C::reg_sigma_file,
             "Per-frame registration error file <video>_reg_sigma.txt; '' = beside the track file when present.")
      .field("reg_sigma_px", &C::reg_sigma_px,
             "Registration error of frames without an estimate (px, per axis); default 0.3.")
      .field("uncertainty_options", &C::uncertainty_options, "The detector noise (UncertaintyOptions).")
      .field("error_draws", &C::error_draws,
             "Realisations of the rows' errors with their dependence (the georeferencing per clip, the registration "
             "per frame, the detector per vehicle), in df.attrs['error_draws']; implies uncertainty; 0 = none.")
      .field("error_draw_seed", &C::error_draw_seed, "Seed of the error draws; default 1.");
}

/// A keyword of geotrack.georeference that is not a field: the program's option name (with '_')
/// and how it sets the configuration.
struct Alias {
  std::string name;
  std::string target;  ///< the field(s) it sets (its help)
  std::function<void(GeoreferenceConfig&, py::handle)> set;
};

/// Sets `field` of configuration `c` (a ConfigClass) to `v`.
template <class S>
void set_one(S& c, const std::string& field, py::handle v) {
  py::dict d;
  d[py::str(field)] = v;
  ConfigClass<S>::set_fields(c, py::reinterpret_borrow<py::kwargs>(d), "georeference");
}

/// An alias of field `field`.
Alias renamed(const char* name, const char* field) {
  return {name, field, [f = std::string(field)](GeoreferenceConfig& c, py::handle v) { set_one(c, f, v); }};
}

/// An alias of field `field` of the nested configuration `member` (named `member_name`).
template <class S>
Alias nested(const char* name, S GeoreferenceConfig::*member, const char* member_name, const char* field) {
  return {name, std::string(member_name) + "." + field,
          [member, f = std::string(field)](GeoreferenceConfig& c, py::handle v) { set_one(c.*member, f, v); }};
}

/// (w, h) from "WxH" text or a 2-sequence of numbers; `integers`: whole numbers only.
/// @throws Error (bad text) or TypeError naming `key`.
std::pair<double, double> wxh_value(py::handle v, const char* key, bool integers, const char* what) {
  if (py::isinstance<py::str>(v)) {
    const std::string s = v.cast<std::string>();
    if (integers) {
      const auto [w, h] = io::parse_wxh_int(s, {"", 0, key}, what);
      return {static_cast<double>(w), static_cast<double>(h)};
    }
    return io::parse_wxh(s, {"", 0, key}, what);
  }
  if ((py::isinstance<py::tuple>(v) || py::isinstance<py::list>(v)) && py::len(v) == 2) {
    const auto t = py::reinterpret_borrow<py::sequence>(v);
    const bool ok = integers ? PyIndex_Check(t[0].ptr()) && PyIndex_Check(t[1].ptr())
                             : PyNumber_Check(t[0].ptr()) && PyNumber_Check(t[1].ptr());
    if (ok) return {t[0].cast<double>(), t[1].cast<double>()};
  }
  throw py::type_error(std::string("expected \"WxH\" or (width, height) ") +
                       (integers ? "in pixels" : "in millimetres") + ", got " + type_name(v) + " " +
                       std::string(py::repr(v)));
}

/// The program's option names that are not field names, in the program's order.
const std::vector<Alias>& aliases() {
  using C = GeoreferenceConfig;
  static const std::vector<Alias> table = {
      {"frame_size", "frame_width_px, frame_height_px: \"WxH\", (width, height) or FrameSize",
       [](C& c, py::handle v) {
         if (py::isinstance<app::FrameSize>(v)) {
           const auto s = v.cast<app::FrameSize>();
           c.frame_width_px = s.width, c.frame_height_px = s.height;
           return;
         }
         const auto [w, h] = wxh_value(v, "frame_size", true, "expected WxH in pixels");
         if (!(w > 0 && h > 0 && w <= 1e6 && h <= 1e6))
           throw make_error({"", 0, "frame_size"}, "expected WxH in pixels", value_text(w) + "x" + value_text(h));
         c.frame_width_px = static_cast<int>(w), c.frame_height_px = static_cast<int>(h);
       }},
      renamed("ortho_width", "ortho_width_px"),
      renamed("ortho_abs_sigma", "ortho_abs_sigma_m"),
      {"sensor_mm", "sensor_w_mm, sensor_h_mm: \"WxH\" or (width, height) in mm",
       [](C& c, py::handle v) {
         const auto [w, h] = wxh_value(v, "sensor_mm", false, "expected WxH in millimetres");
         if (!(w > 0 && h > 0))
           throw make_error({"", 0, "sensor_mm"}, "expected WxH in millimetres", value_text(w) + "x" + value_text(h));
         c.sensor_w_mm = w, c.sensor_h_mm = h;
       }},
      renamed("altitude", "altitude_m"),
      renamed("ground_height", "ground_height_m"),
      renamed("yaw", "yaw_deg"),
      renamed("pitch", "pitch_deg"),
      renamed("roll", "roll_deg"),
      nested("altitude_sigma", &C::telemetry_sigma, "telemetry_sigma", "height_m"),
      nested("focal_sigma", &C::telemetry_sigma, "telemetry_sigma", "focal_rel"),
      nested("yaw_sigma", &C::telemetry_sigma, "telemetry_sigma", "yaw_deg"),
      nested("tilt_sigma", &C::telemetry_sigma, "telemetry_sigma", "tilt_deg"),
      nested("position_sigma", &C::telemetry_sigma, "telemetry_sigma", "position_m"),
      nested("gcp_model", &C::gcp_options, "gcp_options", "model"),
      nested("gcp_sigma_px", &C::gcp_options, "gcp_options", "sigma_px"),
      nested("gcp_sigma_m", &C::gcp_options, "gcp_options", "sigma_m"),
      renamed("scale", "scale_m_per_px"),
      renamed("scale_sigma", "scale_sigma_rel"),
      renamed("reg_sigma", "reg_sigma_file"),
      nested("detector_sigma", &C::uncertainty_options, "uncertainty_options", "detector_sigma_px"),
      nested("detector_correlation", &C::uncertainty_options, "uncertainty_options", "detector_correlation_s"),
  };
  return table;
}

/// Runs `set`, naming keyword `key` (an alias) in a TypeError or ValueError it raises.
template <class F>
void with_key(const std::string& key, F&& set) {
  try {
    set();
  } catch (const py::type_error& e) {
    throw py::type_error("georeference(): " + key + ": " + e.what());
  } catch (const py::value_error& e) {
    throw py::value_error("georeference(): " + key + ": " + e.what());
  }
}

/// The configuration of a call: a copy of `options` (None: the defaults) with the keyword
/// arguments `fields` applied: GeoreferenceConfig's fields, or the program's option names
/// (aliases()). @throws TypeError for an unknown key (listing the valid ones), for a field given
/// twice (by its name and an alias) or a value of the wrong type; ValueError (or Error) for a bad value.
GeoreferenceConfig config_from(const py::object& options, const py::dict& fields) {
  if (!options.is_none() && !py::isinstance<GeoreferenceConfig>(options))
    throw py::type_error("georeference(): options: expected None or a GeoreferenceConfig, got " + type_name(options));
  GeoreferenceConfig c = options.is_none() ? GeoreferenceConfig{} : options.cast<GeoreferenceConfig>();
  std::vector<std::pair<std::string, std::string>> given;  // (field, the keyword that set it)
  for (const auto& [k, v] : fields) {
    const std::string key = py::str(k);
    const Alias* alias = nullptr;
    for (const Alias& a : aliases())
      if (a.name == key) alias = &a;
    if (alias == nullptr && !ConfigClass<GeoreferenceConfig>::has_field(key)) {
      std::string valid;
      for (const auto& n : ConfigClass<GeoreferenceConfig>::field_names()) valid += (valid.empty() ? "" : ", ") + n;
      valid += "; the program's names:";
      for (const Alias& a : aliases()) valid += " " + a.name + (&a == &aliases().back() ? "" : ",");
      throw py::type_error("georeference() got an unexpected keyword argument '" + key + "' (fields: " + valid + ")");
    }
    const std::string sets = alias ? alias->target.substr(0, alias->target.find(':')) : key;
    for (std::size_t start = 0; start <= sets.size();) {  // "frame_width_px, frame_height_px"
      const std::size_t end = std::min(sets.find(", ", start), sets.size());
      const std::string target = sets.substr(start, end - start);
      for (const auto& [field, by] : given)
        if (field == target) throw py::type_error("georeference(): give " + by + " or " + key + ", not both");
      given.emplace_back(target, key);
      start = end + 2;
    }
    if (alias)
      with_key(key, [&] { alias->set(c, v); });
    else
      set_one(c, key, v);  // its errors name GeoreferenceConfig.<key>
  }
  return c;
}

}  // namespace

void bind_georeference(py::module_& m) {
  bind_georeference_config(m);
  m.def(
      "_options_georeference",
      [] {
        py::list out;
        const py::object cls = py::module_::import("geotrack._geotrack").attr("GeoreferenceConfig");
        for (const auto& n : ConfigClass<GeoreferenceConfig>::field_names())
          out.append(py::make_tuple(n, py::str(cls.attr(n.c_str()).attr("__doc__"))));
        for (const Alias& a : aliases()) out.append(py::make_tuple(a.name, "the program's option: sets " + a.target));
        return out;
      },
      "[(keyword, help)] of geotrack.georeference: GeoreferenceConfig's fields, then the program's option names.");
  m.def(
      "_georeference_config",
      [](const py::object& options, const py::dict& fields) { return config_from(options, fields); },
      py::arg("options"), py::arg("fields"),
      "A copy of `options` (None: the defaults) with `fields` {keyword: value} applied (see georeference_options).");
  m.def(
      "_georeference",
      [](const py::object& tracks, const py::object& vid_transf, const py::object& geo_transf,
         const py::object& ortho_params, const py::object& flight_log, const py::object& segmentation,
         const py::object& config, const GeoreferenceConfig& options) {
        GeoreferenceConfig g = options;
        g.pipeline = pipeline_config(config);
        const PyTrackTable* table = nullptr;
        if (py::isinstance<PyTrackTable>(tracks))
          table = &tracks.cast<const PyTrackTable&>();
        else
          g.tracks = path_text(tracks, "tracks");
        std::optional<io::FrameHomographies> hs;
        std::string hs_label = "vid_transf";
        if (is_path(vid_transf)) {
          hs_label = path_text(vid_transf, "vid_transf");
          g.vid_transf = hs_label;
        } else if (!vid_transf.is_none()) {
          if (!py::isinstance<py::dict>(vid_transf))
            throw py::type_error(
                "vid_transf: expected None, a _vid_transf.txt path or a mapping {frame: (3, 3)}, got " +
                type_name(vid_transf));
          hs.emplace();
          for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(vid_transf))
            (*hs)[k.cast<FrameIndex>()] = homography_from(v, "vid_transf[frame]");
        }
        if (is_path(geo_transf))
          g.geo_transf = path_text(geo_transf, "geo_transf");
        else if (!geo_transf.is_none())
          g.ref_to_ortho = homography_from(geo_transf, "geo_transf");
        if (!ortho_params.is_none()) g.ortho_params = path_text(ortho_params, "ortho_params");
        if (!flight_log.is_none()) g.flight_log = path_text(flight_log, "flight_log");
        if (!segmentation.is_none()) g.segmentation = path_text(segmentation, "segmentation");

        app::GeoreferenceResult r;
        FrameIndex missing = -1;
        {
          py::gil_scoped_release nogil;
          app::validate(g);
          const app::PipelineConfig cfg = app::effective_pipeline(g);
          TrackTable read;
          if (!table) read = io::read_tracks(g.tracks.string());
          const TrackTable& t = table ? table->table : read;
          if (hs) missing = app::first_frame_without_homography(t, *hs, cfg.georef.ref_frame);
          r = app::georeference(t, g);
          if (r.frame_without_homography >= 0) missing = r.frame_without_homography;
        }
        auto warn = [](const std::string& text) {
          if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) < 0) throw py::error_already_set();
        };
        if (missing >= 0) warn(hs_label + " has no homography for frame " + std::to_string(missing) + " of the tracks");
        for (const std::string& w : r.warnings) warn(w);
        py::dict provenance = py::module_::import("json").attr("loads")(r.provenance.dump());
        py::object draws = py::none();
        if (r.draws.draws > 0) {  // the drawn columns, (draws, rows) each: the table's values plus the draw's errors
          const auto drawn = [&](const std::vector<double>& base, const std::vector<float>& err) {
            py::array_t<double> a({static_cast<py::ssize_t>(r.draws.draws), static_cast<py::ssize_t>(r.draws.rows)});
            double* o = a.mutable_data();
            for (std::size_t k = 0; k < err.size(); ++k)
              o[k] = std::isfinite(err[k]) ? base[k % r.draws.rows] + err[k] : std::nan("");
            return a;
          };
          py::dict dd;
          dd["Local_X"] = drawn(r.dataset.local_x, r.draws.dx_m);
          dd["Local_Y"] = drawn(r.dataset.local_y, r.draws.dy_m);
          dd["Vehicle_Speed"] = drawn(r.dataset.speed_kmh, r.draws.dspeed_kmh);
          draws = std::move(dd);
        }
        return py::make_tuple(dataset_columns(r.dataset), provenance, draws);
      },
      py::arg("tracks"), py::kw_only(), py::arg("vid_transf") = py::none(), py::arg("geo_transf") = py::none(),
      py::arg("ortho_params") = py::none(), py::arg("flight_log") = py::none(), py::arg("segmentation") = py::none(),
      py::arg("config") = py::none(), py::arg("options"),
      "The columns and the tier's provenance of geotrack.georeference (see there).");
}

}  // namespace geotrack::python
