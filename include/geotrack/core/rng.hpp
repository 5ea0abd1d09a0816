// SPDX-License-Identifier: MIT
/// @file A seeded random generator that reproduces NumPy's legacy `np.random` stream
/// (mt19937 seeded with an integer; `uniform`, `randint`, `standard_normal`), so that campaigns and
/// synthetic data match the reference draw for draw (stabilo-optimize).
/// Owned by the object that uses it; never a process-wide seed, never the clock.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "geotrack/core/error.hpp"

namespace geotrack {

class Rng {
 public:
  explicit Rng(std::uint32_t seed = 0) : engine_(seed) {}

  /// Re-seeds as `np.random.seed(seed)` does for an integer seed.
  void seed(std::uint32_t s) {
    engine_.seed(s);
    has_gauss_ = false;
  }
  /// Next raw 32-bit output.
  std::uint32_t next_u32() { return static_cast<std::uint32_t>(engine_()); }
  /// U[0, 1) with 53 random bits (NumPy `random_sample`).
  double uniform01() {
    const std::uint32_t a = next_u32() >> 5, b = next_u32() >> 6;
    return (a * 67108864.0 + b) / 9007199254740992.0;
  }
  /// U[lo, hi) as `np.random.uniform(lo, hi)`.
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  /// Integer in [lo, hi) as `np.random.randint(lo, hi)` (masked rejection sampling).
  std::int64_t randint(std::int64_t lo, std::int64_t hi) {
    GEOTRACK_ASSERT(hi > lo, "randint needs hi > lo");
    const std::uint64_t range = static_cast<std::uint64_t>(hi - lo - 1);
    if (range == 0) return lo;
    std::uint64_t mask = range;
    for (int s = 1; s < 64; s <<= 1) mask |= mask >> s;
    std::uint64_t v;
    if (range <= 0xffffffffULL) {
      do v = next_u32() & mask;
      while (v > range);
    } else {
      do v = ((static_cast<std::uint64_t>(next_u32()) << 32) | next_u32()) & mask;
      while (v > range);
    }
    return lo + static_cast<std::int64_t>(v);
  }
  /// Standard normal as NumPy's legacy `standard_normal` (polar Box-Muller, one value cached).
  double standard_normal() {
    if (has_gauss_) {
      has_gauss_ = false;
      return gauss_;
    }
    double x1, x2, r2;
    do {
      x1 = 2.0 * uniform01() - 1.0;
      x2 = 2.0 * uniform01() - 1.0;
      r2 = x1 * x1 + x2 * x2;
    } while (r2 >= 1.0 || r2 == 0.0);
    const double f = std::sqrt(-2.0 * std::log(r2) / r2);
    gauss_ = f * x1;
    has_gauss_ = true;
    return f * x2;
  }
  /// N(mean, sd) as `np.random.normal(mean, sd)`.
  double normal(double mean, double sd) { return mean + sd * standard_normal(); }

  /// The engine, for std:: distributions where NumPy parity is not needed.
  std::mt19937& engine() noexcept { return engine_; }

 private:
  std::mt19937 engine_;
  double gauss_ = 0;
  bool has_gauss_ = false;
};

}  // namespace geotrack
