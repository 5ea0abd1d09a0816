// SPDX-License-Identifier: MIT
/// @file `geotrack batch`: runs extract (and georeference, when its inputs are given) for every
/// video of a folder or manifest, skipping finished outputs, split into shards for job arrays
/// (job_arrays.hpp), surviving bad videos: each video's outcome is recorded and reported
/// (batch_report.hpp), a rerun retries only the videos that failed or did not finish.
#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <unistd.h>

#include <chrono>

#include <opencv2/videoio.hpp>

#include "batch_report.hpp"
#include "command.hpp"
#include "config_files.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/version.hpp"
#include "job_arrays.hpp"
#include "geotrack/app/outputs.hpp"
#include "geotrack/app/config.hpp"
#include "program_args.hpp"
#include "geotrack/app/progress.hpp"
#include "geotrack/report/write.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;

namespace geotrack::cli {
namespace cmd_batch {  // not anonymous: the program is a unity build (CMakeLists.txt)

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct Discovery {
  std::vector<std::string> extensions{"mp4", "mov", "avi", "mkv"};
  std::vector<std::string> folders_exclude{"results"};
  std::vector<std::string> exclude_patterns;
};

/// Videos of a folder (recursive, sorted by path) or of a manifest (one path per line, '#'
/// comments, relative paths relative to the manifest's folder, order kept).
std::vector<fs::path> discover(const fs::path& input, const Discovery& d) {
  std::vector<fs::path> out;
  auto excluded_name = [&](const std::string& name) {
    return std::any_of(d.exclude_patterns.begin(), d.exclude_patterns.end(),
                       [&](const std::string& p) { return !p.empty() && name.find(p) != std::string::npos; });
  };
  if (fs::is_directory(input)) {
    for (auto it = fs::recursive_directory_iterator(input); it != fs::recursive_directory_iterator(); ++it) {
      const auto name = it->path().filename().string();
      if (it->is_directory()) {
        if (std::find(d.folders_exclude.begin(), d.folders_exclude.end(), name) != d.folders_exclude.end())
          it.disable_recursion_pending();
        continue;
      }
      std::string ext = lower(it->path().extension().string());
      if (!ext.empty()) ext.erase(0, 1);
      if (std::find(d.extensions.begin(), d.extensions.end(), ext) == d.extensions.end()) continue;
      if (excluded_name(name)) continue;
      out.push_back(it->path());
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  for (const ManifestEntry& e : read_manifest(input)) {
    if (!fs::exists(e.video)) throw make_error(e.where, "video not found", e.video.string());
    out.push_back(e.video);
  }
  return out;
}

/// Replaces {dir}, {stem}, {name} and {out} in a per-video path template.
std::string expand(std::string t, const fs::path& video, const OutputPaths& out) {
  const std::pair<std::string, std::string> keys[] = {{"{dir}", video.parent_path().string()},
                                                      {"{stem}", video.stem().string()},
                                                      {"{name}", video.filename().string()},
                                                      {"{out}", out.dir.string()}};
  for (const auto& [k, v] : keys)
    for (std::size_t p; (p = t.find(k)) != std::string::npos;) t.replace(p, k.size(), v);
  return t;
}

struct BatchOptions {
  std::string input;
  std::string shard;
  bool overwrite = false, dry_run = false, no_report = false;
  std::string config;
  OutputNaming naming;
  std::string detections, detections_format = "auto", model;
  std::string geo_transf = "{out}/{stem}_geo_transf.txt", ortho_params, ortho_format;
  Discovery discovery;
  std::vector<std::string> extract_args, georeference_args;
  int shards = 0;                      ///< --shards N: the count for array indices without one
  std::int64_t checkpoint_every = -1;  ///< --checkpoint-every for every extract (-1 = not given)
  bool no_retry = false;               ///< do not retry videos recorded as failed, damaged or truncated
  std::string report_dir;              ///< '' = the output folder (absolute) or <input folder>/<output folder>
  SlurmScript slurm{.tasks = 0};       ///< --slurm-script N (0 = off) and its #SBATCH values
  std::string script_out;              ///< where the script goes ('' = <report dir>/geotrack_batch.sbatch)
};

/// The report folder: --report-dir, else an absolute output folder, else the output folder
/// name under the input folder (a manifest's folder).
fs::path report_dir(const BatchOptions& o, const fs::path& input) {
  if (!o.report_dir.empty()) return fs::absolute(o.report_dir);
  const fs::path folder(o.naming.folder);
  if (folder.is_absolute()) return folder;
  return fs::absolute(fs::is_directory(input) ? input / folder : input.parent_path() / folder);
}

/// Writes the Slurm job-array script of `--slurm-script N` and says how to submit it.
void write_slurm_script(const BatchOptions& o, const fs::path& reports) {
  SlurmScript s = o.slurm;
  s.log_dir = reports / "slurm-logs";
  s.workdir = fs::current_path();
  std::error_code ec;
  s.exe = fs::canonical("/proc/self/exe", ec);
  if (ec) throw make_error({"/proc/self/exe"}, "cannot find the geotrack program for the script");
  const auto& argv = program_args();
  std::vector<std::string> args(argv.begin() + (argv.empty() ? 0 : 1), argv.end());
  s.batch_args = strip_options(
      args, {"--slurm-script", "--partition", "--time", "--cpus", "--mem", "--script-out", "--shard", "--shards"},
      {"--dry-run"});
  const fs::path out = o.script_out.empty() ? reports / "geotrack_batch.sbatch" : fs::path(o.script_out);
  fs::create_directories(s.log_dir);
  io::write_file_atomic(out, slurm_script(s));
  fs::permissions(out, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  std::printf("%s\n", out.string().c_str());
  if (!global_options().quiet)
    std::fprintf(stderr, "batch: wrote a %d-task Slurm job array to %s (logs in %s); submit it with: sbatch %s\n",
                 s.tasks, out.string().c_str(), s.log_dir.string().c_str(), shell_quote(out.string()).c_str());
}

/// The extract summary's fields in the video's record.
void take_extract_summary(const fs::path& summary, VideoStatus& st) {
  const nlohmann::json j = nlohmann::json::parse(io::read_file(summary));
  st.frames = j.value("frames_total", 0LL);
  st.last_frame = j.value("last_frame", -1LL);
  st.frames_in_container = j.value("frames_in_container", -1LL);
  st.skipped_frames = j.value("skipped_ranges", std::string());
  st.skipped_count = j.contains("skipped_frames") ? static_cast<long long>(j["skipped_frames"].size()) : 0;
  st.message = j.value("stopped_early", std::string());
  st.status = j.value("status", std::string("ok"));
}

/// A test hook: the process SIGKILLs itself after this many completed stages (a deterministic
/// stand-in for a node being killed midway through a job).
int kill_after_stages() {
  const char* v = std::getenv("GEOTRACK_BATCH_KILL_AFTER_STAGES");
  return v ? std::atoi(v) : -1;
}

/// A synthetic flight (`geotrack synth` output: a folder with synth.json) carries its own inputs:
/// unless given, its detections (YOLO labels), reference -> orthophoto homography, orthophoto
/// parameters and road segmentation are taken from the folder, so `geotrack batch FLIGHT_DIR`
/// needs no options.
BatchOptions with_folder_defaults(const BatchOptions& given, const fs::path& video) {
  BatchOptions o = given;
  const fs::path dir = video.parent_path();
  if (!fs::exists(dir / "synth.json")) return o;
  if (o.detections.empty() && o.model.empty() && fs::is_directory(dir / "detections"))
    o.detections = "{dir}/detections", o.detections_format = "yolo";
  if (o.ortho_params.empty() && fs::exists(dir / "ortho_affine.txt") && fs::exists(dir / "geo_transf.txt")) {
    o.ortho_params = (dir / "ortho_affine.txt").string(), o.ortho_format = "text";
    if (o.geo_transf == BatchOptions{}.geo_transf) o.geo_transf = "{dir}/geo_transf.txt";
  }
  const bool seg_given =
      std::find(o.georeference_args.begin(), o.georeference_args.end(), "--segmentation") != o.georeference_args.end();
  if (!seg_given && fs::exists(dir / "segmentation.csv"))  // the flight's lanes: Road_Section, Lane_Number
    o.georeference_args.insert(o.georeference_args.end(), {"--segmentation", (dir / "segmentation.csv").string()});
  return o;
}

/// The command line of a stage as one display string.
std::string command_line(const std::vector<std::string>& args) {
  std::string line = "geotrack";
  for (const auto& a : args) line += " " + shell_quote(a);
  return line;
}

/// What batch records per video in `<stem>_run.json` (the report's provenance and the batch
/// index): version, host, inputs, the effective configuration, and each stage's command and time.
nlohmann::json run_record(const BatchOptions& o, const fs::path& video, const std::string& detections,
                          const std::string& geo_transf) {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  nlohmann::json j;
  j["geotrack"] = std::string("geotrack ") + GEOTRACK_VERSION_STRING;
  j["started_utc"] = report::detail::utc_now();
  j["host"] = host;
  nlohmann::json in = {{"video", video.string()}};
  if (!detections.empty()) in["detections"] = detections;
  if (!o.model.empty()) in["model"] = o.model;
  if (!o.ortho_params.empty()) in["ortho_params"] = o.ortho_params, in["geo_transf"] = geo_transf;
  const fs::path log = video.parent_path() / (video.stem().string() + ".csv");
  if (fs::exists(log)) in["flight_log"] = log.string();
  const fs::path ortho = video.parent_path() / "orthophoto.png";  // a synthetic flight's orthophoto
  if (fs::exists(video.parent_path() / "synth.json") && fs::exists(ortho)) in["orthophoto"] = ortho.string();
  j["inputs"] = in;
  j["configuration_file"] = o.config.empty() ? "built-in defaults" : o.config;
  try {
    j["configuration"] = to_yaml(load_pipeline_config(o.config));
  } catch (const std::exception& e) {
    j["configuration"] = std::string("(not readable: ") + e.what() + ")";  // extract reports the error
  }
  if (!o.extract_args.empty()) j["extract_args"] = o.extract_args;
  if (!o.georeference_args.empty()) j["georeference_args"] = o.georeference_args;
  j["stages"] = nlohmann::json::array();
  return j;
}

/// Where the batch index goes: the shared output folder, else the input folder (or the manifest's).
fs::path batch_index_path(const BatchOptions& o) {
  const fs::path folder(o.naming.folder);
  if (folder.is_absolute()) return folder / "batch_report.html";
  const fs::path in(o.input);
  return (fs::is_directory(in) ? in : in.parent_path()) / "batch_report.html";
}

/// True when some video of the batch gets the georeference stage (so reports are written).
bool any_georef(const std::vector<fs::path>& videos, const BatchOptions& opts) {
  return std::any_of(videos.begin(), videos.end(),
                     [&](const fs::path& v) { return !with_folder_defaults(opts, v).ortho_params.empty(); });
}

void run_batch(const BatchOptions& opts) {
  const BatchOptions& o = opts;
  const fs::path input(o.input);
  if (!fs::exists(input)) throw make_error({o.input}, "no such folder or manifest");
  const BatchRecords records(report_dir(o, input));
  if (o.slurm.tasks > 0) {
    write_slurm_script(o, records.dir());
    return;
  }
  const Shard shard = resolve_shard(o.shard, o.shards);
  const auto all = discover(input, o.discovery);
  std::vector<fs::path> mine;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(shard.n)) == shard.k - 1) mine.push_back(all[i]);
  const bool quiet = global_options().quiet;
  if (!quiet)
    std::fprintf(stderr, "batch: %zu videos found, shard %d/%d%s has %zu\n", all.size(), shard.k, shard.n,
                 shard.source.empty() ? "" : (" (" + shard.source + ")").c_str(), mine.size());
  int stages_done = 0, skipped = 0, ran = 0, report_failures = 0;
  std::map<std::string, int> outcome;  // status -> videos of this shard processed now
  const int kill_after = kill_after_stages();
  Progress progress("batch", static_cast<long long>(mine.size()), "videos");
  for (const auto& video : mine) {
    const BatchOptions o = with_folder_defaults(opts, video);
    const bool georef = !o.ortho_params.empty();
    const OutputPaths out = output_paths(video, o.naming);
    const std::optional<VideoStatus> prev = o.dry_run ? std::nullopt : records.read(video);
    const bool recorded_bad =
        prev && (prev->status == "failed" || prev->status == "damaged" || prev->status == "truncated");
    if (recorded_bad && o.no_retry) {  // keep the record; it still counts as not ok
      ++outcome[prev->status];
      if (global_options().verbose)
        std::fprintf(stderr, "batch: not retrying %s (%s)\n", video.string().c_str(), prev->status.c_str());
      progress.advance();
      continue;
    }
    const bool redo = o.overwrite || recorded_bad;  // a failed or damaged video is retried from scratch
    // Stage 1: extract.
    std::vector<std::string> ex{"extract",       video.string(),   "--output-folder",
                                o.naming.folder, "--summary-json", out.extract_summary.string()};
    if (!o.config.empty()) ex.insert(ex.end(), {"--config", o.config});
    if (!o.detections.empty())
      ex.insert(ex.end(),
                {"--detections", expand(o.detections, video, out), "--detections-format", o.detections_format});
    if (!o.model.empty()) ex.insert(ex.end(), {"--model", o.model});
    if (o.checkpoint_every >= 0) ex.insert(ex.end(), {"--checkpoint-every", std::to_string(o.checkpoint_every)});
    ex.insert(ex.end(), o.extract_args.begin(), o.extract_args.end());
    const bool extract_done = fs::exists(out.tracks);  // written last by extract
    // Stage 2: georeference (needs the orthophoto parameters and the reference -> ortho homography).
    std::vector<std::string> geo;
    const std::string geo_transf = expand(o.geo_transf, video, out);
    if (georef) {
      cv::VideoCapture cap(video.string());
      const double fps = cap.get(cv::CAP_PROP_FPS);
      const int w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)),
                h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
      char fps_s[64];
      std::snprintf(fps_s, sizeof fps_s, "%.17g", fps);
      geo = {"georeference",   out.tracks.string(),
             "--vid-transf",   out.vid_transf.string(),
             "--geo-transf",   geo_transf,
             "--ortho-params", o.ortho_params,
             "--fps",          fps_s,
             "--frame-size",   std::to_string(w) + "x" + std::to_string(h),
             "--out",          out.csv.string()};
      if (!o.ortho_format.empty()) geo.insert(geo.end(), {"--ortho-format", o.ortho_format});
      if (!o.config.empty()) geo.insert(geo.end(), {"--config", o.config});
      const fs::path log = video.parent_path() / (video.stem().string() + ".csv");
      if (fs::exists(log)) geo.insert(geo.end(), {"--flight-log", log.string()});
      geo.insert(geo.end(), o.georeference_args.begin(), o.georeference_args.end());
    }
    const bool geo_done = fs::exists(out.csv);
    struct Stage {
      const char* name;
      std::vector<std::string>* args;
      bool done;
      std::vector<fs::path> outputs;
    };
    std::vector<Stage> stages{{"extract", &ex, extract_done && !redo, {out.tracks, out.vid_transf}}};
    if (georef) stages.push_back({"georeference", &geo, geo_done && !redo, {out.csv}});
    // Stage 3: the interactive report (needs the dataset CSV).
    const bool want_report = georef && !o.no_report;
    std::vector<std::string> rep_args{"report", out.dir.string(), "--csv", out.csv.string(), "-o", out.report.string()};
    if (o.dry_run) {
      for (auto& s : stages)
        std::printf("%s\n", (std::string(s.done ? "skip (done): " : "run: ") + command_line(*s.args)).c_str());
      if (want_report) {
        const bool report_done = fs::exists(out.report) && !o.overwrite &&
                                 std::all_of(stages.begin(), stages.end(), [](const Stage& s) { return s.done; });
        std::printf("%s\n", (std::string(report_done ? "skip (done): " : "run: ") + command_line(rep_args)).c_str());
      }
      continue;
    }
    // The run record (`<stem>_run.json`, the report's provenance).
    nlohmann::json record =
        run_record(o, video, o.detections.empty() ? std::string() : expand(o.detections, video, out), geo_transf);
    std::error_code ec;
    if (fs::exists(out.provenance, ec)) {  // keep the timings of stages this run skips
      try {
        const auto old = nlohmann::json::parse(io::read_file(out.provenance));
        if (old.contains("stages")) record["previous_stages"] = old["stages"];
      } catch (const std::exception&) {}
    }
    const auto note_skipped = [&](const Stage& s) {
      ++skipped;
      nlohmann::json j = {{"name", s.name}, {"command", command_line(*s.args)}, {"skipped", true}};
      if (record.contains("previous_stages"))
        for (const auto& p : record["previous_stages"])
          if (p.value("name", "") == s.name && p.contains("wall_s")) j = p, j["skipped"] = true;
      record["stages"].push_back(j);
      if (global_options().verbose)
        std::fprintf(stderr, "batch: skip %s of %s (outputs exist)\n", s.name, video.string().c_str());
    };
    bool ran_any = false, video_failed = false;
    if (std::all_of(stages.begin(), stages.end(), [](const Stage& s) { return s.done; })) {
      for (const auto& s : stages) note_skipped(s);
      if (prev && prev->status == "running") {  // killed after its last output, before its record
        VideoStatus st = *prev;
        st.status = "ok", st.stage.clear(), st.finished = iso_now();
        if (fs::exists(out.extract_summary)) take_extract_summary(out.extract_summary, st);
        records.write(video, st);
      }
    } else {
      // The record says "running" until the video is done: a killed process leaves it so.
      VideoStatus st = prev.value_or(VideoStatus{});
      st.video = video.string(), st.status = "running", st.message.clear();
      st.attempts = (prev ? prev->attempts : 0) + 1;
      st.started = iso_now(), st.finished.clear();
      st.shard = std::to_string(shard.k) + "/" + std::to_string(shard.n), st.host = host_name(), st.job = job_id();
      if (redo) st.frames = 0, st.last_frame = -1, st.skipped_frames.clear(), st.skipped_count = 0;
      const auto t0 = std::chrono::steady_clock::now();
      std::string result = prev && !redo ? prev->status : "ok";
      if (result == "running" || result == "pending") result = "ok";
      for (auto& s : stages) {
        if (s.done) {
          note_skipped(s);
          continue;
        }
        st.stage = s.name;
        records.write(video, st);
        for (const auto& p : s.outputs) remove_stale_temporaries(p);
        const auto ts = std::chrono::steady_clock::now();
        try {
          if (global_options().verbose) std::fprintf(stderr, "batch: %s %s\n", s.name, video.string().c_str());
          run_in_process(*s.args);
          ++ran;
          ran_any = true;
          if (std::string(s.name) == "extract") {
            take_extract_summary(out.extract_summary, st);
            result = st.status;
          }
        } catch (const std::exception& e) {
          video_failed = true;
          st.message = e.what();
          std::fprintf(stderr, "batch: %s of %s failed: %s\n", s.name, video.string().c_str(), e.what());
          break;  // later stages of this video need this one
        }
        record["stages"].push_back(
            {{"name", s.name},
             {"command", command_line(*s.args)},
             {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - ts).count()}});
        if (++stages_done == kill_after) std::raise(SIGKILL);
      }
      st.status = video_failed ? "failed" : result;
      if (!video_failed) st.stage.clear();
      st.finished = iso_now();
      st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      records.write(video, st);
      ++outcome[st.status];
    }
    if (want_report && !video_failed) {
      if (fs::exists(out.report) && !o.overwrite && !ran_any) {
        ++skipped;
      } else {
        record.erase("previous_stages");
        io::write_file_atomic(out.provenance, record.dump(2) + "\n");  // the report shows it
        const auto t0 = std::chrono::steady_clock::now();
        try {
          if (global_options().verbose) std::fprintf(stderr, "batch: report %s\n", video.string().c_str());
          report::RunFiles files;
          files.csv = out.csv;
          const auto summary = report::write_report(report::discover_run_files(out.dir, files), {}, out.report);
          record["stages"].push_back(
              {{"name", "report"},
               {"command", command_line(rep_args)},
               {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}});
          record["report"] = report::to_json(summary);
          record["report_file"] = out.report.filename().string();
          ++ran;
        } catch (const std::exception& e) {
          ++report_failures;
          video_failed = true;
          std::fprintf(stderr, "batch: report of %s failed: %s\n", video.string().c_str(), e.what());
        }
      }
    }
    if (!video_failed && (ran_any || record.contains("report") || !fs::exists(out.provenance))) {
      record.erase("previous_stages");
      io::write_file_atomic(out.provenance, record.dump(2) + "\n");
    }
    progress.advance();
  }
  progress.finish();
  if (o.dry_run) return;
  const std::string summary = records.write_report(all);
  if (!o.no_report && any_georef(all, opts)) {
    // The batch index: every video of the discovery (all shards), with what its _run.json says.
    std::vector<report::BatchEntry> entries;
    const fs::path index = batch_index_path(o);
    for (const auto& video : all) {
      const OutputPaths out = output_paths(video, o.naming);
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
    report::write_batch_index(index, "batch of " + std::to_string(all.size()) + " videos: " + o.input, entries);
    if (!quiet) std::fprintf(stderr, "batch: index of the reports -> %s\n", index.string().c_str());
  }
  int bad = 0;
  std::string counts, bad_counts;
  for (const auto& [status, n] : outcome) {
    counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + status;
    if (status == "ok") continue;
    bad += n;
    bad_counts += (bad_counts.empty() ? "" : ", ") + std::to_string(n) + " " + status;
  }
  if (!quiet)
    std::fprintf(stderr, "batch: shard %d/%d: %d stages run, %d skipped (outputs exist)%s%s; report: %s\n", shard.k,
                 shard.n, ran, skipped, counts.empty() ? "" : "; videos: ", counts.c_str(),
                 records.report_txt().string().c_str());
  if (bad > 0) {
    std::fprintf(stderr, "%s", summary.c_str());
    throw Error("batch: " + std::to_string(bad) + " video(s) of shard " + std::to_string(shard.k) + "/" +
                std::to_string(shard.n) + " not ok (" + bad_counts + "), see " + records.report_txt().string() +
                "; a rerun retries the failed and unfinished ones");
  }
  if (report_failures > 0)
    throw Error("batch: " + std::to_string(report_failures) + " report(s) failed (see above); rerun to write them");
}

void setup(CLI::App& app) {
  auto o = std::make_shared<BatchOptions>();
  auto* cmd = app.add_subcommand(
      "batch",
      "Run extract (and georeference when --ortho-params is given) on every video of a folder or manifest.\n"
      "A folder written by `geotrack synth` supplies its own detections, geo_transf.txt and orthophoto parameters.\n"
      "Finished outputs are skipped, so an interrupted run resumes where it stopped (all outputs are\n"
      "written atomically: a killed run leaves no partial file; with --checkpoint-every extract resumes\n"
      "in the middle of a video). --shard K/N (or a job array) splits the videos across processes or\n"
      "machines: video i (0-based, sorted) goes to shard i % N + 1. A bad video (unreadable, truncated,\n"
      "damaged frames) does not stop the batch: every outcome goes to batch_report.json and .txt, the\n"
      "exit status is non-zero when a video is not ok, and a rerun retries only the failed and\n"
      "unfinished videos (docs/cluster.md).");
  cmd->add_option(
         "input", o->input,
         "A folder (searched recursively for videos, sorted by path) or a manifest text file (one video path per "
         "line, relative to the manifest; '#' starts a comment)")
      ->required();
  cmd->add_option(
      "--shard", o->shard,
      "Process only shard K of N (1 <= K <= N), e.g. 2/4; wins over the environment; default: the job array's "
      "task (Slurm SLURM_ARRAY_TASK_ID/_MIN/_COUNT, SGE SGE_TASK_ID, AWS Batch AWS_BATCH_JOB_ARRAY_INDEX/_SIZE; "
      "with --shards: Kubernetes JOB_COMPLETION_INDEX, PBS PBS_ARRAY_INDEX or PBS_ARRAYID (0-based), LSF "
      "LSB_JOBINDEX), else 1/1 (all videos)");
  cmd->add_option(
         "--shards", o->shards,
         "Number of shards N for array indices that come without a count (Kubernetes, PBS, LSF); default 0 (from the "
         "environment)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
         "--checkpoint-every", o->checkpoint_every,
         "Passed to every extract: a checkpoint every N frames, so a killed or preempted task resumes mid-video "
         "(0 = none); default: extract's (extraction.checkpoint_every of --config, else 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag(
      "--no-retry", o->no_retry,
      "Do not retry videos whose record says failed, damaged or truncated (they stay in the report and the exit "
      "status); default off (a rerun retries them)");
  cmd->add_option(
      "--report-dir", o->report_dir,
      "Folder of batch_report.json, batch_report.txt and the per-video records (batch_status/); default: the "
      "output folder when absolute, else <input folder>/<output folder>");
  cmd->add_option(
         "--slurm-script", o->slurm.tasks,
         "Write a Slurm job-array script for N shards (same batch arguments, one log per task, resumable, --requeue) "
         "to --script-out and run nothing; default 0 (off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--partition", o->slurm.partition,
                  "With --slurm-script: #SBATCH --partition; default: the cluster's default");
  cmd->add_option("--time", o->slurm.time,
                  "With --slurm-script: #SBATCH --time per task, e.g. 12:00:00; default: the partition's limit");
  cmd->add_option("--cpus", o->slurm.cpus,
                  "With --slurm-script: #SBATCH --cpus-per-task, also extract's --registration-threads; default 0 (the "
                  "cluster's default, registration threads from the hardware)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--mem", o->slurm.mem,
                  "With --slurm-script: #SBATCH --mem per task, e.g. 8G; default: the cluster's default");
  cmd->add_option("--script-out", o->script_out,
                  "With --slurm-script: the script's path; default <report dir>/geotrack_batch.sbatch");
  cmd->add_flag("--overwrite", o->overwrite, "Rerun stages whose outputs already exist; default off (skip them)");
  cmd->add_flag(
      "--no-report", o->no_report,
      "Write no interactive reports; default off: after georeference, <stem>_report.html per video (geotrack report) "
      "and batch_report.html indexing them (in the shared output folder, else the input folder)");
  cmd->add_flag("--dry-run", o->dry_run,
                "Print the command of every stage that would run or be skipped, run nothing; default off");
  cmd->add_option(
      "-c,--config", o->config,
      "YAML configuration or preset name passed to every stage (reference key names); default: built-in defaults");
  cmd->add_option(
      "-o,--output-folder", o->naming.folder,
      "Output folder: a bare name is created next to each video, an absolute path is shared; default 'results'");
  cmd->add_option("--detections", o->detections,
                  "Replayed detections per video, a path template with {dir} (video folder), {stem}, {name}, {out} "
                  "(output folder), "
                  "e.g. '{dir}/{stem}_det.txt'; default none (then --model is required)");
  cmd->add_option("--detections-format", o->detections_format,
                  "Format of --detections: auto, mot, yolo, tracks; default auto")
      ->check(CLI::IsMember({"auto", "mot", "yolo", "tracks"}));
  cmd->add_option("--model", o->model, "YOLOv8 ONNX model for detection (instead of --detections); default none");
  cmd->add_option("--geo-transf", o->geo_transf,
                  "Reference -> orthophoto homography file per video (template as --detections); default "
                  "'{out}/{stem}_geo_transf.txt'");
  cmd->add_option(
      "--ortho-params", o->ortho_params,
      "Orthophoto parameter file; enables the georeference stage (writes '<stem>.csv'); default none (extract only)");
  cmd->add_option("--ortho-format", o->ortho_format,
                  "Format of --ortho-params passed to georeference: text, center, geotiff; default: georeference's");
  cmd->add_option("--extensions", o->discovery.extensions,
                  "Video file extensions searched in a folder (case-insensitive); default mp4 mov avi mkv");
  cmd->add_option("--folders-exclude", o->discovery.folders_exclude, "Sub-folder names not searched; default results");
  cmd->add_option("--exclude-patterns", o->discovery.exclude_patterns,
                  "Skip videos whose file name contains any of these substrings; default none");
  cmd->add_option("--extract-arg", o->extract_args,
                  "Extra argument passed to every extract (repeat the option per argument); default none")
      ->allow_extra_args(false);
  cmd->add_option("--georeference-arg", o->georeference_args,
                  "Extra argument passed to every georeference (repeatable); default none")
      ->allow_extra_args(false);
  cmd->callback([o] { run_batch(*o); });
}

GEOTRACK_REGISTER_COMMAND("batch", setup);

}  // namespace cmd_batch
}  // namespace geotrack::cli
