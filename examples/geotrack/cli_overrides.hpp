// SPDX-License-Identifier: MIT
/// @file Command-line overrides of the pipeline configuration shared by extract, batch and
/// config: one option per entry of the application layer's override table
/// (app::config_overrides), applied only when it was given.
#pragma once

#include <CLI/CLI.hpp>

#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/app/overrides.hpp"

namespace geotrack::cli {

/// Registers the overrides as `--flag`-style options on a subcommand; `apply` copies the given
/// ones into a config, in the table's order.
class ConfigOverrides {
 public:
  void add(CLI::App* cmd) {
    for (const ConfigOverride& o : config_overrides()) {
      std::string flag = "--" + std::string(o.name);
      for (char& c : flag)
        if (c == '_') c = '-';
      const std::string names = *o.short_name ? "-" + std::string(o.short_name) + "," + flag : flag;
      OverrideValue& v = state_->values.emplace_back();
      CLI::Option* opt = nullptr;
      switch (o.type) {
        case OverrideType::flag:
          opt = cmd->add_flag(names)->description(o.help);
          break;
        case OverrideType::integer:
          opt = cmd->add_option(names, v.emplace<std::int64_t>(), o.help);
          break;
        case OverrideType::real:
          opt = cmd->add_option(names, v.emplace<double>(), o.help);
          break;
        case OverrideType::text:
          opt = cmd->add_option(names, v.emplace<std::string>(), o.help);
          break;
        case OverrideType::integer_list:
          opt = cmd->add_option(names, v.emplace<std::vector<std::int64_t>>(), o.help);
          break;
      }
      if (o.type == OverrideType::text && !o.choices.empty())
        opt->check(CLI::IsMember(std::vector<std::string>(o.choices.begin(), o.choices.end())));
      if (o.type == OverrideType::integer && o.min_integer == 0) opt->check(CLI::NonNegativeNumber);
      state_->given.push_back({opt, &o, &v});
    }
  }

  /// Copies every override given on the command line into `cfg`, in the table's order.
  void apply(PipelineConfig& cfg) const {
    for (const auto& g : state_->given)
      if (g.option->count() > 0) g.entry->apply(cfg, g.value->index() == 0 ? OverrideValue(true) : *g.value);
  }

 private:
  struct Given {
    CLI::Option* option;
    const ConfigOverride* entry;
    const OverrideValue* value;
  };
  struct State {
    std::deque<OverrideValue> values;  ///< the options' storage (stable addresses)
    std::vector<Given> given;
  };
  std::shared_ptr<State> state_ = std::make_shared<State>();
};

}  // namespace geotrack::cli
