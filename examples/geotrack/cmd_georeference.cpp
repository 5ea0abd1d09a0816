// SPDX-License-Identifier: MIT
/// @file `geotrack georeference`: a geo-trax track file -> the dataset CSV (the post-processing
/// chain of reference/postprocessing.md, traffic::postprocess with geo::Chain; georeference.hpp).
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "command.hpp"
#include "georeference.hpp"

namespace cmd_georeference {  // not anonymous: the program is a unity build (CMakeLists.txt)

void run(const geotrack::cli::GeoreferenceArgs& a) {
  using namespace geotrack;
  const auto t0 = std::chrono::steady_clock::now();
  const cli::PipelineConfig cfg = cli::georeference_config(a);
  (void)cli::parse_frame_size(a.frame_size);
  const TrackTable tracks = io::read_tracks(a.tracks);
  if (!a.vid_transf.empty()) {  // the stabilised boxes are in the track file; check the file matches it
    const FrameIndex k = cli::first_frame_without_homography(tracks, io::read_vid_transf(a.vid_transf), cfg.georef.ref_frame);
    if (k >= 0)
      std::fprintf(stderr, "geotrack: warning: %s has no homography for frame %lld of %s\n", a.vid_transf.c_str(),
                   static_cast<long long>(k), a.tracks.c_str());
  }
  const geo::Chain chain = cli::georeference_chain(a, cfg);
  const traffic::DatasetTable d = cli::georeference_tracks(tracks, a, cfg, chain);
  io::write_dataset(a.out, d);
  if (!cli::global_options().quiet) {
    std::vector<TrackId> v = d.vehicle_id;
    std::sort(v.begin(), v.end());
    const auto ids = static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "geotrack georeference: %zu track rows -> %zu CSV rows, %zu vehicles, %s, %.3f s -> %s\n",
                 tracks.size(), d.size(), ids, chain.crs().options().name.c_str(), s, a.out.c_str());
  }
}

void setup(CLI::App& app) {
  auto args = std::make_shared<geotrack::cli::GeoreferenceArgs>();
  auto* c = app.add_subcommand("georeference", "Georeference a geo-trax track file and write the dataset CSV");
  c->add_option("tracks", args->tracks, "Track file <video>.txt (14 or 15 columns)")->required()->check(CLI::ExistingFile);
  c->add_option("--vid-transf", args->vid_transf, "Per-frame homographies <video>_vid_transf.txt (checked against the track frames; default: none)");
  c->add_option("--geo-transf", args->geo_transf, "H_ref->ortho file <video>_geo_transf.txt (9 values)")->required();
  c->add_option("--ortho-params", args->ortho_params, "Orthophoto parameters: text file, large-orthophoto text file (center), or GeoTIFF")->required();
  c->add_option("--flight-log", args->flight_log, "Flight log CSV for the Timestamp column (default: none = column omitted)");
  c->add_option("--segmentation", args->segmentation, "Road segmentation CSV for Road_Section/Lane_Number (default: none = omitted)");
  geotrack::cli::add_georeference_options(c, *args);
  c->add_option("--out,-o", args->out, "Output CSV (written atomically)")->required();
  c->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("georeference", setup);

}  // namespace cmd_georeference
