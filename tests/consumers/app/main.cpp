// SPDX-License-Identifier: MIT
/// @file A downstream application on the library alone: video + replayed YOLO detections ->
/// extract (detect, register, track, stabilise, post-process) -> the track file and the
/// stabilisation homographies, the bytes `geotrack extract` writes.
/// Usage: consumer VIDEO DETECTIONS_DIR OUT_DIR
#include <geotrack/app/extract.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 4) return std::fprintf(stderr, "usage: consumer VIDEO DETECTIONS_DIR OUT_DIR\n"), 2;
  using namespace geotrack;
  try {
    app::PipelineConfig cfg;                           // the paper's defaults (or app::load_pipeline_config)
    cfg.output.folder = argv[3];                       // an absolute path: the files go there
    app::DetectionSource detections;                   // replayed detections, or a function of the frame
    detections.detections = argv[2];
    detections.format = app::DetectionFormat::yolo;
    app::global_options().quiet = true;                // no progress bar
    const app::ExtractResult r = app::extract_video(argv[1], cfg, detections);
    std::printf("geotrack consumer ok (app: %lld frames, %zu tracks)\n",
                static_cast<long long>(r.totals.frames), r.tracks_written);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
