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
    ModelKind model = ModelKind::projective;  ///< projective (8 DoF), affine (6), similarity (4)
    ScorerKind scorer = ScorerKind::magsac;   ///< MAGSAC++ (sigma-consensus++) or MSAC
    SamplerKind sampler = SamplerKind::uniform;  ///< PROSAC assumes data ordered best first
    double threshold_px = 2.0;    ///< MAGSAC++: maximum threshold k * sigma_max; MSAC: inlier threshold (px), > 0
    double confidence = 0.999999; ///< in (0, 1)
    std::size_t max_iterations = 5000;  ///< >= 1
    std::uint64_t seed = 0;       ///< sampler seed (each fit restarts from it)
    int magsac_dof = 4;           ///< MAGSAC++ residual degrees of freedom, 2..6
    double magsac_max_threshold_px = 7.5;  ///< MAGSAC++ maximum threshold k * sigma_max (px); 0: threshold_px
    bool local_optimization = true;  ///< IRLS from every new best model
    int lo_iterations = 10;       ///< IRLS steps per local optimisation, >= 0
    int final_iterations = 20;    ///< IRLS steps of the final polish, >= 0
    bool sprt = true;             ///< SPRT early rejection of bad models (about 2x faster; off = exhaustive scoring)
    double sprt_delta = 0.01;     ///< SPRT: initial P(datum within the threshold of a bad model), (0, 1)
  };

  /// @throws geotrack::Error naming the first option out of range.
  static void validate(const Options& o) {
    if (!(o.threshold_px > 0)) throw make_error({"", 0, "threshold_px"}, "must be > 0", std::to_string(o.threshold_px));
    if (!(o.magsac_max_threshold_px >= 0))
      throw make_error({"", 0, "magsac_max_threshold_px"}, "must be >= 0", std::to_string(o.magsac_max_threshold_px));
    if (o.magsac_dof < 2 || o.magsac_dof > 6)
      throw make_error({"", 0, "magsac_dof"}, "must be in [2, 6]", std::to_string(o.magsac_dof));
    robust::validate(loop_options(o));
  }

  Fitter() : Fitter(Options{}) {}
  explicit Fitter(const Options& o) : options_(o) { validate(o); }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

  [[nodiscard]] Report fit(std::span<const Correspondence> c) {
    const auto t0 = std::chrono::steady_clock::now();
    Report r;
    switch (options_.model) {
      case ModelKind::projective: r = run(HomographyEstimator{}, c); break;
      case ModelKind::affine: r = run(AffineEstimator{}, c); break;
      case ModelKind::similarity: r = run(SimilarityEstimator{}, c); break;
    }
    r.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  static RansacOptions loop_options(const Options& o) {
    return {.confidence = o.confidence,
            .max_iterations = o.max_iterations,
            .local_optimization = o.local_optimization,
            .lo_iterations = o.lo_iterations,
            .final_iterations = o.final_iterations,
            .sprt = o.sprt,
            .sprt_delta = o.sprt_delta};
  }

  template <class TEstimator>
  Report run(TEstimator est, std::span<const Correspondence> c) {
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
    const double max_thr = (options_.magsac_max_threshold_px > 0 ? options_.magsac_max_threshold_px : options_.threshold_px) * nd.s;
    RansacResult<Homography> res;
    const auto go = [&](auto sampler) {
      if (options_.scorer == ScorerKind::magsac) {
        Ransac loop(loop_options(options_), est, sampler, MagsacScorer(max_thr, options_.magsac_dof, thr));
        res = loop.fit(norm_);
      } else {
        Ransac loop(loop_options(options_), est, sampler, MsacScorer(thr));
        res = loop.fit(norm_);
      }
    };
    if (options_.sampler == SamplerKind::prosac) go(ProsacSampler(options_.seed));
    else go(UniformSampler(options_.seed));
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

  Options options_;
  std::vector<Correspondence> norm_;
};
static_assert(RobustFitter<Fitter>);

}  // namespace geotrack::robust
