// SPDX-License-Identifier: MIT
/// @file `geotrack config --print`: the effective configuration (defaults, then the YAML file,
/// then the command-line overrides) with the reference's key names.
#include <cstdio>
#include <memory>

#include "cli_overrides.hpp"
#include "command.hpp"

namespace geotrack::cli {
namespace cmd_config {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct ConfigArgs {
  std::string config;
  bool print = false;
  ConfigOverrides overrides;
};

void setup(CLI::App& app) {
  auto a = std::make_shared<ConfigArgs>();
  auto* cmd = app.add_subcommand(
      "config",
      "Show the effective configuration of the extraction pipeline: built-in defaults (the paper's), overridden by\n"
      "the YAML file (the reference's key names; unknown keys are errors naming file, line and key), overridden\n"
      "by the options below (the same as extract's).");
  cmd->add_option("-c,--config", a->config, "YAML configuration file; default: none (built-in defaults)");
  cmd->add_flag("--print", a->print, "Print the effective configuration as YAML on stdout; default on (the only action)");
  a->overrides.add(cmd);
  cmd->callback([a] {
    PipelineConfig cfg = load_pipeline_config(a->config);
    a->overrides.apply(cfg);
    validate(cfg);
    std::fputs(to_yaml(cfg).c_str(), stdout);
  });
}

GEOTRACK_REGISTER_COMMAND("config", setup);

}  // namespace cmd_config
}  // namespace geotrack::cli
