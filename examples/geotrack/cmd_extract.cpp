// SPDX-License-Identifier: MIT
/// @file `geotrack extract VIDEO`: detect, track and stabilise one video; writes the geo-trax track
/// file `<out>/<stem>.txt` and `<out>/<stem>_vid_transf.txt`, and prints a run summary.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "extract_options.hpp"
#include "geotrack/app/extract.hpp"
#include "geotrack/app/extract_summary.hpp"

namespace geotrack::cli {
namespace cmd_extract {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct ExtractCommand : ExtractArgs {
  std::string video, summary_json;
};

void print_summary(const ExtractResult& r, const OutputPaths& out, int registration_threads) {
  const auto& rep = r.run;
  const double n = rep.frames > 0 ? static_cast<double>(rep.frames) : 1.0;
  std::fprintf(
      stderr,
      "extract: %lld frames (%dx%d, %.3f fps) in %.2f s = %.1f frames/s; %zu detections; %zu track rows, %zu tracks "
      "written (%zu ids tracked); %zu registration failures\n"
      "  per frame: decode wait %.1f ms, detect %.1f ms (waited for %.1f ms), register %.1f ms (on %d thread(s)), "
      "track %.1f ms, stabilise %.2f ms, "
      "decoder busy %.1f ms (second thread)\n"
      "  post-processing %.0f ms, writing %.0f ms -> %s\n",
      static_cast<long long>(rep.frames), r.info.width, r.info.height, r.info.fps, rep.wall_s, rep.frames_per_s(),
      rep.detections, r.rows_written, r.tracks_written, rep.tracks, rep.registration_failures,
      rep.ms.decode_wait_ms / n, rep.ms.detect_ms / n, rep.ms.detect_wait_ms / n, rep.ms.register_ms / n,
      registration_threads, rep.ms.track_ms / n, rep.ms.stabilize_ms / n, rep.decode_ms / n, r.post_ms, r.write_ms,
      out.tracks.string().c_str());
}

void run(const ExtractCommand& a) {
  PipelineConfig cfg = load_pipeline_config(a.config);
  a.overrides.apply(cfg);
  validate(cfg);
  const ExtractResult r = extract_video(a.video, cfg, a.det, a.run);
  const OutputPaths out = output_paths(a.video, cfg.output);
  if (!global_options().quiet) {
    print_summary(r, out, a.run.resolved_registration_threads());
    if (r.resumed_after >= 0)
      std::fprintf(stderr, "  resumed after frame %lld (%s); %lld frames over %llu resume(s)\n",
                   static_cast<long long>(r.resumed_after), pipeline::to_string(r.resume_method),
                   static_cast<long long>(r.totals.frames), static_cast<unsigned long long>(r.totals.resumes));
    if (r.checkpoints > 0)
      std::fprintf(stderr, "  %zu checkpoint(s) written in %.0f ms (%.2f %% of the run)\n", r.checkpoints,
                   r.checkpoint_ms, r.run.wall_s > 0 ? r.checkpoint_ms / 10.0 / r.run.wall_s : 0.0);
  }
  // Damage is never silent, not even with --quiet.
  if (!r.skipped.empty())
    std::fprintf(stderr, "extract: warning: %s: %zu damaged frame(s) skipped (no rows, no homography): %s\n",
                 a.video.c_str(), r.skipped.size(), frame_ranges(r.skipped).c_str());
  if (!r.stopped_early.empty())
    std::fprintf(stderr, "extract: warning: %s: %s; the outputs cover the frames decoded\n", a.video.c_str(),
                 r.stopped_early.c_str());
  if (!a.summary_json.empty()) {
    const auto j = extract_summary_json(r, a.video, a.run.resolved_registration_threads());
    io::write_file_atomic(a.summary_json, j.dump(2) + "\n");
  }
}

void setup(CLI::App& app) {
  auto a = std::make_shared<ExtractCommand>();
  auto* cmd = app.add_subcommand(
      "extract",
      "Detect, track and stabilise the vehicles of one video (paper §3.2-3.4): per frame, detect -> register to\n"
      "the reference frame (frame cut_frame_left) with the detections as masks -> track (BoT-SORT by default, or\n"
      "any of the six trackers, --tracker) -> stabilise the\n"
      "track boxes; then drop short tracks, vote classes and estimate pixel dimensions. Writes the geo-trax\n"
      "track file <out>/<stem>.txt and <out>/<stem>_vid_transf.txt (atomically). Decoding runs on a second thread.");
  cmd->add_option("video", a->video, "Input video (any format OpenCV/FFmpeg decodes)")
      ->required()
      ->check(CLI::ExistingFile);
  add_extract_options(cmd, *a);
  cmd->add_option("--summary-json", a->summary_json,
                  "Also write the run summary (frames, timings per stage in ms) as JSON to this file; default none");
  cmd->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("extract", setup);

}  // namespace cmd_extract
}  // namespace geotrack::cli
