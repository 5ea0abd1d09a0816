// SPDX-License-Identifier: MIT
/// @file The configuration presets built into the application layer (src/app/presets/*.yaml,
/// embedded at build time): default, confident, lenient, stable - geo-trax 1.1's four, with
/// geotrack's own text. `load_pipeline_config("stable")`, the program's `-c NAME` and
/// `geotrack config show|copy` load one.
#pragma once

#include <array>
#include <span>
#include <string_view>

#include "geotrack/app/preset_texts.hpp"

namespace geotrack::app {

/// One preset: its name, a one-line intent and the YAML text.
struct Preset {
  std::string_view name;
  std::string_view summary;
  std::string_view text;
};

/// The presets in a fixed order (default first).
[[nodiscard]] inline std::span<const Preset> presets() {
  static const auto all = [] {
    std::array<Preset, std::size(detail::kPresetTable)> a{};
    for (std::size_t i = 0; i < a.size(); ++i)
      a[i] = {detail::kPresetTable[i][0], detail::kPresetTable[i][1], detail::kPresetTable[i][2]};
    return a;
  }();
  return all;
}

/// The preset called `name`, or nullptr.
[[nodiscard]] inline const Preset* find_preset(std::string_view name) {
  for (const Preset& p : presets())
    if (p.name == name) return &p;
  return nullptr;
}
/// True when `name` is a preset's name (and not a path: no '/', no extension).
[[nodiscard]] inline bool is_preset_name(std::string_view name) { return find_preset(name) != nullptr; }

}  // namespace geotrack::app
