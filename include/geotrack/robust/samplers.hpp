// SPDX-License-Identifier: MIT
/// @file Minimal-sample generators: uniform without replacement, and PROSAC (Chum & Matas,
/// CVPR 2005) over data ordered best first. Both are deterministic given their seed and use only
/// std::mt19937_64 (a standardised stream), so results agree across standard libraries.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>

#include "geotrack/robust/concepts.hpp"

namespace geotrack::robust {

namespace detail {
__extension__ using Uint128 = unsigned __int128;
/// Uniform integer in [0, n) from a 64-bit draw (Lemire's multiply-shift; bias < n / 2^64).
[[nodiscard]] inline std::size_t bounded(std::mt19937_64& g, std::size_t n) {
  return static_cast<std::size_t>((static_cast<Uint128>(g()) * n) >> 64);
}
/// Fills out[from..] with distinct indices in [0, n) that differ from out[0..from).
inline void draw_distinct(std::mt19937_64& g, std::size_t n, std::span<std::size_t> out, std::size_t from = 0) {
  for (std::size_t i = from; i < out.size(); ++i) {
    std::size_t v = 0;
    bool fresh = false;
    while (!fresh) {
      v = bounded(g, n);
      fresh = std::find(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(i), v) ==
              out.begin() + static_cast<std::ptrdiff_t>(i);
    }
    out[i] = v;
  }
}
}  // namespace detail

/// Uniform sampling of distinct indices. Precondition of sample(): n >= out.size().
class UniformSampler {
 public:
  explicit UniformSampler(std::uint64_t seed = 0) : seed_(seed), rng_(seed) {}
  /// Starts a new fit: reseeds, so every fit with the same seed draws the same samples.
  void reset(std::size_t n, std::size_t /*m*/) {
    n_ = n;
    rng_.seed(seed_);
  }
  void sample(std::span<std::size_t> out) { detail::draw_distinct(rng_, n_, out); }

 private:
  std::uint64_t seed_;
  std::mt19937_64 rng_;
  std::size_t n_ = 0;
};

/// PROSAC: samples are drawn from a growing prefix of the data, which must be ordered by
/// decreasing quality (e.g. ascending descriptor-distance ratio). After `max_samples` draws it
/// samples the whole set, i.e. degrades to uniform sampling.
class ProsacSampler {
 public:
  explicit ProsacSampler(std::uint64_t seed = 0, std::size_t max_samples = 200000)
      : seed_(seed), max_samples_(max_samples), rng_(seed) {}

  void reset(std::size_t n, std::size_t m) {
    rng_.seed(seed_);
    n_total_ = n;
    m_ = m;
    t_ = 0;
    n_ = std::min(m, n);
    // T_n for n = m: expected number of samples drawn from the first n points.
    t_n_ = static_cast<double>(max_samples_);
    for (std::size_t i = 0; i < m; ++i)
      t_n_ *= static_cast<double>(n_ - i) / static_cast<double>(std::max<std::size_t>(1, n_total_ - i));
    t_prime_ = 1;
  }

  void sample(std::span<std::size_t> out) {
    ++t_;
    if (t_ > t_prime_ && n_ < n_total_) {
      const double t_next = t_n_ * static_cast<double>(n_ + 1) / static_cast<double>(n_ + 1 - m_);
      t_prime_ += static_cast<std::size_t>(std::ceil(t_next - t_n_));
      t_n_ = t_next;
      ++n_;
    }
    if (t_prime_ < t_ || n_ >= n_total_) {
      detail::draw_distinct(rng_, n_, out);
    } else {  // m - 1 points from the first n - 1, plus point n - 1
      out[0] = n_ - 1;
      for (std::size_t i = 1; i < out.size(); ++i) {
        std::size_t v = 0;
        bool fresh = false;
        while (!fresh) {
          v = detail::bounded(rng_, n_ - 1);
          fresh = std::find(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(i), v) ==
                  out.begin() + static_cast<std::ptrdiff_t>(i);
        }
        out[i] = v;
      }
    }
  }

 private:
  std::uint64_t seed_;
  std::size_t max_samples_;
  std::mt19937_64 rng_;
  std::size_t n_total_ = 0, m_ = 0, t_ = 0, n_ = 0, t_prime_ = 1;
  double t_n_ = 0;
};

}  // namespace geotrack::robust
