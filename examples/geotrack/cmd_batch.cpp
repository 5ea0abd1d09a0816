// SPDX-License-Identifier: MIT
/// @file `geotrack batch`: runs extract (and georeference, when its inputs are given) for every
/// video of a folder or manifest, skipping finished outputs, split into shards for job arrays.
#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <chrono>

#include <opencv2/videoio.hpp>

#include "command.hpp"
#include "config_files.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/io/text.hpp"
#include "geotrack/version.hpp"
#include "outputs.hpp"
#include "pipeline_config.hpp"
#include "progress.hpp"
#include "report/write.hpp"
#include "run_command.hpp"

namespace fs = std::filesystem;

namespace geotrack::cli {
namespace cmd_batch {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Shard {
  int k = 1, n = 1;  ///< this is shard k of n (1-based)
};

/// Parses "K/N". @throws Error naming the value.
Shard parse_shard(const std::string& s, const std::string& where) {
  const auto slash = s.find('/');
  Shard r;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    r.k = std::stoi(s.substr(0, slash), &a);
    r.n = std::stoi(s.substr(slash + 1), &b);
    if (a != slash || b != s.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw make_error({"", 0, where}, "expected K/N with 1 <= K <= N", s);
  }
  if (r.n < 1 || r.k < 1 || r.k > r.n) throw make_error({"", 0, where}, "expected K/N with 1 <= K <= N", s);
  return r;
}

/// The shard from --shard, else from a Slurm job array (SLURM_ARRAY_TASK_ID, _COUNT, _MIN), else 1/1.
Shard resolve_shard(const std::string& opt) {
  if (!opt.empty()) return parse_shard(opt, "--shard");
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (id && count) {
    const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
    const long k = std::strtol(id, nullptr, 10) - (min ? std::strtol(min, nullptr, 10) : 0) + 1;
    return parse_shard(std::to_string(k) + "/" + count, "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT");
  }
  return {};
}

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
  const std::pair<std::string, std::string> keys[] = {
      {"{dir}", video.parent_path().string()}, {"{stem}", video.stem().string()},
      {"{name}", video.filename().string()}, {"{out}", out.dir.string()}};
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
};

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
  const bool seg_given = std::find(o.georeference_args.begin(), o.georeference_args.end(), "--segmentation") != o.georeference_args.end();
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
nlohmann::json run_record(const BatchOptions& o, const fs::path& video, const std::string& detections, const std::string& geo_transf) {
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
  return std::any_of(videos.begin(), videos.end(), [&](const fs::path& v) { return !with_folder_defaults(opts, v).ortho_params.empty(); });
}

void run_batch(const BatchOptions& opts) {
  const BatchOptions& o = opts;
  const fs::path input(o.input);
  if (!fs::exists(input)) throw make_error({o.input}, "no such folder or manifest");
  const Shard shard = resolve_shard(o.shard);
  const auto all = discover(input, o.discovery);
  std::vector<fs::path> mine;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(shard.n)) == shard.k - 1) mine.push_back(all[i]);
  const bool quiet = global_options().quiet;
  if (!quiet)
    std::fprintf(stderr, "batch: %zu videos found, shard %d/%d has %zu\n", all.size(), shard.k, shard.n, mine.size());
  int stages_done = 0, failures = 0, skipped = 0, ran = 0;
  const int kill_after = kill_after_stages();
  Progress progress("batch", static_cast<long long>(mine.size()), "videos");
  for (const auto& video : mine) {
    const BatchOptions o = with_folder_defaults(opts, video);
    const bool georef = !o.ortho_params.empty();
    const OutputPaths out = output_paths(video, o.naming);
    // Stage 1: extract.
    std::vector<std::string> ex{"extract", video.string(), "--output-folder", o.naming.folder, "--summary-json", out.extract_summary.string()};
    if (!o.config.empty()) ex.insert(ex.end(), {"--config", o.config});
    if (!o.detections.empty()) ex.insert(ex.end(), {"--detections", expand(o.detections, video, out), "--detections-format", o.detections_format});
    if (!o.model.empty()) ex.insert(ex.end(), {"--model", o.model});
    ex.insert(ex.end(), o.extract_args.begin(), o.extract_args.end());
    const bool extract_done = fs::exists(out.tracks);  // written last by extract
    // Stage 2: georeference (needs the orthophoto parameters and the reference -> ortho homography).
    std::vector<std::string> geo;
    const std::string geo_transf = expand(o.geo_transf, video, out);
    if (georef) {
      cv::VideoCapture cap(video.string());
      const double fps = cap.get(cv::CAP_PROP_FPS);
      const int w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
      char fps_s[64];
      std::snprintf(fps_s, sizeof fps_s, "%.17g", fps);
      geo = {"georeference", out.tracks.string(), "--vid-transf", out.vid_transf.string(), "--geo-transf", geo_transf,
             "--ortho-params", o.ortho_params, "--fps", fps_s, "--frame-size", std::to_string(w) + "x" + std::to_string(h),
             "--out", out.csv.string()};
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
    std::vector<Stage> stages{{"extract", &ex, extract_done && !o.overwrite, {out.tracks, out.vid_transf}}};
    if (georef) stages.push_back({"georeference", &geo, geo_done && !o.overwrite, {out.csv}});
    // Stage 3: the interactive report (needs the dataset CSV).
    const bool want_report = georef && !o.no_report;
    std::vector<std::string> rep_args{"report", out.dir.string(), "--csv", out.csv.string(), "-o", out.report.string()};
    nlohmann::json record;
    if (!o.dry_run) {
      const std::string det = o.detections.empty() ? std::string() : expand(o.detections, video, out);
      record = run_record(o, video, det, geo_transf);
      std::error_code ec;
      if (fs::exists(out.provenance, ec)) {  // keep the timings of stages this run skips
        try {
          const auto old = nlohmann::json::parse(io::read_file(out.provenance));
          if (old.contains("stages")) record["previous_stages"] = old["stages"];
        } catch (const std::exception&) {
        }
      }
    }
    bool ran_any = false, video_failed = false;
    for (auto& s : stages) {
      if (o.dry_run) {
        std::printf("%s\n", (std::string(s.done ? "skip (done): " : "run: ") + command_line(*s.args)).c_str());
        continue;
      }
      if (s.done) {
        ++skipped;
        nlohmann::json st = {{"name", s.name}, {"command", command_line(*s.args)}, {"skipped", true}};
        if (record.contains("previous_stages"))
          for (const auto& p : record["previous_stages"])
            if (p.value("name", "") == s.name && p.contains("wall_s")) st = p, st["skipped"] = true;
        record["stages"].push_back(st);
        if (global_options().verbose) std::fprintf(stderr, "batch: skip %s of %s (outputs exist)\n", s.name, video.string().c_str());
        continue;
      }
      for (const auto& p : s.outputs) remove_stale_temporaries(p);
      const auto t0 = std::chrono::steady_clock::now();
      try {
        if (global_options().verbose) std::fprintf(stderr, "batch: %s %s\n", s.name, video.string().c_str());
        run_in_process(*s.args);
        ++ran;
        ran_any = true;
      } catch (const std::exception& e) {
        ++failures;
        video_failed = true;
        std::fprintf(stderr, "batch: %s of %s failed: %s\n", s.name, video.string().c_str(), e.what());
        break;  // later stages of this video need this one
      }
      record["stages"].push_back({{"name", s.name}, {"command", command_line(*s.args)},
                                  {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}});
      if (++stages_done == kill_after) std::raise(SIGKILL);
    }
    if (want_report) {
      const bool report_done = fs::exists(out.report) && !o.overwrite && !ran_any;
      if (o.dry_run) {
        std::printf("%s\n", (std::string(report_done ? "skip (done): " : "run: ") + command_line(rep_args)).c_str());
      } else if (report_done) {
        ++skipped;
      } else if (!video_failed) {
        record.erase("previous_stages");
        io::write_file_atomic(out.provenance, record.dump(2) + "\n");  // the report shows it
        const auto t0 = std::chrono::steady_clock::now();
        try {
          if (global_options().verbose) std::fprintf(stderr, "batch: report %s\n", video.string().c_str());
          report::RunFiles files;
          files.csv = out.csv;
          const auto summary = report::write_report(report::discover_run_files(out.dir, files), {}, out.report);
          record["stages"].push_back({{"name", "report"}, {"command", command_line(rep_args)},
                                      {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}});
          record["report"] = report::to_json(summary);
          record["report_file"] = out.report.filename().string();
          ++ran;
        } catch (const std::exception& e) {
          ++failures;
          video_failed = true;
          std::fprintf(stderr, "batch: report of %s failed: %s\n", video.string().c_str(), e.what());
        }
      }
    }
    if (!o.dry_run && !video_failed && (ran_any || record.contains("report") || !fs::exists(out.provenance))) {
      record.erase("previous_stages");
      io::write_file_atomic(out.provenance, record.dump(2) + "\n");
    }
    progress.advance();
  }
  progress.finish();
  if (!o.dry_run && !o.no_report && any_georef(all, opts)) {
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
  if (!quiet && !o.dry_run)
    std::fprintf(stderr, "batch: shard %d/%d: %d stages run, %d skipped (outputs exist), %d failed\n", shard.k, shard.n, ran,
                 skipped, failures);
  if (failures > 0) throw Error("batch: " + std::to_string(failures) + " stage(s) failed (see above); rerun to resume");
}

void setup(CLI::App& app) {
  auto o = std::make_shared<BatchOptions>();
  auto* cmd = app.add_subcommand(
      "batch",
      "Run extract (and georeference when --ortho-params is given) on every video of a folder or manifest.\n"
      "A folder written by `geotrack synth` supplies its own detections, geo_transf.txt and orthophoto parameters.\n"
      "Finished outputs are skipped, so an interrupted run resumes where it stopped (all outputs are\n"
      "written atomically: a killed run leaves no partial file). --shard K/N (or a Slurm job array)\n"
      "splits the videos across processes or machines: video i (0-based, sorted) goes to shard i % N + 1.");
  cmd->add_option("input", o->input,
                  "A folder (searched recursively for videos, sorted by path) or a manifest text file (one video path per "
                  "line, relative to the manifest; '#' starts a comment)")
      ->required();
  cmd->add_option("--shard", o->shard,
                  "Process only shard K of N (1 <= K <= N), e.g. 2/4; default: SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1 "
                  "of SLURM_ARRAY_TASK_COUNT when set, else 1/1 (all videos)");
  cmd->add_flag("--overwrite", o->overwrite, "Rerun stages whose outputs already exist; default off (skip them)");
  cmd->add_flag("--no-report", o->no_report,
                "Write no interactive reports; default off: after georeference, <stem>_report.html per video (geotrack report) "
                "and batch_report.html indexing them (in the shared output folder, else the input folder)");
  cmd->add_flag("--dry-run", o->dry_run, "Print the command of every stage that would run or be skipped, run nothing; default off");
  cmd->add_option("-c,--config", o->config, "YAML configuration passed to every stage (reference key names); default: built-in defaults");
  cmd->add_option("-o,--output-folder", o->naming.folder,
                  "Output folder: a bare name is created next to each video, an absolute path is shared; default 'results'");
  cmd->add_option("--detections", o->detections,
                  "Replayed detections per video, a path template with {dir} (video folder), {stem}, {name}, {out} (output folder), "
                  "e.g. '{dir}/{stem}_det.txt'; default none (then --model is required)");
  cmd->add_option("--detections-format", o->detections_format, "Format of --detections: auto, mot, yolo, tracks; default auto")
      ->check(CLI::IsMember({"auto", "mot", "yolo", "tracks"}));
  cmd->add_option("--model", o->model, "YOLOv8 ONNX model for detection (instead of --detections); default none");
  cmd->add_option("--geo-transf", o->geo_transf,
                  "Reference -> orthophoto homography file per video (template as --detections); default '{out}/{stem}_geo_transf.txt'");
  cmd->add_option("--ortho-params", o->ortho_params,
                  "Orthophoto parameter file; enables the georeference stage (writes '<stem>.csv'); default none (extract only)");
  cmd->add_option("--ortho-format", o->ortho_format, "Format of --ortho-params passed to georeference: text, center, geotiff; default: georeference's");
  cmd->add_option("--extensions", o->discovery.extensions, "Video file extensions searched in a folder (case-insensitive); default mp4 mov avi mkv");
  cmd->add_option("--folders-exclude", o->discovery.folders_exclude, "Sub-folder names not searched; default results");
  cmd->add_option("--exclude-patterns", o->discovery.exclude_patterns, "Skip videos whose file name contains any of these substrings; default none");
  cmd->add_option("--extract-arg", o->extract_args, "Extra argument passed to every extract (repeat the option per argument); default none")
      ->allow_extra_args(false);
  cmd->add_option("--georeference-arg", o->georeference_args, "Extra argument passed to every georeference (repeatable); default none")
      ->allow_extra_args(false);
  cmd->callback([o] { run_batch(*o); });
}

GEOTRACK_REGISTER_COMMAND("batch", setup);

}  // namespace cmd_batch
}  // namespace geotrack::cli
