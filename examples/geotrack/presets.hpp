// SPDX-License-Identifier: MIT
/// @file The configuration presets built into the program (presets/*.yaml, embedded at build
/// time): default, confident, lenient, stable - geo-trax 1.1's four, with geotrack's own text.
/// `-c NAME` on any command that takes a configuration loads one; `geotrack config show|copy`.
#pragma once

#include <span>
#include <string_view>

namespace geotrack::cli {

/// One preset: its name, a one-line intent and the YAML text.
struct Preset {
  std::string_view name;
  std::string_view summary;
  std::string_view text;
};

/// The presets in a fixed order (default first); defined in the generated geotrack_presets.cpp.
[[nodiscard]] std::span<const Preset> presets();

/// The preset called `name`, or nullptr.
[[nodiscard]] inline const Preset* find_preset(std::string_view name) {
  for (const Preset& p : presets())
    if (p.name == name) return &p;
  return nullptr;
}
/// True when `name` is a preset's name (and not a path: no '/', no extension).
[[nodiscard]] inline bool is_preset_name(std::string_view name) { return find_preset(name) != nullptr; }

}  // namespace geotrack::cli
