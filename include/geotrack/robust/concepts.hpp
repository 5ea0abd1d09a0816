// SPDX-License-Identifier: MIT
/// @file Policy concepts of geotrack's robust-estimation framework: Estimator (model, minimal
/// solver, residual), the optional WeightedRefit / SampleCheck capabilities, Sampler and Scorer.
/// Minimal conforming types: robust::AffineEstimator, robust::UniformSampler, robust::MsacScorer
/// (each followed by a static_assert in its header; tests/robust compiles them).
#pragma once

#include <concepts>
#include <cstddef>
#include <span>
#include <vector>

namespace geotrack::robust {

/// A model family: `Model`, `Datum`, the minimal sample size, a minimal solver that appends 0..n
/// candidate models for a sample (indices into the data), and the squared residual of a datum.
template <class T>
concept Estimator = requires(const T& e, std::span<const typename T::Datum> data, std::span<const std::size_t> sample,
                             std::vector<typename T::Model>& models, const typename T::Model& m,
                             const typename T::Datum& d) {
  typename T::Model;
  typename T::Datum;
  { T::kMinSampleSize } -> std::convertible_to<std::size_t>;
  { e.fit_minimal(data, sample, models) } -> std::same_as<void>;
  { e.squared_residual(m, d) } -> std::convertible_to<double>;
};

/// Optional: a non-minimal weighted least-squares fit over `indices` with `weights` (>= 0), used by
/// local optimisation and the final polish (sigma-consensus++ / LO-MSAC). Returns false on failure.
template <class T>
concept WeightedRefit = Estimator<T> &&
    requires(const T& e, std::span<const typename T::Datum> data, std::span<const std::size_t> indices,
             std::span<const double> weights, typename T::Model& m) {
  { e.fit_weighted(data, indices, weights, m) } -> std::same_as<bool>;
};

/// Optional: rejects a degenerate minimal sample before solving (collinear points, ...).
template <class T>
concept SampleCheck = Estimator<T> &&
    requires(const T& e, std::span<const typename T::Datum> data, std::span<const std::size_t> sample) {
  { e.is_degenerate(data, sample) } -> std::same_as<bool>;
};

/// Draws minimal samples: `reset(n, m)` starts a fit over n data with samples of m; `sample(out)`
/// fills out (size m) with distinct indices < n. Deterministic given its seed.
template <class T>
concept Sampler = requires(T& s, std::size_t n, std::span<std::size_t> out) {
  s.reset(n, n);
  s.sample(out);
};

/// Scores a model by a per-datum loss of the squared residual (lower total is better), and gives
/// the IRLS weight used by weighted refits (0 outside the loss's support); `squared_threshold()`
/// bounds the inliers (mask, adaptive stopping).
template <class T>
concept Scorer = requires(const T& s, double r2) {
  { s.loss(r2) } -> std::convertible_to<double>;
  { s.weight(r2) } -> std::convertible_to<double>;
  { s.squared_threshold() } -> std::convertible_to<double>;
};

}  // namespace geotrack::robust
