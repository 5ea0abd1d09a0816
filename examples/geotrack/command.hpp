// SPDX-License-Identifier: MIT
/// @file Subcommand registry of the geotrack program: each cmd_<name>.cpp registers a setup
/// function that adds its CLI11 subcommand; main.cpp builds the app from the registry.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/app/progress.hpp"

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

// The program is a shell over the application layer (geotrack::app): its configurations, drivers
// and run-time choices are the program's own names.
using namespace ::geotrack::app;

/// An option bound to an enumeration whose names are `names` (in the enum's order): the text is
/// checked against them and stored as the enumerator.
template <class E, std::size_t N>
CLI::Option* add_enum_option(CLI::App* cmd, const std::string& name, E& out, const char* const (&names)[N],
                             const std::string& help) {
  auto* o = cmd->add_option_function<std::string>(
      name,
      [&out, &names](const std::string& v) {
        for (std::size_t i = 0; i < N; ++i)
          if (v == names[i]) out = static_cast<E>(i);
      },
      help);
  return o->check(CLI::IsMember(std::vector<std::string>(std::begin(names), std::end(names))));
}

}  // namespace geotrack::cli

#define GEOTRACK_CLI_CONCAT2(a, b) a##b
#define GEOTRACK_CLI_CONCAT(a, b) GEOTRACK_CLI_CONCAT2(a, b)
/// Registers `fn` (a `void(CLI::App&)`) as the setup of subcommand `name`.
#define GEOTRACK_REGISTER_COMMAND(name, fn) \
  static const ::geotrack::cli::RegisterCommand GEOTRACK_CLI_CONCAT(geotrack_cmd_, __COUNTER__)(name, fn)
