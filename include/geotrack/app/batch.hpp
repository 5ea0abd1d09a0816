// SPDX-License-Identifier: MIT
/// @file A batch (`geotrack batch`, docs/cluster.md): extract, then georeference and the report
/// when the orthophoto inputs are known, for every video of a folder or manifest, as typed calls
/// of the application layer. Finished outputs are skipped, so a rerun resumes; a shard K/N (or a
/// job array's index) splits the videos across processes; a bad video does not stop the batch:
/// each outcome goes to the batch's records (batch_records.hpp) and a rerun retries only the
/// videos that failed or did not finish.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "geotrack/app/batch_inputs.hpp"
#include "geotrack/app/batch_records.hpp"
#include "geotrack/app/config.hpp"
#include "geotrack/app/extract.hpp"
#include "geotrack/app/extract_summary.hpp"
#include "geotrack/app/georeference.hpp"
#include "geotrack/app/outputs.hpp"
#include "geotrack/app/progress.hpp"
#include "geotrack/app/shards.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/report/write.hpp"
#include "geotrack/version.hpp"

namespace geotrack::app {

/// The stages a batch runs per video, in order.
enum class BatchStage : std::uint8_t { extract, georeference, report };
inline constexpr const char* kBatchStageNames[] = {"extract", "georeference", "report"};
[[nodiscard]] constexpr std::string_view to_string(BatchStage s) noexcept {
  return kBatchStageNames[static_cast<int>(s)];
}

/// A batch: the defaults are `geotrack batch`'s.
struct BatchConfig {
  std::filesystem::path input;  ///< a folder (searched recursively) or a manifest file
  VideoDiscovery discovery;     ///< which files of the folder are videos
  /// The configuration of every stage (extract's, with its overrides; georeference reads the same
  /// one); `pipeline.output` names every video's files.
  PipelineConfig pipeline;
  std::string config_source;  ///< where `pipeline` came from, for the records ('' = built-in defaults)
  /// Replayed detections per video: `detection.detections` and `detection.embeddings` are path
  /// templates (expand_path_template); '' = detect with `pipeline.extraction.model`.
  DetectionSource detection;
  ExtractRunOptions run;  ///< how extract runs (threads, prefetch, restart)
  /// Every video's georeference options (tier, its parameters, segmentation, CRS, uncertainty);
  /// the batch fills in the video's files, frame rate and frame size, and `pipeline`.
  GeoreferenceConfig georeference;
  std::string geo_transf = "{out}/{stem}_geo_transf.txt";  ///< reference -> orthophoto homography, a path template
  std::filesystem::path ortho_params;       ///< orthophoto parameters: enables georeference ('' = extract only)
  std::optional<OrthoFormat> ortho_format;  ///< format of `ortho_params` (none = georeference's default)
  std::optional<Shard> shard;               ///< this process's shard (none = from the job array, else 1/1)
  int shards = 0;                           ///< the shard count for array indices without one (0 = none)
  bool overwrite = false;                   ///< rerun stages whose outputs exist
  bool dry_run = false;                     ///< say what would run, run nothing
  bool no_report = false;                   ///< write no interactive reports
  bool no_retry = false;                    ///< keep videos recorded as failed, damaged or truncated as they are
  std::filesystem::path report_dir;         ///< batch_report.json/.txt and batch_status/ ('' = see batch_report_dir)

