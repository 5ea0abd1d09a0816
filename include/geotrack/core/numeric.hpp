// SPDX-License-Identifier: MIT
/// @file Numeric conventions of the reference code: NumPy rounding, Python float printing,
/// `%g` of float32 values, NumPy percentiles.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace geotrack {

/// `np.round(x, decimals)`: rint(x * 10^d) / 10^d, round half to even (decimals >= 0),
/// or rint(x / 10^-d) * 10^-d for negative decimals. NaN and inf pass through.
[[nodiscard]] inline double round_half_even(double x, int decimals = 0) noexcept {
  if (!std::isfinite(x)) return x;
  if (decimals >= 0) {
    const double p = std::pow(10.0, decimals);
    return std::nearbyint(x * p) / p;  // default FE_TONEAREST: half to even
  }
  const double p = std::pow(10.0, -decimals);
  return std::nearbyint(x / p) * p;
}

/// The shortest string that round-trips, as Python's `repr(float)` prints it:
/// `5.0`, `-0.0`, `0.1`, `1e-05`, `1.5e+16`, `nan`, `inf`, `-inf`.
[[nodiscard]] inline std::string python_repr(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  // Shortest round-trip digits in scientific form: d.ddde[+-]X
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::scientific);
  std::string sci(buf, res.ptr);
  const auto epos = sci.find('e');
  std::string mant = sci.substr(0, epos);
  const int exp10 = std::stoi(sci.substr(epos + 1));
  const bool neg = !mant.empty() && mant[0] == '-';
  if (neg) mant.erase(0, 1);
  std::string digits;
  for (char c : mant)
    if (c != '.') digits.push_back(c);
  std::string out = neg ? "-" : "";
  if (exp10 < -4 || exp10 >= 16) {
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    char e[16];
    std::snprintf(e, sizeof e, "e%c%02d", exp10 < 0 ? '-' : '+', std::abs(exp10));
    return out + e;
  }
  if (exp10 < 0) return out + "0." + std::string(static_cast<std::size_t>(-exp10 - 1), '0') + digits;
  const auto int_len = static_cast<std::size_t>(exp10 + 1);
  if (digits.size() <= int_len) return out + digits + std::string(int_len - digits.size(), '0') + ".0";
  return out + digits.substr(0, int_len) + "." + digits.substr(int_len);
}

/// `np.float32(x)`: the nearest float (ties to even), +-inf beyond the float range (a plain cast
/// of such a value is undefined behaviour).
[[nodiscard]] inline float to_float32(double x) noexcept {
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  constexpr double kRoundsToInf = 3.4028235677973366e38;  // FLT_MAX + half an ulp (2^128 - 2^103)
  if (std::abs(x) > kFloatMax) {
    const float m =
        std::abs(x) < kRoundsToInf ? std::numeric_limits<float>::max() : std::numeric_limits<float>::infinity();
    return x < 0 ? -m : m;
  }
  return static_cast<float>(x);
}

/// `%g` of a value stored as float32 and widened to double (the geo-trax track files);
/// `nan` for NaN.
[[nodiscard]] inline std::string format_g_float32(double x) {
  if (std::isnan(x)) return "nan";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%g", static_cast<double>(to_float32(x)));
  return buf;
}

/// `%.Ng` of a double (N = 16 for the `_vid_transf.txt` files, 20 for `_geo_transf.txt`).
[[nodiscard]] inline std::string format_g(double x, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant, x);
  return buf;
}

/// `np.percentile(values, q)` with linear interpolation (NumPy's default method);
/// NaN for an empty input. Does not skip NaN values (like NumPy).
[[nodiscard]] inline double percentile_linear(std::span<const double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const double pos = (q / 100.0) * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  // NumPy's _lerp: a + (b - a) * t, with the b - (b - a) * (1 - t) form for t >= 0.5.
  const double a = v[lo], b = v[hi], diff = b - a;
  return frac >= 0.5 ? b - diff * (1 - frac) : a + diff * frac;
}

}  // namespace geotrack
