// SPDX-License-Identifier: MIT
/// @file Which part of a batch this process runs: an explicit shard K/N, else the array index of
/// a job-array scheduler (Slurm, SGE, PBS Pro/Torque, Kubernetes indexed Jobs, AWS Batch, LSF)
/// read from the environment (docs/cluster.md).
#pragma once

#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

#include "geotrack/core/error.hpp"

namespace geotrack::app {

/// This process's part of a batch: video i (0-based, in discovery order) belongs to shard i % n + 1.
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

/// The shard of this process: `given` (the program's `--shard K/N`) when set; else the first array convention found in
/// the environment: Slurm (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of SLURM_ARRAY_TASK_COUNT),
/// SGE (SGE_TASK_ID, SGE_TASK_FIRST/LAST/STEPSIZE), AWS Batch (AWS_BATCH_JOB_ARRAY_INDEX of
/// AWS_BATCH_JOB_ARRAY_SIZE), and, with the count from `shards` (--shards N): Kubernetes indexed
/// Jobs (JOB_COMPLETION_INDEX, 0-based), PBS Pro (PBS_ARRAY_INDEX) and Torque (PBS_ARRAYID),
/// 0-based (submit -J 0-(N-1) / -t 0-(N-1)), LSF (LSB_JOBINDEX, 1-based); else 1/1 (all videos).
/// @throws Error for an index outside 1..N, or an index without a count.
[[nodiscard]] inline Shard resolve_shard(const std::optional<Shard>& given = std::nullopt, int shards = 0) {
  if (given) return *given;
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

}  // namespace geotrack::app
