// SPDX-License-Identifier: MIT
/// @file Job arrays for `geotrack batch`: which shard this process is (an explicit --shard, else the
/// array index of Slurm, SGE, PBS Pro/Torque, Kubernetes indexed Jobs, AWS Batch or LSF), and the
/// Slurm job-array script that `--slurm-script N` writes (docs/cluster.md).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/version.hpp"
#include "run_command.hpp"

namespace geotrack::cli {

struct Shard {
  int k = 1, n = 1;    ///< this is shard k of n (1-based)
  std::string source;  ///< where it came from ("--shard", "SLURM_ARRAY_TASK_ID", ...; "" = default 1/1)
};

/// Parses "K/N". @throws Error naming the value.
[[nodiscard]] inline Shard parse_shard(const std::string& s, const std::string& where) {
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
  r.source = where;
  return r;
}

namespace detail {
/// An environment variable as an integer; false when unset, empty or not a number ("undefined").
inline bool env_int(const char* name, long long& out) {
  const char* v = std::getenv(name);
  if (!v || !*v) return false;
  char* end = nullptr;
  const long long x = std::strtoll(v, &end, 10);
  if (*end != '\0') return false;
  out = x;
  return true;
}
}  // namespace detail

/// The shard of this process: `--shard K/N` when given; else the first array convention found in
/// the environment: Slurm (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT),
/// SGE (SGE_TASK_ID, SGE_TASK_FIRST/LAST/STEPSIZE), AWS Batch (AWS_BATCH_JOB_ARRAY_INDEX of
/// AWS_BATCH_JOB_ARRAY_SIZE), and, with the count from `shards` (--shards N): Kubernetes indexed
/// Jobs (JOB_COMPLETION_INDEX, 0-based), PBS Pro (PBS_ARRAY_INDEX) and Torque (PBS_ARRAYID),
/// 0-based (submit -J 0-(N-1) / -t 0-(N-1)), LSF (LSB_JOBINDEX, 1-based); else 1/1 (all videos).
/// @throws Error for an index outside 1..N, or an index without a count.
[[nodiscard]] inline Shard resolve_shard(const std::string& opt, int shards = 0) {
  if (!opt.empty()) return parse_shard(opt, "--shard");
  long long id = 0, a = 0, b = 0;
  const auto make = [](long long k1, long long n, const std::string& where) {
    return parse_shard(std::to_string(k1) + "/" + std::to_string(n), where);
  };
  if (detail::env_int("SLURM_ARRAY_TASK_ID", id) && detail::env_int("SLURM_ARRAY_TASK_COUNT", b)) {
    if (!detail::env_int("SLURM_ARRAY_TASK_MIN", a)) a = 0;
    return make(id - a + 1, shards > 0 ? shards : b, "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT");
  }
  if (detail::env_int("SGE_TASK_ID", id)) {
    long long step = 1;
    if (!detail::env_int("SGE_TASK_FIRST", a)) a = 1;
    (void)detail::env_int("SGE_TASK_STEPSIZE", step);
    if (step < 1) step = 1;
    long long n = shards;
    if (n <= 0 && detail::env_int("SGE_TASK_LAST", b)) n = (b - a) / step + 1;
    if (n <= 0) throw make_error({"", 0, "SGE_TASK_ID"}, "an SGE array task without SGE_TASK_LAST: give --shards N");
    return make((id - a) / step + 1, n, "SGE_TASK_ID");
  }
  if (detail::env_int("AWS_BATCH_JOB_ARRAY_INDEX", id)) {
    long long n = shards;
    if (n <= 0 && detail::env_int("AWS_BATCH_JOB_ARRAY_SIZE", b)) n = b;
    if (n <= 0) throw make_error({"", 0, "AWS_BATCH_JOB_ARRAY_INDEX"}, "no AWS_BATCH_JOB_ARRAY_SIZE: give --shards N");
    return make(id + 1, n, "AWS_BATCH_JOB_ARRAY_INDEX");
  }
  struct Zero {
    const char* var;
    long long base;
  };
  for (const Zero z :
       {Zero{"JOB_COMPLETION_INDEX", 0}, Zero{"PBS_ARRAY_INDEX", 0}, Zero{"PBS_ARRAYID", 0}, Zero{"LSB_JOBINDEX", 1}}) {
    if (!detail::env_int(z.var, id)) continue;
    if (z.base == 1 && id == 0) continue;  // LSF sets 0 outside job arrays
    if (shards <= 0)
      throw make_error({"", 0, z.var}, "the array index is set but not the number of tasks: give --shards N",
                       std::to_string(id));
    return make(id - z.base + 1, shards, z.var);
  }
  if (shards > 1)
    throw make_error({"", 0, "--shards"}, "no array index in the environment: give --shard K/N",
                     std::to_string(shards));
  return {};
}

/// What the Slurm job-array script of `--slurm-script N` needs.
struct SlurmScript {
  int tasks = 1;                     ///< N array tasks = N shards
  std::string partition, time, mem;  ///< #SBATCH values ('' = the cluster's default)
  int cpus = 0;                      ///< CPUs per task (0 = the cluster's default); also the registration threads
  std::string job_name = "geotrack-batch";
  std::filesystem::path log_dir;        ///< per-task logs
  std::filesystem::path workdir;        ///< the folder relative paths are relative to
  std::filesystem::path exe;            ///< this geotrack program
  std::vector<std::string> batch_args;  ///< `geotrack ...` arguments without the script's own options
};

/// The script: one array task per shard, the same batch arguments, `--shard $((ID+1))/N` (so a
/// resubmitted single task still knows N), per-task logs appended across requeues, --requeue so a
/// preempted task is rerun, and a rerun resumes (finished videos skipped, checkpoints resumed).
[[nodiscard]] inline std::string slurm_script(const SlurmScript& s) {
  std::string out = "#!/bin/bash\n";
  out += "# Generated by geotrack " GEOTRACK_VERSION_STRING " (`geotrack batch --slurm-script " +
         std::to_string(s.tasks) +
         "`): one array task per shard.\n"
         "# Submit: sbatch THIS_FILE. Every task is resumable: finished videos are skipped and interrupted\n"
         "# extractions resume from their checkpoints, so a requeued, cancelled or failed task is simply\n"
         "# submitted again: sbatch --array=K THIS_FILE (K = 0-based task id). docs/cluster.md explains the report.\n";
  out += "#SBATCH --job-name=" + s.job_name + "\n";
  out += "#SBATCH --array=0-" + std::to_string(s.tasks - 1) + "\n";
  out += "#SBATCH --output=" + (s.log_dir / "%x_task-%a.log").string() + "\n";
  out += "#SBATCH --open-mode=append\n";
  out += "#SBATCH --requeue\n";
  if (!s.partition.empty()) out += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.time.empty()) out += "#SBATCH --time=" + s.time + "\n";
  if (s.cpus > 0) out += "#SBATCH --cpus-per-task=" + std::to_string(s.cpus) + "\n";
  if (!s.mem.empty()) out += "#SBATCH --mem=" + s.mem + "\n";
  out += "set -euo pipefail\n";
  out += "cd " + shell_quote(s.workdir.string()) + "\n";
  out += "echo \"geotrack batch: task ${SLURM_ARRAY_TASK_ID} of " + std::to_string(s.tasks) +
         " (job ${SLURM_ARRAY_JOB_ID:-?}) on $(hostname) at $(date -Is)\"\n";
  out += "exec " + shell_quote(s.exe.string());
  for (const auto& a : s.batch_args) out += " " + shell_quote(a);
  out += " --shard \"$((SLURM_ARRAY_TASK_ID + 1))/" + std::to_string(s.tasks) + "\"";
  if (s.cpus > 0) out += " --extract-arg=--registration-threads=" + std::to_string(s.cpus);
  out += "\n";
  return out;
}

/// `argv` without the options of the script itself (and of one shard): the batch arguments every
/// task repeats. Handles "--opt value" and "--opt=value".
[[nodiscard]] inline std::vector<std::string> strip_options(const std::vector<std::string>& argv,
                                                            const std::vector<std::string>& with_value,
                                                            const std::vector<std::string>& flags) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    bool drop = false;
    for (const auto& o : with_value) {
      if (a == o) {
        drop = true, ++i;
        break;
      }
      if (a.rfind(o + "=", 0) == 0) {
        drop = true;
        break;
      }
    }
    for (const auto& f : flags) drop = drop || a == f;
    if (!drop) out.push_back(a);
  }
  return out;
}

}  // namespace geotrack::cli
