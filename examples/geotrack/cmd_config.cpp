// SPDX-License-Identifier: MIT
/// @file `geotrack config --print`: the effective configuration (defaults, then the YAML file,
/// then the command-line overrides) with the reference's key names.
#include <cstdio>
#include <memory>

#include "cli_overrides.hpp"
#include "command.hpp"
#include "config.hpp"
#include "geotrack/core/numeric.hpp"

namespace geotrack::cli {
namespace {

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
    // The georeferencing section, as `georeference` reads it.
    const Config g = a->config.empty() ? Config{} : Config::from_yaml_file(a->config);
    const auto& r = g.georef;
    std::printf("georef:\n  transformation:\n    source_crs: %s\n    target_crs: %s\n    cutout_width_px: %s\n",
                r.source_crs.c_str(), r.target_crs.c_str(), r.cutout_width_px ? format_g(*r.cutout_width_px, 15).c_str() : "~");
    std::printf("  filtering:\n    filter_type: %s\n    kernel_size: %s\n    min_traj_length: %lld\n    visibility_margin: %s\n",
                r.filter_type.c_str(), format_g(r.kernel_size, 15).c_str(), static_cast<long long>(r.min_traj_length),
                format_g(r.visibility_margin, 15).c_str());
    std::printf("  processing:\n    ref_frame: %lld\n    use_master: %s\n    recompute: %s\n    geo_source: %s\n",
                static_cast<long long>(r.ref_frame), r.use_master ? "true" : "false", r.recompute ? "true" : "false",
                r.geo_source ? r.geo_source->c_str() : "~");
  });
}

GEOTRACK_REGISTER_COMMAND("config", setup);

}  // namespace
}  // namespace geotrack::cli
