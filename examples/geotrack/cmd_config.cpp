// SPDX-License-Identifier: MIT
/// @file `geotrack config`: the effective configuration (defaults, then the YAML file or preset,
/// then the command-line overrides) with the reference's key names; `config show [NAME]` lists
/// the built-in presets or prints one, `config copy [NAME]` writes editable copies.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_overrides.hpp"
#include "command.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/app/presets.hpp"

namespace geotrack::cli {
namespace cmd_config {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct ConfigArgs {
  std::string config, show_name, copy_name, dir = ".";
  bool print = false, force = false;
  ConfigOverrides overrides;
};

/// @throws Error naming the argument when `name` is not a preset.
const Preset& preset_or_throw(const std::string& name) {
  const Preset* p = find_preset(name);
  if (p == nullptr) throw make_error({"", 0, "NAME"}, "not a preset (default, confident, lenient, stable)", name);
  return *p;
}

void setup(CLI::App& app) {
  auto a = std::make_shared<ConfigArgs>();
  auto* cmd = app.add_subcommand(
      "config",
      "Show the effective configuration of the extraction pipeline: built-in defaults (the paper's), overridden by\n"
      "the YAML file or preset (the reference's key names; unknown keys are errors naming file, line and key),\n"
      "overridden by the options below (the same as extract's).\n"
      "Presets: `config show [NAME]` prints one (without NAME: the list), `config copy [NAME]` writes the\n"
      "files NAME_copy.yaml to edit and pass with -c.");
  cmd->add_option("-c,--config", a->config,
                  "YAML configuration file or preset name (default, confident, lenient, stable); default: none "
                  "(built-in defaults)");
  cmd->add_flag("--print", a->print,
                "Print the effective configuration as YAML on stdout; default on (the action without a subcommand)");
  a->overrides.add(cmd);
  auto* show =
      cmd->add_subcommand("show", "List the built-in presets (no NAME) or print preset NAME with its comments");
  show->add_option("NAME", a->show_name, "Preset: default, confident, lenient or stable; default: list them");
  auto* copy = cmd->add_subcommand("copy", "Write presets as <name>_copy.yaml into --dir (all four without NAME)");
  copy->add_option("NAME", a->copy_name, "Preset to copy; default: all four");
  copy->add_option("--dir", a->dir, "Folder to write into (created if missing); default the current folder");
  copy->add_flag("--force", a->force, "Overwrite existing copies; default: refuse");
  show->callback([a] {
    if (a->show_name.empty()) {
      std::printf("Built-in presets (use with -c NAME on any command that takes a configuration):\n");
      for (const Preset& p : presets())
        std::printf("  %-10s %s\n", std::string(p.name).c_str(), std::string(p.summary).c_str());
      std::printf("`geotrack config show NAME` prints one; `geotrack config copy [NAME]` writes editable copies.\n");
      return;
    }
    const Preset& p = preset_or_throw(a->show_name);
    std::fwrite(p.text.data(), 1, p.text.size(), stdout);
  });
  copy->callback([a] {
    std::vector<const Preset*> which;
    if (a->copy_name.empty())
      for (const Preset& p : presets()) which.push_back(&p);
    else
      which.push_back(&preset_or_throw(a->copy_name));
    std::filesystem::create_directories(a->dir);
    for (const Preset* p : which) {  // check every target before writing any
      const auto out = std::filesystem::path(a->dir) / (std::string(p->name) + "_copy.yaml");
      if (std::filesystem::exists(out) && !a->force)
        throw make_error({out.string()}, "exists; pass --force to overwrite");
    }
    for (const Preset* p : which) {
      const auto out = std::filesystem::path(a->dir) / (std::string(p->name) + "_copy.yaml");
      io::AtomicWriter w(out);
      w.stream() << p->text;
      w.commit();
      if (!global_options().quiet) std::fprintf(stderr, "config copy: wrote %s\n", out.string().c_str());
    }
  });
  cmd->callback([a, cmd, show, copy] {
    if (show->parsed() || copy->parsed()) return;
    PipelineConfig cfg = load_pipeline_config(a->config);
    a->overrides.apply(cfg);
    validate(cfg);
    std::fputs(to_yaml(cfg).c_str(), stdout);
  });
}

GEOTRACK_REGISTER_COMMAND("config", setup);

}  // namespace cmd_config
}  // namespace geotrack::cli
