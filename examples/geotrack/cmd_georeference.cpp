// SPDX-License-Identifier: MIT
/// @file `geotrack georeference`: a geo-trax track file -> the dataset CSV through one of four
/// georeferencing tiers (docs/georeferencing.md): `ortho`, `telemetry`, `gcp` or `scale`;
/// optionally with the uncertainty columns (docs/uncertainty.md), the tier and its inputs in
/// `<out>.georef.json`. Parses the options into app::GeoreferenceConfig and calls
/// app::georeference (include/geotrack/app/georeference.hpp).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "georeference.hpp"
#include "geotrack/app/georeference.hpp"
#include "geotrack/io/tracks.hpp"

namespace cmd_georeference {  // not anonymous: the program is a unity build (CMakeLists.txt)

/// The typed configuration, the --config file it is loaded from, and the files of the command.
struct Args {
  geotrack::app::GeoreferenceConfig g;
  std::string config_file, tracks, out;
};

void run(Args& a) {
  using namespace geotrack;
  const auto t0 = std::chrono::steady_clock::now();
  a.g.pipeline = app::load_pipeline_config(a.config_file);
  a.g.tracks = a.tracks;
  app::validate(a.g);
  (void)app::effective_pipeline(a.g);  // the configuration's errors before the track file is read
  const TrackTable tracks = io::read_tracks(a.tracks);
  const app::GeoreferenceResult r = app::georeference(tracks, a.g);
  if (r.frame_without_homography >= 0)
    std::fprintf(stderr, "geotrack: warning: %s has no homography for frame %lld of %s\n",
                 a.g.vid_transf.string().c_str(), static_cast<long long>(r.frame_without_homography), a.tracks.c_str());
  for (const std::string& w : r.warnings) std::fprintf(stderr, "geotrack: warning: %s\n", w.c_str());
  app::write_georeference(r, a.g, a.out);
  if (!cli::global_options().quiet) {
    std::vector<TrackId> v = r.dataset.vehicle_id;
    std::sort(v.begin(), v.end());
    const auto ids = static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr,
                 "geotrack georeference: %zu track rows -> %zu CSV rows, %zu vehicles, %s tier (%s), %.3f s -> %s\n",
                 tracks.size(), r.dataset.size(), ids, std::string(app::to_string(r.tier)).c_str(), r.crs_label.c_str(),
                 s, a.out.c_str());
    if (r.draws.draws > 0)
      std::fprintf(stderr, "geotrack georeference: %zu error draws -> %s\n", r.draws.draws,
                   app::error_draws_path(a.out).string().c_str());
    if (r.provenance.contains("lat_lon") && r.provenance["lat_lon"] != "known")
      std::fprintf(stderr, "geotrack georeference: Latitude/Longitude %s\n",
                   r.provenance["lat_lon"].get<std::string>().c_str());
  }
}

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto& g = args->g;
  auto* c = app.add_subcommand("georeference",
                               "Georeference a geo-trax track file and write the dataset CSV (docs/georeferencing.md)");
  c->add_option("tracks", args->tracks, "Track file <video>.txt (14 or 15 columns)")
      ->required()
      ->check(CLI::ExistingFile);
  geotrack::cli::add_georeference_stage_options(c, g, args->config_file);
  c->add_option("--out,-o", args->out,
                "Output CSV (written atomically); the provenance goes to <out>.georef.json, error draws to "
                "<out>.draws.csv")
      ->required();
  c->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("georeference", setup);

}  // namespace cmd_georeference
