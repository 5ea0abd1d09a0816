// SPDX-License-Identifier: MIT
/// @file Running an external program of the pipeline (SUMO's netconvert and sumo) with an argument
/// vector, never a shell: its output goes to a log file, the caller gets its exit status.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"

extern char** environ;

namespace geotrack::app {

/// How a program ended.
struct ToolRun {
  int exit_code = -1;  ///< its exit status; 128 + N when signal N ended it
  std::filesystem::path log;
};

/// Runs `argv[0]` (searched on PATH) with `argv`, in `cwd` ('' = this process's), with stdout and
/// stderr appended to `log`, `env` added to this process's environment (NAME=VALUE entries), and
/// waits for it.
/// @throws Error naming the program when it cannot be started (not installed), or the log when it
/// cannot be opened.
[[nodiscard]] inline ToolRun run_tool(const std::vector<std::string>& argv, const std::filesystem::path& log,
                                      const std::filesystem::path& cwd = {}, const std::vector<std::string>& env = {}) {
  if (argv.empty()) throw make_error({"", 0, "argv"}, "no program given");
  ToolRun r;
  r.log = log;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw make_error({log.string()}, std::string("cannot open the log: ") + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&fa, fd, STDERR_FILENO);
  if (!cwd.empty()) posix_spawn_file_actions_addchdir_np(&fa, cwd.c_str());
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) envs.emplace_back(*e);
  for (const auto& e : env) {
    const std::string name = e.substr(0, e.find('=') + 1);
    std::erase_if(envs, [&](const std::string& x) { return x.starts_with(name); });
    envs.push_back(e);
  }
  std::vector<char*> envp;
  for (auto& e : envs) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  ::close(fd);
  if (rc != 0) throw make_error({argv[0]}, std::string("cannot start the program: ") + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw make_error({argv[0]}, std::string("waitpid: ") + std::strerror(errno));
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

/// The last `lines` lines of a text file ('' when it cannot be read): a failed tool's reason.
[[nodiscard]] inline std::string tail_of(const std::filesystem::path& path, std::size_t lines = 5) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const Error&) {
    return {};
  }
  std::size_t pos = text.size();
  while (pos > 0 && (text[pos - 1] == '\n' || text[pos - 1] == '\r')) --pos;
  std::size_t start = pos;
  for (std::size_t n = 0; start > 0 && n < lines;) {
    --start;
    if (text[start] == '\n') ++n;
  }
  if (start > 0) ++start;
  return text.substr(start, pos - start);
}

}  // namespace geotrack::app
