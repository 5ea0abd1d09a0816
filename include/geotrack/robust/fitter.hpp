// SPDX-License-Identifier: MIT
/// @file geotrack's own robust fitter over correspondences (a robust::RobustFitter): homography,
/// affine or similarity; MAGSAC++ (default) or MSAC scoring; uniform or PROSAC sampling. The
/// registration's "fast" policy, next to the OpenCV adaptor.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/robust/estimators.hpp"
#include "geotrack/robust/ransac.hpp"
#include "geotrack/robust/samplers.hpp"
#include "geotrack/robust/scorers.hpp"
#include "geotrack/robust/types.hpp"

namespace geotrack::robust {

enum class ScorerKind : std::uint8_t { magsac, msac };
enum class SamplerKind : std::uint8_t { uniform, prosac };

/// Robust model fit dst_from_src over correspondences (px). The data are Hartley-normalised
/// (one similarity per image) before the loop and the threshold scaled with them, so the
/// minimal solvers and IRLS run well conditioned; the model is returned in pixels.
///
/// Deterministic: the same input and options give the same model on every call and thread.
/// Thread safety: fit() mutates internal state (sampler, scratch); one fitter per thread.
class Fitter {
 public:
  struct Options {
    ModelKind model = ModelKind::projective;     ///< projective (8 DoF), affine (6), similarity (4)
    ScorerKind scorer = ScorerKind::magsac;      ///< MAGSAC++ (sigma-consensus++) or MSAC
    SamplerKind sampler = SamplerKind::uniform;  ///< PROSAC assumes data ordered best first
    /// Inlier threshold (px), > 0: MSAC's truncation threshold; with MAGSAC++ the threshold that
    /// counts inliers (the report's mask and the adaptive stopping), the loss itself spanning
    /// magsac_max_threshold_px.
    double threshold_px = 2.0;
    std::uint64_t seed = 0;  ///< sampler seed (each fit restarts from it)
    int magsac_dof = 4;      ///< MAGSAC++ residual degrees of freedom, 2..6
    /// MAGSAC++ maximum threshold k * sigma_max (px), >= 0: the support of its loss and IRLS
    /// weights; 0 = threshold_px.
    double magsac_max_threshold_px = 7.5;
    /// The loop's options and their defaults (confidence, iteration limits, local optimisation,
    /// SPRT): RansacOptions.
    RansacOptions ransac{};
  };

  /// @throws geotrack::Error naming the first option out of range.
  static void validate(const Options& o) {
    if (!(o.threshold_px > 0)) throw make_error({"", 0, "threshold_px"}, "must be > 0", value_text(o.threshold_px));
    if (!(o.magsac_max_threshold_px >= 0))
      throw make_error({"", 0, "magsac_max_threshold_px"}, "must be >= 0", value_text(o.magsac_max_threshold_px));
    if (o.magsac_dof < 2 || o.magsac_dof > 6)
      throw make_error({"", 0, "magsac_dof"}, "must be in [2, 6]", value_text(o.magsac_dof));
    robust::validate(o.ransac);
  }

  Fitter() : Fitter(Options{}) {}
  explicit Fitter(const Options& o) : options_(o) { validate(o); }
  [[nodiscard]] const Options& options() const noexcept { return options_; }
  /// Correspondences the configured model needs (robust::MinimalSampleAware).
  [[nodiscard]] std::size_t min_sample_size() const noexcept { return robust::min_sample_size(options_.model); }

  /// Fits the configured model to `c` (src = current frame, dst = reference, px).
  template <class = void>
  [[nodiscard]] Report fit(std::span<const Correspondence> c);

 private:
  template <class TEstimator>
  Report run(TEstimator est, std::span<const Correspondence> c);

  Options options_;
  std::vector<Correspondence> norm_;
};

template <class>
Report Fitter::fit(std::span<const Correspondence> c) {
  const auto t0 = std::chrono::steady_clock::now();
  Report r;
  switch (options_.model) {
    case ModelKind::projective:
      r = run(HomographyEstimator{}, c);
      break;
    case ModelKind::affine:
      r = run(AffineEstimator{}, c);
      break;
    case ModelKind::similarity:
      r = run(SimilarityEstimator{}, c);
      break;
  }
  r.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

template <class TEstimator>
Report Fitter::run(TEstimator est, std::span<const Correspondence> c) {
  Report rep;
  rep.inlier_mask.assign(c.size(), 0);
  if (c.size() < TEstimator::kMinSampleSize) {
    rep.status = Status::too_few_matches;
    return rep;
  }
  // Global normalisation (one similarity per image).
  std::vector<std::size_t> all(c.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto ns = detail::make_normalizer(all, {}, [&](std::size_t i) { return c[i].src; });
  const auto nd = detail::make_normalizer(all, {}, [&](std::size_t i) { return c[i].dst; });
  norm_.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) norm_[i] = {ns.s * (c[i].src - ns.c), nd.s * (c[i].dst - nd.c)};
  const double thr = options_.threshold_px * nd.s;
  const double max_thr =
      (options_.magsac_max_threshold_px > 0 ? options_.magsac_max_threshold_px : options_.threshold_px) * nd.s;
  RansacResult<Homography> res;
  const auto go = [&](auto sampler) {
    if (options_.scorer == ScorerKind::magsac) {
      Ransac loop(options_.ransac, est, sampler, MagsacScorer(max_thr, options_.magsac_dof, thr));
      res = loop.fit(norm_);
    } else {
      Ransac loop(options_.ransac, est, sampler, MsacScorer(thr));
      res = loop.fit(norm_);
    }
  };
  if (options_.sampler == SamplerKind::prosac)
    go(ProsacSampler(options_.seed));
  else
    go(UniformSampler(options_.seed));
  rep.status = res.status;
  rep.iterations = res.iterations;
  if (res.status != Status::ok) return rep;
  Homography h = nd.inverse() * res.model * ns.matrix();
  if (!h.allFinite() || std::abs(h(2, 2)) < 1e-300 || std::abs(h.topLeftCorner<2, 2>().determinant()) < 1e-12) {
    rep.status = Status::degenerate;
    return rep;
  }
  rep.model = h / h(2, 2);
  rep.inlier_mask = std::move(res.inlier_mask);
  rep.num_inliers = res.num_inliers;
  return rep;
}

// Compiled once in geotrack::instances when it is linked (docs/architecture.md, "Compile cost").
#ifdef GEOTRACK_INSTANCES
extern template Report Fitter::fit<>(std::span<const Correspondence>);
#endif

}  // namespace geotrack::robust
