// SPDX-License-Identifier: MIT
/// @file A downstream application on the library alone: a synthetic flight's video + replayed YOLO
/// detections -> extract (detect, register, track, stabilise) -> georeference (orthophoto tier,
/// lanes) -> the dataset CSV, the bytes `geotrack extract` and `geotrack georeference` write.
/// Usage: consumer FLIGHT_DIR OUT_DIR
#include <geotrack/app.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) return std::fprintf(stderr, "usage: consumer FLIGHT_DIR OUT_DIR\n"), 2;
  using namespace geotrack;
  const std::filesystem::path flight = argv[1], out = argv[2];
  try {
    app::global_options().quiet = true;  // no progress bar
    app::PipelineConfig cfg;             // the paper's defaults (or app::load_pipeline_config)
    cfg.output.folder = out;
    const auto e = app::extract_video(flight / "video.mp4", cfg, {flight / "detections", app::DetectionFormat::yolo});
    app::GeoreferenceConfig g;  // the orthophoto tier: H_ref->ortho and the orthophoto's affine
    g.tracks = out / "video.txt", g.vid_transf = out / "video_vid_transf.txt";
    g.geo_transf = flight / "geo_transf.txt", g.ortho_params = flight / "ortho_affine.txt";
    g.segmentation = flight / "segmentation.csv";
    g.frame_width_px = e.info.width, g.frame_height_px = e.info.height, g.fps = e.info.fps;
    const app::GeoreferenceResult r = app::georeference(io::read_tracks(g.tracks), g);
    app::write_georeference(r, g, out / "video.csv");
    std::printf("geotrack consumer ok (%zu tracks, %zu dataset rows)\n", e.tracks_written, r.dataset.size());
    return 0;
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "consumer: %s\n", ex.what());
    return 1;
  }
}
