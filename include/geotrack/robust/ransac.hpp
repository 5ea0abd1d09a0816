// SPDX-License-Identifier: MIT
/// @file The generic robust-estimation loop over Estimator / Sampler / Scorer policies: adaptive
/// iteration count, exact early bail-out of hopeless models, optional SPRT (Matas & Chum 2005),
/// local optimisation by IRLS (sigma-consensus++ with the MAGSAC++ scorer, LO-MSAC with MSAC)
/// and a final IRLS polish.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/robust/concepts.hpp"

namespace geotrack::robust {

/// Options of the generic loop (thresholds live in the Scorer).
struct RansacOptions {
  double confidence = 0.999999;       ///< probability of drawing one all-inlier sample, in (0, 1)
  std::size_t max_iterations = 5000;  ///< hard cap on minimal samples, >= 1
  std::size_t min_iterations = 0;     ///< samples drawn at least (before adaptive stopping)
  bool local_optimization = true;     ///< IRLS refit from every new best model (needs WeightedRefit)
  int lo_iterations = 10;             ///< IRLS steps per local optimisation, >= 0
  int final_iterations = 20;          ///< IRLS steps of the final polish, >= 0
  /// SPRT early rejection of bad models (Matas & Chum 2005; probabilistic, measured on the
  /// campaign about 2x faster at the same HEA); off = every model scored over all data.
  bool sprt = true;
  double sprt_delta = 0.01;   ///< SPRT: P(a datum is an inlier of a bad model), (0, 1)
  double sprt_epsilon = 0.1;  ///< SPRT: initial P(a datum is an inlier of the good model), (0, 1)
  /// SPRT: re-estimate delta during the fit as the fraction of tested data consistent with the
  /// rejected models (Chum & Matas 2008), kept below epsilon / 2; off: delta stays sprt_delta.
  bool sprt_adaptive_delta = false;
};

/// @throws geotrack::Error naming the first option out of range.
inline void validate(const RansacOptions& o) {
  if (!(o.confidence > 0 && o.confidence < 1))
    throw make_error({"", 0, "confidence"}, "must be in (0, 1)", value_text(o.confidence));
  if (o.max_iterations < 1) throw make_error({"", 0, "max_iterations"}, "must be >= 1", "0");
  if (o.lo_iterations < 0) throw make_error({"", 0, "lo_iterations"}, "must be >= 0", value_text(o.lo_iterations));
  if (o.final_iterations < 0)
    throw make_error({"", 0, "final_iterations"}, "must be >= 0", value_text(o.final_iterations));
  if (!(o.sprt_delta > 0 && o.sprt_delta < 1))
    throw make_error({"", 0, "sprt_delta"}, "must be in (0, 1)", value_text(o.sprt_delta));
  if (!(o.sprt_epsilon > 0 && o.sprt_epsilon < 1))
    throw make_error({"", 0, "sprt_epsilon"}, "must be in (0, 1)", value_text(o.sprt_epsilon));
}

/// Result of the generic loop.
template <class TModel>
struct [[nodiscard]] RansacResult {
  Status status = Status::failed;  ///< ok, too_few_matches, no_consensus
  TModel model{};
  std::vector<std::uint8_t> inlier_mask;  ///< r^2 < scorer.squared_threshold()
  std::size_t num_inliers = 0;
  std::size_t iterations = 0;                             ///< minimal samples drawn
  double loss = std::numeric_limits<double>::infinity();  ///< total scorer loss of the model
};

/// Number of samples for `confidence` given an inlier ratio and sample size m.
[[nodiscard]] inline std::size_t required_iterations(double inlier_ratio, std::size_t m, double confidence,
                                                     std::size_t cap) {
  const double p = std::pow(std::clamp(inlier_ratio, 0.0, 1.0), static_cast<double>(m));
  if (p >= 1.0 - 1e-15) return 1;
  if (p <= 0) return cap;
  const double n = std::log(1.0 - confidence) / std::log1p(-p);
  return n >= static_cast<double>(cap) ? cap : static_cast<std::size_t>(std::ceil(n));
}

/// Robust fit of one model family. Deterministic: the sampler is reset (reseeded) on every fit.
/// Thread safety: fit() mutates the sampler and scratch buffers; use one object per thread.
template <Estimator TEstimator, Sampler TSampler, Scorer TScorer>
class Ransac {
 public:
  using Model = typename TEstimator::Model;
  using Datum = typename TEstimator::Datum;
  static constexpr std::size_t kM = TEstimator::kMinSampleSize;

  Ransac(const RansacOptions& o, TEstimator e, TSampler s, TScorer c)
      : options_(o), estimator_(std::move(e)), sampler_(std::move(s)), scorer_(std::move(c)) {
    validate(o);
  }

  [[nodiscard]] const TScorer& scorer() const noexcept { return scorer_; }

