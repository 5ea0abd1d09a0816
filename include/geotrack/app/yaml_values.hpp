// SPDX-License-Identifier: MIT
/// @file Typed values out of YAML nodes for the configuration readers (app/config.hpp,
/// app/tracker.hpp): a wrong type or an unknown enumerator is an Error naming the file, line, key
/// and value.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "geotrack/core/error.hpp"

namespace geotrack::app::detail {

/// The enumerator named `s` in `names` (an enum's order). @throws Error naming `where`, `expected` and the value.
template <class E, std::size_t N>
[[nodiscard]] E parse_enum(const char* const (&names)[N], std::string_view s, const SourceLocation& where,
                           const char* expected) {
  for (std::size_t i = 0; i < N; ++i)
    if (s == names[i]) return static_cast<E>(i);
  throw make_error(where, expected, std::string(s));
}
template <class T>
T get(const YAML::Node& n, const std::string& where, const std::string& file) {
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw make_error({file, n.Mark().line + 1, where}, "wrong type of value",
                     n.IsScalar() ? n.Scalar() : std::string("<non-scalar>"));
  }
}
/// Assigns an enumerated `out` from the text of `n[key]` when present and not null, through
/// `parse(text, location)`.
template <class E, class Parse>
void read_enum(const YAML::Node& n, const char* key, E& out, const std::string& where, const std::string& file,
               Parse parse) {
  const YAML::Node v = n[key];
  if (!v || v.IsNull()) return;
  out = parse(get<std::string>(v, where + "." + key, file), SourceLocation{file, v.Mark().line + 1, where + "." + key});
}
/// Assigns `out` from `n[key]` when present and not null.
template <class T>
void read(const YAML::Node& n, const char* key, T& out, const std::string& where, const std::string& file) {
  const YAML::Node v = n[key];
  if (!v || v.IsNull()) return;
  out = get<T>(v, where + "." + key, file);
}
/// An optional setting: null clears it, a value sets it, absence keeps it.
template <class T>
void read(const YAML::Node& n, const char* key, std::optional<T>& out, const std::string& where,
          const std::string& file) {
  const YAML::Node v = n[key];
  if (!v) return;
  if (v.IsNull())
    out.reset();
  else
    out = get<T>(v, where + "." + key, file);
}

}  // namespace geotrack::app::detail
