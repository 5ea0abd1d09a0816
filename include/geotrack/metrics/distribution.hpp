// SPDX-License-Identifier: MIT
/// @file Histograms on shared bins and the Kullback-Leibler divergence between them: the tracker
/// comparison of paper §3.3 (trajectory-length distributions of BoT-SORT and ByteTrack, KL 0.0005).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack::metrics {

/// Equal-width bins [lo + i w, lo + (i + 1) w), the last one closed on the right.
struct Bins {
  double lo = 0;           ///< left edge of the first bin
  double hi = 1;           ///< right edge of the last bin, > lo
  std::size_t count = 10;  ///< number of bins, >= 1
  [[nodiscard]] double width() const noexcept { return (hi - lo) / static_cast<double>(count); }
  [[nodiscard]] double center(std::size_t i) const noexcept { return lo + (static_cast<double>(i) + 0.5) * width(); }
};

/// Bins covering the finite values of both samples (min to max; a single value v gets [v - 0.5, v + 0.5]).
/// @throws Error when count is 0.
[[nodiscard]] inline Bins shared_bins(std::span<const double> a, std::span<const double> b, std::size_t count) {
  if (count == 0) throw make_error({"", 0, "bins"}, "the number of bins must be >= 1");
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto s : {a, b})
    for (const double v : s)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi)) return {0, 1, count};
  if (lo == hi) return {lo - 0.5, hi + 0.5, count};
  return {lo, hi, count};
}

/// Counts of the finite values of x in the bins (values outside [lo, hi] are not counted).
[[nodiscard]] inline std::vector<double> histogram(std::span<const double> x, const Bins& bins) {
  std::vector<double> h(bins.count, 0.0);
  const double w = bins.width();
  for (const double v : x) {
    if (!std::isfinite(v) || v < bins.lo || v > bins.hi) continue;
    auto i = static_cast<std::size_t>((v - bins.lo) / w);
    if (i >= bins.count) i = bins.count - 1;
    h[i] += 1;
  }
  return h;
}

/// KL(P || Q) = sum_i p_i ln(p_i / q_i) in nats, where p and q are the histograms normalised to
/// sum 1 after adding the pseudo-count `eps` to every bin count (additive smoothing, so that empty
/// bins of Q do not give infinity; 1e-10 = practically none, 0.5 = Jeffreys/Krichevsky-Trofimov).
/// Returns NaN when either histogram is empty (all zeros).
/// @pre p.size() == q.size().
[[nodiscard]] inline double kl_divergence(std::span<const double> p, std::span<const double> q, double eps = 1e-10) {
  GEOTRACK_ASSERT(p.size() == q.size(), "histograms must have the same bins");
  double sp = 0, sq = 0;
  for (std::size_t i = 0; i < p.size(); ++i) sp += p[i], sq += q[i];
  if (!(sp > 0) || !(sq > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(p.size());
  double kl = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double pi = (p[i] + eps) / (sp + n * eps), qi = (q[i] + eps) / (sq + n * eps);
    kl += pi * std::log(pi / qi);
  }
  return kl;
}

}  // namespace geotrack::metrics