  /// The default value of `geo_transf`.
  [[nodiscard]] static std::string default_geo_transf() { return BatchConfig{}.geo_transf; }
};

/// @throws Error naming the option and its value: no input, a shard count below 0, an empty
/// video extension.
inline void validate(const BatchConfig& c) {
  if (c.input.empty()) throw make_error({"", 0, "input"}, "a folder or manifest is required");
  if (c.shards < 0) throw make_error({"", 0, "shards"}, "expected a count >= 0", std::to_string(c.shards));
  for (const auto& e : c.discovery.extensions)
    if (e.empty()) throw make_error({"", 0, "extensions"}, "an empty extension", e);
  validate(c.pipeline);
}

/// The folder of the batch's records: `report_dir`, else an absolute output folder, else the
/// output folder's name under the input folder (a manifest's folder).
[[nodiscard]] inline std::filesystem::path batch_report_dir(const BatchConfig& c) {
  namespace fs = std::filesystem;
  if (!c.report_dir.empty()) return fs::absolute(c.report_dir);
  const fs::path folder(c.pipeline.output.folder);
  if (folder.is_absolute()) return folder;
  return fs::absolute(fs::is_directory(c.input) ? c.input / folder : c.input.parent_path() / folder);
}

/// Where the batch's index page goes: the shared output folder, else the input folder (or the manifest's).
[[nodiscard]] inline std::filesystem::path batch_index_path(const BatchConfig& c) {
  namespace fs = std::filesystem;
  const fs::path folder(c.pipeline.output.folder);
  if (folder.is_absolute()) return folder / "batch_report.html";
  return (fs::is_directory(c.input) ? c.input : c.input.parent_path()) / "batch_report.html";
}

/// One video's stages as the batch sees them before running them.
struct VideoPlan {
  std::filesystem::path video;
  OutputPaths out;
  DetectionSource detection;                             ///< the templates expanded for this video
  std::optional<GeoreferenceConfig> georeference;        ///< set when the video is georeferenced
  bool extract_done = false, georeference_done = false;  ///< the stage's last output exists
  bool report = false;                                   ///< the report is written after georeference
};

/// A video's plan. A synthetic flight's folder (`synth.json`, written by app::synthesize) supplies
/// what is not given: its detections (YOLO labels), orthophoto parameters, reference -> orthophoto
/// homography and road segmentation. Nothing is read but the folder listing.
[[nodiscard]] inline VideoPlan plan_video(const BatchConfig& c, const std::filesystem::path& video) {
  namespace fs = std::filesystem;
  VideoPlan p;
  p.video = video;
  p.out = output_paths(video, c.pipeline.output);
  p.detection = c.detection;
  const fs::path dir = video.parent_path();
  const bool synthetic = fs::exists(dir / "synth.json");
  fs::path ortho_params = c.ortho_params;
  std::optional<OrthoFormat> ortho_format = c.ortho_format;
  std::string geo_transf = c.geo_transf;
  fs::path segmentation = c.georeference.segmentation;
  if (synthetic) {
    if (p.detection.detections.empty() && c.pipeline.extraction.model.empty() && !p.detection.function &&
        fs::is_directory(dir / "detections"))
      p.detection.detections = "{dir}/detections", p.detection.format = DetectionFormat::yolo;
    if (ortho_params.empty() && fs::exists(dir / "ortho_affine.txt") && fs::exists(dir / "geo_transf.txt")) {
      ortho_params = dir / "ortho_affine.txt", ortho_format = OrthoFormat::text;
      if (geo_transf == BatchConfig::default_geo_transf()) geo_transf = "{dir}/geo_transf.txt";
    }
    if (segmentation.empty() && fs::exists(dir / "segmentation.csv"))  // the flight's lanes
      segmentation = dir / "segmentation.csv";
  }
  const auto expand = [&](const fs::path& t) {
    return t.empty() ? t : fs::path(expand_path_template(t.string(), video, p.out.dir));
  };
  p.detection.detections = expand(p.detection.detections);
  p.detection.embeddings = expand(p.detection.embeddings);
  const bool redo = c.overwrite;
  p.extract_done = !redo && fs::exists(p.out.tracks);  // written last by extract
  if (!ortho_params.empty()) {
    GeoreferenceConfig g = c.georeference;
    g.pipeline = c.pipeline;
    g.tracks = p.out.tracks, g.vid_transf = p.out.vid_transf;
    g.geo_transf = expand_path_template(geo_transf, video, p.out.dir);
    g.ortho_params = ortho_params, g.ortho_format = ortho_format;
    g.segmentation = segmentation;
    if (g.flight_log.empty()) {
      const fs::path log = dir / (video.stem().string() + ".csv");
      if (fs::exists(log)) g.flight_log = log;
    }
    p.georeference = std::move(g);
    p.georeference_done = !redo && fs::exists(p.out.csv);
    p.report = !c.no_report;
  }
  return p;
}

/// One line per stage of a plan, as a dry run prints it: "run: ..." or "skip (done): ...".
[[nodiscard]] inline std::vector<std::string> describe(const VideoPlan& p, bool overwrite) {
  std::vector<std::string> out;
  const auto line = [&](bool done, BatchStage s, const std::string& what) {
    out.push_back(std::string(done ? "skip (done): " : "run: ") + std::string(to_string(s)) + " " + what);
  };
  std::string ex = p.video.string() + " -> " + p.out.tracks.string();
  if (!p.detection.detections.empty())
    ex += " (detections " + p.detection.detections.string() + ", " + std::string(to_string(p.detection.format)) + ")";
  line(p.extract_done, BatchStage::extract, ex);
  if (!p.georeference) return out;
  line(p.georeference_done, BatchStage::georeference,
       p.out.tracks.string() + " -> " + p.out.csv.string() + " (orthophoto " + p.georeference->ortho_params.string() +
           ", " + p.georeference->geo_transf.string() + ")");
  if (p.report)
    line(p.extract_done && p.georeference_done && !overwrite && std::filesystem::exists(p.out.report),
         BatchStage::report, p.out.csv.string() + " -> " + p.out.report.string());
  return out;
}

/// What a batch did in this process.
struct BatchResult {
  Shard shard;                      ///< the shard this process ran
  std::size_t videos_found = 0;     ///< every video of the input (all shards)
  std::size_t videos_in_shard = 0;  ///< this shard's
  int stages_run = 0, stages_skipped = 0, report_failures = 0;
  std::map<VideoState, int> outcome;  ///< this shard's videos processed now, by outcome
  std::vector<std::string> plan;      ///< a dry run: what would run (describe), in order
  std::filesystem::path report_txt;   ///< the readable report ('' for a dry run)
  std::filesystem::path index_html;   ///< the reports' index page ('' = none written)
  std::string summary;                ///< the readable report's text
  /// Videos of this shard that are not ok.
  [[nodiscard]] int not_ok() const {
    int n = 0;
    for (const auto& [s, k] : outcome) n += s == VideoState::ok ? 0 : k;
    return n;
  }
};

/// Observes a batch: called after every stage that ran (to log, or to stop the process: a
/// hook may throw to cancel the batch).
struct BatchObserver {
  std::function<void(const VideoPlan&, BatchStage, double wall_s)> on_stage_done;
};

namespace detail {

/// The record's fields from an extraction.
inline void take_extract_result(const ExtractResult& r, VideoStatus& st) {
  st.frames = r.totals.frames;
  st.last_frame = r.last_frame;
  st.frames_in_container = r.frames_in_container;
  st.skipped_frames = frame_ranges(r.skipped);
  st.skipped_count = static_cast<long long>(r.skipped.size());
  st.message = r.stopped_early;
  st.status = parse_video_state(input_status(r));
}

/// The record's fields from an extraction's summary file (`<stem>_extract.json`).
inline void take_extract_summary(const std::filesystem::path& summary, VideoStatus& st) {
  const nlohmann::json j = nlohmann::json::parse(io::read_file(summary));
  st.frames = j.value("frames_total", 0LL);
  st.last_frame = j.value("last_frame", -1LL);
  st.frames_in_container = j.value("frames_in_container", -1LL);
  st.skipped_frames = j.value("skipped_ranges", std::string());
  st.skipped_count = j.contains("skipped_frames") ? static_cast<long long>(j["skipped_frames"].size()) : 0;
  st.message = j.value("stopped_early", std::string());
  st.status = parse_video_state(j.value("status", std::string("ok")));
}

/// What the batch records per video in `<stem>_run.json` (the report's provenance and the batch
/// index): version, host, inputs, the effective configuration, each stage's settings and time.
inline nlohmann::json run_record(const BatchConfig& c, const VideoPlan& p) {
  namespace fs = std::filesystem;
  nlohmann::json j;
  j["geotrack"] = std::string("geotrack ") + GEOTRACK_VERSION_STRING;
  j["started_utc"] = report::detail::utc_now();
  j["host"] = host_name();
  nlohmann::json in = {{"video", p.video.string()}};
  if (!p.detection.detections.empty()) in["detections"] = p.detection.detections.string();
  if (!c.pipeline.extraction.model.empty()) in["model"] = c.pipeline.extraction.model;
  if (p.georeference) {
    in["ortho_params"] = p.georeference->ortho_params.string();
    in["geo_transf"] = p.georeference->geo_transf.string();
    if (!p.georeference->flight_log.empty()) in["flight_log"] = p.georeference->flight_log.string();
  }
  const fs::path ortho = p.video.parent_path() / "orthophoto.png";  // a synthetic flight's orthophoto
  if (fs::exists(p.video.parent_path() / "synth.json") && fs::exists(ortho)) in["orthophoto"] = ortho.string();
  j["inputs"] = in;
  j["configuration_file"] = c.config_source.empty() ? "built-in defaults" : c.config_source;
  j["configuration"] = to_yaml(c.pipeline);
  j["stages"] = nlohmann::json::array();
  std::error_code ec;
  if (fs::exists(p.out.provenance, ec)) {  // keep the timings of stages this run skips
    try {
      const auto old = nlohmann::json::parse(io::read_file(p.out.provenance));
      if (old.contains("stages")) j["previous_stages"] = old["stages"];
    } catch (const std::exception&) {}
  }
  return j;
}

/// A stage's entry in the run record.
inline nlohmann::json stage_entry(BatchStage s, nlohmann::json settings, double wall_s) {
  return {{"name", std::string(to_string(s))}, {"wall_s", wall_s}, {"settings", std::move(settings)}};
}

/// A skipped stage's entry: its previous entry (with its time) when the record has one.
inline nlohmann::json skipped_entry(const nlohmann::json& record, BatchStage s) {
  const std::string name(to_string(s));
  if (record.contains("previous_stages"))
    for (const auto& prev : record["previous_stages"])
      if (prev.value("name", "") == name && prev.contains("wall_s")) {
        nlohmann::json j = prev;
        j["skipped"] = true;
        return j;
      }
  return {{"name", name}, {"skipped", true}};
}

/// Records a stage skipped because its outputs exist.
inline void note_skipped(nlohmann::json& record, const VideoPlan& p, BatchStage s, int& skipped) {
  ++skipped;
  record["stages"].push_back(skipped_entry(record, s));
  if (global_options().verbose)
    std::fprintf(stderr, "batch: skip %s of %s (outputs exist)\n", kBatchStageNames[static_cast<int>(s)],
                 p.video.string().c_str());
}

/// Runs extract on a planned video and writes its summary (`<stem>_extract.json`). @returns the
/// stage's settings for the run record.
template <class = void>
nlohmann::json run_extract_stage(const BatchConfig& c, const VideoPlan& p, VideoStatus& st) {
  const ExtractResult r = extract_video(p.video, c.pipeline, p.detection, c.run);
  io::write_file_atomic(
      p.out.extract_summary,
      extract_summary_json(r, p.video.string(), c.run.resolved_registration_threads()).dump(2) + "\n");
  take_extract_result(r, st);
  if (!global_options().quiet && (!r.skipped.empty() || !r.stopped_early.empty()))
    std::fprintf(stderr, "batch: warning: %s: %s\n", p.video.string().c_str(),
                 r.stopped_early.empty() ? ("damaged frames skipped: " + frame_ranges(r.skipped)).c_str()
                                         : r.stopped_early.c_str());
  nlohmann::json s = {{"tracks", p.out.tracks.filename().string()},
                      {"configuration", p.out.config.filename().string()},
                      {"frames", r.run.frames}};
  if (!p.detection.detections.empty())
    s["detections"] = p.detection.detections.string(), s["detections_format"] = to_string(p.detection.format);
  return s;
}

/// Runs georeference on a planned video: the frame rate and size from the video, the tracks and
/// homographies of its extraction. @returns the stage's settings for the run record.
template <class = void>
nlohmann::json run_georeference_stage(const VideoPlan& p) {
  GeoreferenceConfig g = *p.georeference;
  {
    cv::VideoCapture cap(p.video.string());
    if (!cap.isOpened()) throw make_error({p.video.string()}, "cannot open the video for its frame rate and size");
    g.fps = cap.get(cv::CAP_PROP_FPS);
    g.frame_width_px = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
    g.frame_height_px = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  }
  validate(g);
  const TrackTable tracks = io::read_tracks(g.tracks.string());
  const GeoreferenceResult r = georeference(tracks, g);
  if (!global_options().quiet) {
    if (r.frame_without_homography >= 0)
      std::fprintf(stderr, "batch: warning: %s has no homography for frame %lld\n", g.vid_transf.string().c_str(),
                   static_cast<long long>(r.frame_without_homography));
    for (const std::string& w : r.warnings) std::fprintf(stderr, "batch: warning: %s\n", w.c_str());
  }
  write_georeference(r, g, p.out.csv);
  return {{"tier", std::string(to_string(r.tier))},
          {"crs", r.crs_label},
          {"fps", g.fps},
          {"frame_size", std::to_string(g.frame_width_px) + "x" + std::to_string(g.frame_height_px)},
          {"dataset", p.out.csv.filename().string()}};
}

/// Writes a video's report page. @returns the stage's settings and adds the page's summary to the record.
inline nlohmann::json run_report_stage(const VideoPlan& p, nlohmann::json& record) {
  report::RunFiles files;
  files.csv = p.out.csv;
  const auto summary = report::write_report(report::discover_run_files(p.out.dir, files), {}, p.out.report);
  record["report"] = report::to_json(summary);
  record["report_file"] = p.out.report.filename().string();
  return {{"page", p.out.report.filename().string()}};
}

/// The running counts of a batch, and where its records go.
struct BatchRun {
  const BatchConfig& config;
  const BatchObserver& observer;
  BatchRecords records;
  Shard shard;
  BatchResult result;
};

/// Runs the stages of a plan that are not done, with the video's record saying "running" until
/// the video is done (a killed process leaves it so). @returns false when a stage failed.
template <class = void>
bool run_video_stages(BatchRun& b, const VideoPlan& p, const std::optional<VideoStatus>& prev, bool redo,
                      nlohmann::json& record, bool& ran_any) {
  VideoStatus st = prev.value_or(VideoStatus{});
  st.video = p.video.string(), st.status = VideoState::running, st.message.clear();
  st.attempts = (prev ? prev->attempts : 0) + 1;
  st.started = iso_now(), st.finished.clear();
  st.shard = std::to_string(b.shard.k) + "/" + std::to_string(b.shard.n), st.host = host_name(), st.job = job_id();
  if (redo) st.frames = 0, st.last_frame = -1, st.skipped_frames.clear(), st.skipped_count = 0;
  const auto t0 = std::chrono::steady_clock::now();
  VideoState result = prev && !redo ? prev->status : VideoState::ok;
  if (result == VideoState::running || result == VideoState::pending) result = VideoState::ok;
  bool failed = false;
  const auto stage = [&](BatchStage s, bool done, std::vector<std::filesystem::path> outputs, const auto& run) {
    if (failed) return;
    if (done) {
      note_skipped(record, p, s, b.result.stages_skipped);
      return;
    }
    st.stage = to_string(s);
    b.records.write(p.video, st);
    for (const auto& o : outputs) remove_stale_temporaries(o);
    const auto ts = std::chrono::steady_clock::now();
    nlohmann::json settings;
    try {
      if (global_options().verbose) std::fprintf(stderr, "batch: %s %s\n", st.stage.c_str(), p.video.string().c_str());
      settings = run();
    } catch (const Cancelled&) {
      throw;
    } catch (const std::exception& e) {  // the video fails, the batch goes on
      failed = true;
      st.message = e.what();
      std::fprintf(stderr, "batch: %s of %s failed: %s\n", st.stage.c_str(), p.video.string().c_str(), e.what());
      return;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count();
    ++b.result.stages_run, ran_any = true;
    record["stages"].push_back(stage_entry(s, std::move(settings), wall));
    if (s == BatchStage::extract) result = st.status;
    if (b.observer.on_stage_done) b.observer.on_stage_done(p, s, wall);
  };
  stage(BatchStage::extract, p.extract_done && !redo, {p.out.tracks, p.out.vid_transf},
        [&] { return run_extract_stage(b.config, p, st); });
  if (p.georeference)
    stage(BatchStage::georeference, p.georeference_done && !redo, {p.out.csv},
          [&] { return run_georeference_stage(p); });
  st.status = failed ? VideoState::failed : result;
  if (!failed) st.stage.clear();
  st.finished = iso_now();
  st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  b.records.write(p.video, st);
  ++b.result.outcome[st.status];
  return !failed;
}

/// One video of the shard: skipped when recorded bad and not retried, else its stages, its report
/// and its run record.
template <class = void>
void run_video(BatchRun& b, const std::filesystem::path& video) {
  namespace fs = std::filesystem;
  const BatchConfig& c = b.config;
  const std::optional<VideoStatus> prev = b.records.read(video);
  const bool recorded_bad = prev && is_bad(prev->status);
  if (recorded_bad && c.no_retry) {  // keep the record; it still counts as not ok
    ++b.result.outcome[prev->status];
    if (global_options().verbose)
      std::fprintf(stderr, "batch: not retrying %s (%s)\n", video.string().c_str(),
                   std::string(to_string(prev->status)).c_str());
    return;
  }
  const bool redo = c.overwrite || recorded_bad;  // a failed or damaged video is retried from scratch
  const VideoPlan p = plan_video(c, video);
  nlohmann::json record = run_record(c, p);
  bool ran_any = false, ok = true;
  if (p.extract_done && (!p.georeference || p.georeference_done) && !redo) {
    note_skipped(record, p, BatchStage::extract, b.result.stages_skipped);
    if (p.georeference) note_skipped(record, p, BatchStage::georeference, b.result.stages_skipped);
    if (prev && prev->status == VideoState::running) {  // killed after its last output, before its record
      VideoStatus st = *prev;
      st.status = VideoState::ok, st.stage.clear(), st.finished = iso_now();
      if (fs::exists(p.out.extract_summary)) take_extract_summary(p.out.extract_summary, st);
      b.records.write(video, st);
    }
  } else {
    ok = run_video_stages(b, p, prev, redo, record, ran_any);
  }
  if (p.report && ok) {
    if (fs::exists(p.out.report) && !c.overwrite && !ran_any) {
      ++b.result.stages_skipped;
    } else {
      record.erase("previous_stages");
      io::write_file_atomic(p.out.provenance, record.dump(2) + "\n");  // the report shows it
      const auto t0 = std::chrono::steady_clock::now();
      try {
        if (global_options().verbose) std::fprintf(stderr, "batch: report %s\n", video.string().c_str());
        nlohmann::json settings = run_report_stage(p, record);
        record["stages"].push_back(
            stage_entry(BatchStage::report, std::move(settings),
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
        ++b.result.stages_run;
      } catch (const std::exception& e) {
        ++b.result.report_failures;
        ok = false;
        std::fprintf(stderr, "batch: report of %s failed: %s\n", video.string().c_str(), e.what());
      }
    }
  }
  if (ok && (ran_any || record.contains("report") || !fs::exists(p.out.provenance))) {
    record.erase("previous_stages");
    io::write_file_atomic(p.out.provenance, record.dump(2) + "\n");
  }
}

/// The batch's index page: every video of the discovery (all shards), with what its _run.json says.
inline void write_index(const BatchConfig& c, const std::vector<std::filesystem::path>& all,
                        const std::filesystem::path& index) {
  namespace fs = std::filesystem;
  std::vector<report::BatchEntry> entries;
  for (const auto& video : all) {
    const OutputPaths out = output_paths(video, c.pipeline.output);
    report::BatchEntry e;
    e.video = video.string();
    std::error_code ec;
    if (fs::exists(out.report, ec)) e.report_href = report::relative_href(out.report, index.parent_path());
    if (fs::exists(out.provenance, ec)) {
      try {
        e.run = nlohmann::json::parse(io::read_file(out.provenance));
      } catch (const std::exception&) {
        e.run = nullptr;
      }
    }
    entries.push_back(std::move(e));
  }
  report::write_batch_index(index, "batch of " + std::to_string(all.size()) + " videos: " + c.input.string(), entries);
}

}  // namespace detail

/// Runs a batch: the videos of `config.input` (discover_videos), this process's shard of them
/// (resolve_shard), each one's stages that are not done, then the batch's report over all videos
/// (batch_report.json/.txt) and, when some video is georeferenced, the index of the reports.
/// A video that fails is recorded and the batch goes on: the result says how many are not ok.
/// A progress bar counts the videos (a ProgressHook on this thread observes it and may cancel).
/// @throws Error for a bad configuration, a missing input, a bad shard; or what `observer` throws.
template <class = void>
BatchResult run_batch(const BatchConfig& config, const BatchObserver& observer = {}) {
  namespace fs = std::filesystem;
  validate(config);
  if (!fs::exists(config.input)) throw make_error({config.input.string()}, "no such folder or manifest");
  detail::BatchRun b{
      config, observer, BatchRecords(batch_report_dir(config)), resolve_shard(config.shard, config.shards), {}};
  b.result.shard = b.shard;
  const auto all = discover_videos(config.input, config.discovery);
  std::vector<fs::path> mine;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(b.shard.n)) == b.shard.k - 1) mine.push_back(all[i]);
  b.result.videos_found = all.size(), b.result.videos_in_shard = mine.size();
  if (!global_options().quiet)
    std::fprintf(stderr, "batch: %zu videos found, shard %d/%d%s has %zu\n", all.size(), b.shard.k, b.shard.n,
                 b.shard.source.empty() ? "" : (" (" + b.shard.source + ")").c_str(), mine.size());
  if (config.dry_run) {
    for (const auto& video : mine)
      for (std::string& line : describe(plan_video(config, video), config.overwrite))
        b.result.plan.push_back(std::move(line));
    return b.result;
  }
  {
    Progress progress("batch", static_cast<long long>(mine.size()), "videos");
    for (const auto& video : mine) {
      detail::run_video(b, video);
      progress.advance();
    }
  }
  b.result.summary = b.records.write_report(all);
  b.result.report_txt = b.records.report_txt();
  const bool any_georeferenced = std::any_of(
      all.begin(), all.end(), [&](const fs::path& v) { return plan_video(config, v).georeference.has_value(); });
  if (!config.no_report && any_georeferenced) {
    b.result.index_html = batch_index_path(config);
    detail::write_index(config, all, b.result.index_html);
  }
  return b.result;
}

}  // namespace geotrack::app
