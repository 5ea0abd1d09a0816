// SPDX-License-Identifier: MIT
/// @file Compact JSON text for the report's data: numbers with a fixed number of decimals (trailing
/// zeros dropped, NaN -> null) and columnar arrays, so a 30-minute flight's data stays small.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace geotrack::report {

/// Appends `v` rounded to `decimals` (printf rounding), without trailing zeros; non-finite -> null.
inline void append_number(std::string& s, double v, int decimals) {
  if (!std::isfinite(v)) {
    s += "null";
    return;
  }
  char b[48];
  int n = std::snprintf(b, sizeof b, "%.*f", decimals, v);
  if (decimals > 0) {
    while (n > 0 && b[n - 1] == '0') --n;
    if (n > 0 && b[n - 1] == '.') --n;
  }
  if (n == 2 && b[0] == '-' && b[1] == '0') {
    s += '0';
    return;
  }
  s.append(b, static_cast<std::size_t>(n));
}

/// Appends a JSON string (escaped by nlohmann).
inline void append_string(std::string& s, std::string_view v) { s += nlohmann::json(std::string(v)).dump(); }

/// Appends `"key":` (with a leading comma unless `first`).
inline void append_key(std::string& s, std::string_view key, bool first = false) {
  if (!first) s += ',';
  append_string(s, key);
  s += ':';
}

/// Appends `[f(0),f(1),...,f(n-1)]` where f(i) appends one element.
template <class F>
void append_array(std::string& s, std::size_t n, F&& f) {
  s += '[';
  for (std::size_t i = 0; i < n; ++i) {
    if (i) s += ',';
    f(i);
  }
  s += ']';
}

/// Appends an array of numbers taken from a container with `decimals`.
template <class C>
void append_numbers(std::string& s, const C& c, int decimals) {
  append_array(s, c.size(), [&](std::size_t i) { append_number(s, static_cast<double>(c[i]), decimals); });
}

/// Appends `v` as integer deltas, the page's compact encoding of frames and coordinates: within
/// each run [off[i], off[i+1]) the first value is round(v * scale) and each next one the
/// difference to the last finite value; non-finite values are null (and keep the last value).
/// The page decodes it by a running sum (report.js, undelta). @pre off is ascending, off.back() == v.size()
template <class C>
void append_deltas(std::string& s, const C& v, const std::vector<std::size_t>& off, double scale) {
  s += '[';
  bool first = true;
  for (std::size_t r = 0; r + 1 < off.size(); ++r) {
    long long prev = 0;
    for (std::size_t k = off[r]; k < off[r + 1]; ++k) {
      if (!first) s += ',';
      first = false;
      const double x = static_cast<double>(v[k]);
      if (!std::isfinite(x)) {
        s += "null";
        continue;
      }
      const long long q = std::llround(x * scale);
      s += std::to_string(q - prev);
      prev = q;
    }
  }
  s += ']';
}

/// Makes JSON text safe inside an HTML `<script>` element: `</` -> `<\/` (same JSON value).
[[nodiscard]] inline std::string script_safe(std::string_view json) {
  std::string out;
  out.reserve(json.size() + 16);
  for (std::size_t i = 0; i < json.size(); ++i) {
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += json[i];
    }
  }
  return out;
}

/// Base64 (RFC 4648, with padding) of bytes, for images embedded as data: URIs.
[[nodiscard]] inline std::string base64(std::string_view bytes) {
  static constexpr char k[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16 | static_cast<unsigned char>(bytes[i + 1]) << 8 |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += k[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += k[v >> 18], out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace geotrack::report
