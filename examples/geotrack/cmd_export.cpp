// SPDX-License-Identifier: MIT
/// @file `geotrack export`: a dataset CSV (or, for MOTChallenge, a track file) to the formats of
/// the tools users load trajectories into: GeoPackage, GeoJSON, FlatGeobuf (QGIS, GDAL), kepler.gl
/// trips, SUMO FCD, the LevelX/highD CSV layout, MOTChallenge (docs/exports.md).
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "command.hpp"
#include "geotrack/app/config.hpp"
#include "geotrack/core/md5.hpp"
#include "geotrack/exports.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/lane_relations.hpp"
#include "geotrack/version.hpp"
#if GEOTRACK_HAVE_GIS
#include "geotrack/exports/gdal.hpp"
#endif

namespace cmd_export {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string input, format, out, config, crs = "wgs84", local_crs, layers = "points,trajectories", video;
  std::string kepler_time = "unix_ms", kepler_config, sumo_offset, mot_box = "raw";
  double fps = 29.97002997, utc_offset_h = 0, standstill_mps = 0.5, speed_limit_mps = -1;
  int recording_id = 1, location_id = 1;
  bool no_kepler_config = false, skip_interpolated = false;
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
void note(const char* fmt, double a, double b = 0) {
  if (geotrack::cli::global_options().quiet) return;
  std::fprintf(stderr, fmt, a, b);
}

void run(const Args& a) {
  using namespace geotrack;
  const auto t0 = Clock::now();
  const std::filesystem::path out = a.out;
  static constexpr const char* kFormats[] = {"gpkg", "geojson", "fgb", "kepler", "sumo", "levelx", "mot"};
  if (std::find(std::begin(kFormats), std::end(kFormats), a.format) == std::end(kFormats))
    throw make_error({"", 0, "--format"}, "unknown format (gpkg, geojson, fgb, kepler, sumo, levelx, mot)", a.format);
  if (a.format == "mot") {
    const TrackTable t = io::read_tracks(a.input);
    note("geotrack export: read %.0f track rows in %.2f s\n", static_cast<double>(t.size()), since(t0));
    const auto rep = exports::write_mot_from_tracks(
        t, out, {.stabilized = a.mot_box == "stabilized", .skip_interpolated = a.skip_interpolated});
    note("geotrack export: wrote %.0f MOTChallenge rows in %.2f s\n", static_cast<double>(rep.written), since(t0));
    return;
  }
  const cli::PipelineConfig cfg = cli::load_pipeline_config(a.config);
  const std::string crs_name = a.local_crs.empty() ? cfg.georef.target_crs : a.local_crs;
  const geo::TransverseMercatorCrs crs = geo::crs_from_name(crs_name);
  exports::Provenance prov;
  prov.geotrack_version = GEOTRACK_VERSION_STRING;
  prov.config_hash = md5_hex(cli::to_yaml(cfg));
  prov.source_csv = std::filesystem::path(a.input).filename().string();
  prov.source_video = a.video.empty() ? std::filesystem::path(a.input).stem().string() : a.video;
  exports::set_crs(prov, crs);
  prov.fps = a.fps;

  const exports::DatasetInput in = exports::read_dataset_input(a.input);
  note("geotrack export: read %.0f rows in %.2f s\n", static_cast<double>(in.table.size()), since(t0));
  const traffic::HeadingOptions ho{.fps = a.fps, .standstill_mps = a.standstill_mps};
  const bool needs_motion = a.format != "kepler";
  traffic::DatasetMotion motion;
  if (needs_motion) {
    // without Local_X / Local_Y every row is unusable: no heading (the GIS formats still export)
    if (cfg.georef.filter_type == app::SpeedSmoother::savgol)
      motion =
          traffic::dataset_motion(in.table, ho, traffic::smoothing::SavitzkyGolay({.window = cli::savgol_window(cfg)}));
    else
      motion = traffic::dataset_motion(in.table, ho, traffic::smoothing::Gaussian({.sigma = cfg.georef.kernel_size}));
    note("geotrack export: heading of %.0f vehicles in %.2f s\n", static_cast<double>(motion.vehicles), since(t0));
  }
  exports::ExportReport rep;
  if (a.format == "gpkg" || a.format == "geojson" || a.format == "fgb") {
#if GEOTRACK_HAVE_GIS
    exports::GisOptions o;
    o.format = a.format == "gpkg"      ? exports::GisOptions::Format::gpkg
               : a.format == "geojson" ? exports::GisOptions::Format::geojson
                                       : exports::GisOptions::Format::flatgeobuf;
    o.points = a.layers.find("points") != std::string::npos;
    o.trajectories = a.layers.find("trajectories") != std::string::npos;
    if (a.crs != "wgs84" && a.crs != "local") throw make_error({"", 0, "--crs"}, "must be wgs84 or local", a.crs);
    o.local_crs = a.crs == "local";
    o.local_srs = exports::gdal_srs(crs);
    o.fps = a.fps, o.utc_offset_h = a.utc_offset_h;
    rep = exports::write_gis(in, motion, out, o, prov);
#else
    throw make_error({"", 0, "--format"},
                     "this geotrack was built without GDAL (Debian libgdal-dev): no GeoPackage/GeoJSON/FlatGeobuf",
                     a.format);
#endif
  } else if (a.format == "kepler") {
    exports::KeplerOptions o;
    if (a.kepler_time != "unix_ms" && a.kepler_time != "seconds")
      throw make_error({"", 0, "--kepler-time"}, "must be unix_ms or seconds", a.kepler_time);
    o.time = a.kepler_time == "seconds" ? exports::KeplerOptions::Time::seconds : exports::KeplerOptions::Time::unix_ms;
    o.fps = a.fps, o.utc_offset_h = a.utc_offset_h;
    if (!a.no_kepler_config)
      o.config = a.kepler_config.empty() ? out.parent_path() / (out.stem().string() + ".kepler.json")
                                         : std::filesystem::path(a.kepler_config);
    rep = exports::write_kepler_trips(in, out, o, prov);
  } else if (a.format == "sumo" || a.format == "levelx") {
    const traffic::LaneRelations rel = traffic::lane_relations(in.table, motion);
    if (rel.status == Status::ok) note("geotrack export: lane relations in %.2f s\n", since(t0));
    if (a.format == "sumo") {
      exports::SumoOptions o;
      o.fps = a.fps;
      if (!a.sumo_offset.empty()) {
        const auto c = a.sumo_offset.find(',');
        try {
          if (c == std::string::npos) throw std::invalid_argument(a.sumo_offset);
          o.offset_m = Vec2(std::stod(a.sumo_offset.substr(0, c)), std::stod(a.sumo_offset.substr(c + 1)));
        } catch (const std::exception&) {
          throw make_error({"", 0, "--sumo-offset"}, "expected E,N in metres", a.sumo_offset);
        }
      }
      rep = exports::write_sumo_fcd(in, motion, out, o, prov, rel.status == Status::ok ? &rel : nullptr);
    } else {
      exports::LevelxOptions o;
      o.recording_id = a.recording_id, o.location_id = a.location_id, o.fps = a.fps,
      o.speed_limit_mps = a.speed_limit_mps;
      rep = exports::write_levelx(in, motion, rel, out, o, prov);
    }
  } else {
    throw make_error({"", 0, "--format"}, "unknown format (gpkg, geojson, fgb, kepler, sumo, levelx, mot)", a.format);
  }
  if (!cli::global_options().quiet) {
    std::fprintf(stderr, "geotrack export: %zu rows -> %zu written, %zu vehicles", rep.rows, rep.written, rep.vehicles);
    if (rep.skipped_rows) std::fprintf(stderr, ", %zu rows without coordinates left out", rep.skipped_rows);
    if (rep.skipped_vehicles)
      std::fprintf(stderr, ", %zu single-point vehicles left out of the lines", rep.skipped_vehicles);
    std::fprintf(stderr, " in %.2f s\n", since(t0));
    for (const auto& f : rep.files) std::fprintf(stderr, "  %s\n", f.string().c_str());
  }
}

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* c =
      app.add_subcommand("export",
                         "Export a dataset CSV to GeoPackage / GeoJSON / FlatGeobuf (QGIS), kepler.gl trips, SUMO FCD, "
                         "the LevelX/highD layout, or a track file to MOTChallenge (docs/exports.md)");
  c->add_option("INPUT", args->input,
                "Dataset CSV <video>.csv (a geo-trax track file <video>.txt for --format mot); required")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--format", args->format, "gpkg | geojson | fgb | kepler | sumo | levelx | mot; required")->required();
  c->add_option(
       "--out", args->out,
       "Output file (levelx: output folder for NN_tracks.csv, NN_tracksMeta.csv, NN_recordingMeta.csv); required")
      ->required();
  c->add_option("-c,--config", args->config,
                "Configuration YAML or preset name (local CRS georef.transformation.target_crs, smoother, "
                "provenance hash); default: built-in defaults");
  c->add_option(
      "--crs", args->crs,
      "Geometry of the GIS formats: wgs84 (EPSG:4326) or local (the local CRS; not for geojson); default wgs84");
  c->add_option(
      "--local-crs", args->local_crs,
      "Local CRS of Local_X/Local_Y (epsg:5186, epsg:326zz, tmerc:...); default: the configuration's (epsg:5186)");
  c->add_option("--layers", args->layers,
                "GIS layers to write: points, trajectories or both (comma-separated); default points,trajectories");
  c->add_option("--fps", args->fps, "Frame rate for times and velocities (frames/s); default 29.97002997");
  c->add_option("--utc-offset", args->utc_offset_h,
                "The Timestamp column is UTC + this many hours (Songdo: 9); default 0 (taken as UTC)");
  c->add_option("--standstill", args->standstill_mps,
                "Below this smoothed speed the heading is held (m/s); default 0.5");
  c->add_option("--video", args->video, "Source video named in the provenance; default: the CSV's stem");
  c->add_option("--kepler-time", args->kepler_time,
                "kepler 4th coordinate: unix_ms (integer, needs Timestamp) or seconds (from frame 0); default unix_ms");
  c->add_option("--kepler-config", args->kepler_config,
                "Where the kepler.gl map configuration goes; default <out stem>.kepler.json");
  c->add_flag("--no-kepler-config", args->no_kepler_config, "Do not write the kepler.gl configuration; default off");
  c->add_option("--sumo-offset", args->sumo_offset,
                "SUMO x,y = Local_X,Local_Y minus E,N (m); default: floor of the minimum easting,northing");
  c->add_option("--recording-id", args->recording_id,
                "LevelX recording number NN (file prefix and id column, 0..99); default 1");
  c->add_option("--location-id", args->location_id, "LevelX locationId of the recording meta; default 1");
  c->add_option("--speed-limit", args->speed_limit_mps,
                "LevelX speedLimit of the recording meta (m/s); default -1 (unknown)");
  c->add_option("--mot-box", args->mot_box,
                "MOT box: raw (video frame px) or stabilized (reference frame px); default raw");
  c->add_flag("--skip-interpolated", args->skip_interpolated, "MOT: leave out rows marked interpolated; default off");
  c->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("export", setup);

}  // namespace cmd_export