  RansacResult<Model> fit(std::span<const Datum> data) {
    RansacResult<Model> res;
    const std::size_t n = data.size();
    res.inlier_mask.assign(n, 0);
    if (n < kM) {
      res.status = Status::too_few_matches;
      return res;
    }
    sampler_.reset(n, kM);
    std::array<std::size_t, kM> sample{};
    const double t2 = scorer_.squared_threshold();
    Model best{};
    double best_loss = std::numeric_limits<double>::infinity();
    std::size_t best_inliers = 0;
    std::size_t needed = options_.max_iterations;
    std::size_t it = 0;
    // SPRT state (Matas & Chum 2005, as in USAC): decision threshold A from delta and epsilon.
    double delta = options_.sprt_delta, eps = options_.sprt_epsilon;
    double sprt_a = sprt_threshold(delta, eps);
    std::size_t bad_consistent = 0, bad_tested = 0;  // data seen by the rejected models

    for (; it < std::max(needed, options_.min_iterations) && it < options_.max_iterations; ++it) {
      sampler_.sample(sample);
      if constexpr (SampleCheck<TEstimator>) {
        if (estimator_.is_degenerate(data, sample)) continue;
      }
      models_.clear();
      estimator_.fit_minimal(data, sample, models_);
      for (const Model& m : models_) {
        std::size_t inl = 0, tested = 0;
        bool rejected = false;
        const double l = evaluate(data, m, best_loss, inl, options_.sprt ? sprt_a : 0.0, delta, eps, rejected, &tested);
        if (rejected) {
          if (options_.sprt_adaptive_delta) {  // delta = consistent / tested over the rejected (bad) models
            bad_consistent += inl, bad_tested += tested;
            const double d =
                std::clamp(static_cast<double>(bad_consistent) / static_cast<double>(bad_tested), 1e-4, 0.5 * eps);
            if (std::abs(d - delta) > 0.05 * delta) delta = d, sprt_a = sprt_threshold(delta, eps);
          }
          continue;
        }
        if (l < best_loss) {
          best = m;
          best_loss = l;
          best_inliers = inl;
          if (options_.local_optimization) local_optimize(data, best, best_loss, best_inliers, options_.lo_iterations);
          if (options_.sprt) {
            eps = std::max(eps, static_cast<double>(best_inliers) / static_cast<double>(n));
            sprt_a = sprt_threshold(delta, eps);
          }
          needed = required_iterations(static_cast<double>(best_inliers) / static_cast<double>(n), kM,
                                       options_.confidence, options_.max_iterations);
        }
      }
    }
    res.iterations = it;
    if (!std::isfinite(best_loss) || best_inliers < kM) {
      res.status = Status::no_consensus;
      return res;
    }
    local_optimize(data, best, best_loss, best_inliers, options_.final_iterations);
    res.model = best;
    res.loss = best_loss;
    for (std::size_t i = 0; i < n; ++i) {
      const bool in = estimator_.squared_residual(best, data[i]) < t2;
      res.inlier_mask[i] = in ? 1 : 0;
      res.num_inliers += in ? 1 : 0;
    }
    res.status = res.num_inliers >= kM ? Status::ok : Status::no_consensus;
    return res;
  }

 private:
  static double sprt_threshold(double delta, double eps) {
    // Wald's A from the cost ratio of model verification (approximation of Chum & Matas: A ~ 1/alpha
    // solved by fixed-point iteration on  A = C / log(A) + 1  with C from the likelihood ratios).
    const double c = (1 - delta) * std::log((1 - delta) / (1 - eps)) + delta * std::log(delta / eps);
    const double tm = 200.0, ms = 1.0;  // time of a model fit in datum-evaluation units; models/sample
    const double k = tm * c / ms + 1;
    double a = k;
    for (int i = 0; i < 10; ++i) a = k + std::log(a);
    return a;
  }

  /// Total loss of m over the data, stopping once it exceeds `bound` (then it returns > bound, the
  /// exact value does not matter). Counts inliers (r^2 < t^2). With sprt_a > 0 runs the SPRT.
  /// `tested` (if given): the data evaluated before the loop stopped.
  double evaluate(std::span<const Datum> data, const Model& m, double bound, std::size_t& inliers, double sprt_a,
                  double delta, double eps, bool& rejected, std::size_t* tested = nullptr) const {
    const double t2 = scorer_.squared_threshold();
    double loss = 0, lambda = 1;
    const double in_ratio = delta / eps, out_ratio = (1 - delta) / (1 - eps);
    inliers = 0;
    for (std::size_t i = 0; i < data.size(); ++i) {
      const double r2 = estimator_.squared_residual(m, data[i]);
      loss += scorer_.loss(r2);
      const bool in = r2 < t2;
      inliers += in ? 1 : 0;
      if (loss > bound) return loss;
      if (sprt_a > 0) {
        lambda *= in ? in_ratio : out_ratio;
        if (lambda > sprt_a) {
          rejected = true;
          if (tested) *tested = i + 1;
          return std::numeric_limits<double>::infinity();
        }
      }
    }
    return loss;
  }

  /// IRLS: weights from the scorer at the current model, weighted refit, keep while the loss drops.
  void local_optimize(std::span<const Datum> data, Model& model, double& loss, std::size_t& inliers, int steps) {
    if constexpr (WeightedRefit<TEstimator>) {
      for (int s = 0; s < steps; ++s) {
        idx_.clear();
        w_.clear();
        for (std::size_t i = 0; i < data.size(); ++i) {
          const double w = scorer_.weight(estimator_.squared_residual(model, data[i]));
          if (w > 0) {
            idx_.push_back(i);
            w_.push_back(w);
          }
        }
        Model cand = model;
        if (idx_.size() < kM || !estimator_.fit_weighted(data, idx_, w_, cand)) return;
        std::size_t inl = 0;
        bool rejected = false;
        const double l = evaluate(data, cand, std::numeric_limits<double>::infinity(), inl, 0.0, 0, 0, rejected);
        if (!(l < loss)) return;
        const bool converged = loss - l < 1e-9 * loss;
        model = cand;
        loss = l;
        inliers = inl;
        if (converged) return;
      }
    } else {
      (void)data, (void)model, (void)loss, (void)inliers, (void)steps;
    }
  }

  RansacOptions options_;
  TEstimator estimator_;
  TSampler sampler_;
  TScorer scorer_;
  std::vector<Model> models_;
  std::vector<std::size_t> idx_;
  std::vector<double> w_;
};

}  // namespace geotrack::robust
