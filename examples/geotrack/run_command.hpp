// SPDX-License-Identifier: MIT
/// @file Runs another geotrack subcommand in-process (what `batch` does for every stage of every
/// video), by building a fresh CLI app from the command registry and parsing the arguments.
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/core/error.hpp"

namespace geotrack::cli {

/// Runs `geotrack <args...>` in this process. @throws Error when the arguments do not parse or
/// the command fails (the message names the command).
inline void run_in_process(std::vector<std::string> args) {
  CLI::App app{"geotrack"};
  app.require_subcommand(1);
  app.fallthrough();
  auto entries = command_registry();
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& e : entries) e.setup(app);
  const std::string name = args.empty() ? std::string() : args.front();
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    throw Error("geotrack " + name + ": " + e.what());
  }
}

/// Quotes an argument for display (dry runs, logs).
[[nodiscard]] inline std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_of(" \t'\"\\$`") == std::string::npos) return s;
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace geotrack::cli
