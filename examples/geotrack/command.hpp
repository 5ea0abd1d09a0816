// SPDX-License-Identifier: MIT
/// @file Subcommand registry of the geotrack program: each cmd_<name>.cpp registers a setup
/// function that adds its CLI11 subcommand; main.cpp builds the app from the registry.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace geotrack::cli {

/// Adds one subcommand (with its options and callback) to the program.
using SetupFn = void (*)(CLI::App& app);

struct CommandEntry {
  std::string name;
  SetupFn setup;
};

inline std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> entries;
  return entries;
}

struct RegisterCommand {
  RegisterCommand(const char* name, SetupFn fn) { command_registry().push_back({name, fn}); }
};

/// Options shared by every subcommand.
struct GlobalOptions {
  bool quiet = false;    ///< no progress, no summary
  bool verbose = false;  ///< extra diagnostics on stderr
};
inline GlobalOptions& global_options() {
  static GlobalOptions g;
  return g;
}

}  // namespace geotrack::cli

#define GEOTRACK_CLI_CONCAT2(a, b) a##b
#define GEOTRACK_CLI_CONCAT(a, b) GEOTRACK_CLI_CONCAT2(a, b)
/// Registers `fn` (a `void(CLI::App&)`) as the setup of subcommand `name`.
#define GEOTRACK_REGISTER_COMMAND(name, fn) \
  static const ::geotrack::cli::RegisterCommand GEOTRACK_CLI_CONCAT(geotrack_cmd_, __COUNTER__)(name, fn)
