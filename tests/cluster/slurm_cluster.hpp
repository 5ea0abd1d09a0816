// SPDX-License-Identifier: MIT
/// @file A real one-machine Slurm cluster for the tests (tests/cluster/slurm-cluster.sh): started
/// in a temporary folder by the constructor, shut down by the destructor (also when a check fails
/// and unwinds), and by the script's watchdog when the test process dies any other way.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "../cli/cli_support.hpp"
#include "test_support.hpp"

namespace geotrack::test {

class SlurmCluster {
 public:
  /// Why a cluster cannot run here ('' when it can): root and Slurm's and munge's programs.
  [[nodiscard]] static std::string unavailable() {
    if (::geteuid() != 0) return "the Slurm test cluster needs root (slurmd runs jobs as any user)";
    for (const char* exe : {"/usr/sbin/slurmctld", "/usr/sbin/slurmd", "/usr/sbin/munged", "/usr/bin/sbatch"})
      if (!std::filesystem::exists(exe))
        return std::string(exe) + " not found: install slurm-wlm and munge (scripts/install-deps)";
    return "";
  }

  /// Starts the cluster (seconds). @throws std::runtime_error with the script's output on failure.
  SlurmCluster() {
    const auto script = source_dir() / "tests/cluster/slurm-cluster.sh";
    const std::string cmd = "'" + script.string() + "' start '" + dir_.path().string() + "' " +
                            std::to_string(::getpid()) + " > '" + (dir_ / "start.log").string() + "' 2>&1";
    if (std::system(cmd.c_str()) != 0)
      throw std::runtime_error("Slurm test cluster did not start:\n" + slurp(dir_ / "start.log"));
    conf_ = dir_ / "slurm.conf";
  }
  SlurmCluster(const SlurmCluster&) = delete;
  SlurmCluster& operator=(const SlurmCluster&) = delete;
  ~SlurmCluster() {
    const auto script = source_dir() / "tests/cluster/slurm-cluster.sh";
    const std::string cmd = "'" + script.string() + "' stop '" + dir_.path().string() + "' > /dev/null 2>&1";
    (void)std::system(cmd.c_str());
  }

  /// `SLURM_CONF=...` for a command line.
  [[nodiscard]] std::string env() const { return "SLURM_CONF='" + conf_.string() + "'"; }
  /// Runs a shell command against the cluster; its stdout (trailing newline removed) and exit code.
  std::pair<int, std::string> run(const std::string& cmd) const {
    const auto out = dir_ / "cmd.out";
    const int rc = std::system((env() + " " + cmd + " > '" + out.string() + "' 2>&1").c_str());
    std::string s = slurp(out);
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return {WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc), s};
  }
  [[nodiscard]] const std::filesystem::path& dir() const noexcept { return dir_.path(); }
  /// The controller's and node daemon's logs (for failure messages).
  [[nodiscard]] std::string logs() const {
    return "slurmctld.log:\n" + slurp(dir_ / "log/slurmctld.log") + "\nslurmd.log:\n" + slurp(dir_ / "log/slurmd.log");
  }

 private:
  TempDir dir_;
  std::filesystem::path conf_;
};

}  // namespace geotrack::test
