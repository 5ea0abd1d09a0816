// SPDX-License-Identifier: MIT
/// @file `geotrack batch`: parses its options, and the arguments it passes to every extract and
/// georeference (--extract-arg, --georeference-arg, read with those commands' own option
/// declarations), into app::BatchConfig and calls app::run_batch (include/geotrack/app/batch.hpp);
/// or writes a Slurm job-array script that reruns the same arguments per shard (job_arrays.hpp).
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "extract_options.hpp"
#include "georeference.hpp"
#include "geotrack/app/batch.hpp"
#include "geotrack/core/error.hpp"
#include "job_arrays.hpp"
#include "program_args.hpp"

namespace fs = std::filesystem;

namespace geotrack::cli {
namespace cmd_batch {  // not anonymous: the program is a unity build (CMakeLists.txt)

/// The options as given; `to_config` makes the typed configuration of them.
struct BatchOptions {
  std::string input, shard, config, output_folder = "results";
  std::string detections, model, ortho_params, ortho_format;
  DetectionFormat detections_format = DetectionFormat::automatic;
  std::string geo_transf = app::BatchConfig::default_geo_transf();
  std::string report_dir;
  VideoDiscovery discovery;
  std::vector<std::string> extract_args, georeference_args;
  int shards = 0;                      ///< --shards N: the count for array indices without one
  std::int64_t checkpoint_every = -1;  ///< --checkpoint-every for every extract (-1 = not given)
  bool overwrite = false, dry_run = false, no_report = false, no_retry = false;
  SlurmScript slurm{.tasks = 0};  ///< --slurm-script N (0 = off) and its #SBATCH values
  std::string script_out;         ///< where the script goes ('' = <report dir>/geotrack_batch.sbatch)
};

/// Parses the arguments of every `stage` (--extract-arg or --georeference-arg) with that
/// command's option declarations (`add` registers them on a parser). @throws Error naming the option.
template <class Add>
void parse_stage_args(const std::string& stage, const std::vector<std::string>& args, Add add) {
  CLI::App parser{"geotrack " + stage};
  add(&parser);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    parser.parse(reversed);
  } catch (const CLI::ParseError& e) {
    std::string given;
    for (const auto& a : args) given += (given.empty() ? "" : " ") + shell_quote(a);
    throw make_error({"", 0, "--" + stage + "-arg"}, e.what(), given);
  }
}

/// The typed batch: the configuration loaded once (a bad file or override stops the batch before
/// any video), extract's arguments applied to it, georeference's parsed into its options.
app::BatchConfig to_config(const BatchOptions& o) {
  app::BatchConfig c;
  c.input = o.input;
  c.discovery = o.discovery;
  ExtractArgs ex;
  parse_stage_args("extract", o.extract_args, [&](CLI::App* p) { add_extract_options(p, ex); });
  c.config_source = ex.config.empty() ? o.config : ex.config;
  c.pipeline = app::load_pipeline_config(c.config_source);
  c.pipeline.output.folder = o.output_folder;
  if (!o.model.empty()) c.pipeline.extraction.model = o.model;
  if (o.checkpoint_every >= 0) c.pipeline.extraction.checkpoint_every = o.checkpoint_every;
  ex.overrides.apply(c.pipeline);  // after the batch's own: an --extract-arg wins
  c.detection = ex.det;
  if (c.detection.detections.empty()) c.detection.detections = o.detections, c.detection.format = o.detections_format;
  c.run = ex.run;
  std::string georeference_config;
  parse_stage_args("georeference", o.georeference_args,
                   [&](CLI::App* p) { add_georeference_stage_options(p, c.georeference, georeference_config); });
  if (!georeference_config.empty())
    throw make_error({"", 0, "--georeference-arg"}, "every stage reads batch's configuration: give it with -c/--config",
                     "--config " + georeference_config);
  c.geo_transf = c.georeference.geo_transf.empty() ? o.geo_transf : c.georeference.geo_transf.string();
  c.ortho_params = c.georeference.ortho_params.empty() ? fs::path(o.ortho_params) : c.georeference.ortho_params;
  c.ortho_format = c.georeference.ortho_format;
  if (!c.ortho_format && !o.ortho_format.empty()) c.ortho_format = parse_ortho_format(o.ortho_format);
  if (!o.shard.empty()) c.shard = app::parse_shard(o.shard, "--shard");
  c.shards = o.shards;
  c.overwrite = o.overwrite, c.dry_run = o.dry_run, c.no_report = o.no_report, c.no_retry = o.no_retry;
  c.report_dir = o.report_dir;
  return c;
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

/// A test hook: the process SIGKILLs itself after this many completed stages (a deterministic
/// stand-in for a node being killed midway through a job).
int kill_after_stages() {
  const char* v = std::getenv("GEOTRACK_BATCH_KILL_AFTER_STAGES");
  return v ? std::atoi(v) : -1;
}

void run(const BatchOptions& o) {
  const app::BatchConfig c = to_config(o);
  if (!fs::exists(c.input)) throw make_error({o.input}, "no such folder or manifest");
  if (o.slurm.tasks > 0) {
    write_slurm_script(o, app::batch_report_dir(c));
    return;
  }
  app::BatchObserver observer;
  if (const int kill_after = kill_after_stages(); kill_after > 0)
    observer.on_stage_done = [kill_after, n = 0](const app::VideoPlan&, app::BatchStage, double) mutable {
      if (++n == kill_after) std::raise(SIGKILL);
    };
  const app::BatchResult r = app::run_batch(c, observer);
  if (c.dry_run) {
    for (const std::string& line : r.plan) std::printf("%s\n", line.c_str());
    return;
  }
  const bool quiet = global_options().quiet;
  if (!quiet && !r.index_html.empty())
    std::fprintf(stderr, "batch: index of the reports -> %s\n", r.index_html.string().c_str());
  std::string counts, bad_counts;
  for (const auto& [state, n] : r.outcome) {
    const std::string item = std::to_string(n) + " " + std::string(app::to_string(state));
    counts += (counts.empty() ? "" : ", ") + item;
    if (state != app::VideoState::ok) bad_counts += (bad_counts.empty() ? "" : ", ") + item;
  }
  if (!quiet)
    std::fprintf(stderr, "batch: shard %d/%d: %d stages run, %d skipped (outputs exist)%s%s; report: %s\n", r.shard.k,
                 r.shard.n, r.stages_run, r.stages_skipped, counts.empty() ? "" : "; videos: ", counts.c_str(),
                 r.report_txt.string().c_str());
  if (r.not_ok() > 0) {
    std::fprintf(stderr, "%s", r.summary.c_str());
    throw Error("batch: " + std::to_string(r.not_ok()) + " video(s) of shard " + std::to_string(r.shard.k) + "/" +
                std::to_string(r.shard.n) + " not ok (" + bad_counts + "), see " + r.report_txt.string() +
                "; a rerun retries the failed and unfinished ones");
  }
  if (r.report_failures > 0)
    throw Error("batch: " + std::to_string(r.report_failures) + " report(s) failed (see above); rerun to write them");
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
      "-o,--output-folder", o->output_folder,
      "Output folder: a bare name is created next to each video, an absolute path is shared; default 'results'");
  cmd->add_option("--detections", o->detections,
                  "Replayed detections per video, a path template with {dir} (video folder), {stem}, {name}, {out} "
                  "(output folder), "
                  "e.g. '{dir}/{stem}_det.txt'; default none (then --model is required)");
  add_enum_option(cmd, "--detections-format", o->detections_format, kDetectionFormatNames,
                  "Format of --detections: auto, mot, yolo, tracks; default auto");
  cmd->add_option("--model", o->model, "YOLOv8 ONNX model for detection (instead of --detections); default none");
  cmd->add_option("--geo-transf", o->geo_transf,
                  "Reference -> orthophoto homography file per video (template as --detections); default "
                  "'{out}/{stem}_geo_transf.txt'");
  cmd->add_option(
      "--ortho-params", o->ortho_params,
      "Orthophoto parameter file; enables the georeference stage (writes '<stem>.csv'); default none (extract only)");
  cmd->add_option("--ortho-format", o->ortho_format,
                  "Format of --ortho-params: text, center, geotiff; default: georeference's")
      ->check(CLI::IsMember({"text", "center", "geotiff"}));
  cmd->add_option("--extensions", o->discovery.extensions,
                  "Video file extensions searched in a folder (case-insensitive); default mp4 mov avi mkv");
  cmd->add_option("--folders-exclude", o->discovery.folders_exclude, "Sub-folder names not searched; default results");
  cmd->add_option("--exclude-patterns", o->discovery.exclude_patterns,
                  "Skip videos whose file name contains any of these substrings; default none");
  cmd->add_option(
         "--extract-arg", o->extract_args,
         "An argument of every extract, e.g. --extract-arg=--fast (repeat the option per argument; read with extract's "
         "options before the first video); default none")
      ->allow_extra_args(false);
  cmd->add_option("--georeference-arg", o->georeference_args,
                  "An argument of every georeference, e.g. --georeference-arg=--uncertainty (repeatable; read with "
                  "georeference's options); default none")
      ->allow_extra_args(false);
  cmd->callback([o] { run(*o); });
}

GEOTRACK_REGISTER_COMMAND("batch", setup);

}  // namespace cmd_batch
}  // namespace geotrack::cli
