// SPDX-License-Identifier: MIT
/// @file `geotrack extract VIDEO`: detect, track and stabilise one video; writes the geo-trax track
/// file `<out>/<stem>.txt` and `<out>/<stem>_vid_transf.txt`, and prints a run summary.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli_overrides.hpp"
#include "command.hpp"
#include "geotrack/app/extract.hpp"
#include "geotrack/app/extract_summary.hpp"

namespace geotrack::cli {
namespace cmd_extract {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct ExtractArgs {
  std::string video, config, summary_json;
  DetectionSource det;
  ExtractRunOptions run;
  ConfigOverrides overrides;
};

void print_summary(const ExtractResult& r, const OutputPaths& out, int registration_threads) {
  const auto& rep = r.run;
  const double n = rep.frames > 0 ? static_cast<double>(rep.frames) : 1.0;
  std::fprintf(
      stderr,
      "extract: %lld frames (%dx%d, %.3f fps) in %.2f s = %.1f frames/s; %zu detections; %zu track rows, %zu tracks "
      "written (%zu ids tracked); %zu registration failures\n"
      "  per frame: decode wait %.1f ms, detect %.1f ms, register %.1f ms (on %d thread(s)), track %.1f ms, "
      "stabilise %.2f ms, "
      "decoder busy %.1f ms (second thread)\n"
      "  post-processing %.0f ms, writing %.0f ms -> %s\n",
      static_cast<long long>(rep.frames), r.info.width, r.info.height, r.info.fps, rep.wall_s, rep.frames_per_s(),
      rep.detections, r.rows_written, r.tracks_written, rep.tracks, rep.registration_failures,
      rep.ms.decode_wait_ms / n, rep.ms.detect_ms / n, rep.ms.register_ms / n, registration_threads,
      rep.ms.track_ms / n, rep.ms.stabilize_ms / n, rep.decode_ms / n, r.post_ms, r.write_ms,
      out.tracks.string().c_str());
}

void run(const ExtractArgs& a) {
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
  auto a = std::make_shared<ExtractArgs>();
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
  cmd->add_option(
      "-c,--config", a->config,
      "YAML configuration with the reference's key names (geotrax_default.yaml) or a preset name (default, confident, "
      "lenient, stable: geotrack config show); options below override it; "
      "default: built-in defaults (the paper's)");
  cmd->add_option(
      "--detections", a->det.detections,
      "Replayed detections instead of a model: a MOTChallenge file (frame,id,x,y,w,h,score[,class], 1-based frames), "
      "a folder of per-frame YOLO label files, or a geo-trax track file; default none");
  add_enum_option(cmd, "--detections-format", a->det.format, kDetectionFormatNames,
                  "Format of --detections: auto, mot, yolo, tracks; default auto (by content)");
  cmd->add_option("--yolo-pattern", a->det.yolo_pattern,
                  "YOLO label file name with one printf integer (file number), e.g. %06d.txt; default '<stem>_%d.txt' "
                  "(Ultralytics)");
  cmd->add_option("--yolo-offset", a->det.yolo_offset, "YOLO file number = frame index + this (frames); default 1");
  cmd->add_option(
         "--embeddings", a->det.embeddings,
         "Appearance vectors per detection for deepocsort/tracktrack: rows frame,index,v1,...,vD (1-based frame, "
         "index of the detection in its frame of --detections); default none (motion only)")
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--prefetch", a->run.prefetch,
         "Frames decoded ahead on the second thread (frames, >= 1; raised to 2 per registration thread); default 3")
      ->check(CLI::PositiveNumber);
  cmd->add_option(
         "--registration-threads", a->run.registration_threads,
         "Frames registered at once on worker threads (same output for any value); default 0 = one per hardware "
         "thread, at most 8")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag(
      "--restart", a->run.restart,
      "Ignore an existing checkpoint (<out>/<stem>.checkpoint/) and start from the first frame; default off (resume "
      "it when it matches the video, detections, configuration and geotrack version, else stop with an error)");
  cmd->add_option("--summary-json", a->summary_json,
                  "Also write the run summary (frames, timings per stage in ms) as JSON to this file; default none");
  a->overrides.add(cmd);
  cmd->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("extract", setup);

}  // namespace cmd_extract
}  // namespace geotrack::cli
