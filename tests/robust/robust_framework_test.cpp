// SPDX-License-Identifier: MIT
/// @file Tests of geotrack's robust framework: scorers, samplers, estimators (contract suite),
/// the generic loop and the Fitter on synthetic data with known outlier ratios and noise.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "geotrack/robust.hpp"

namespace gr = geotrack::robust;
using geotrack::Homography;
using geotrack::Status;
using geotrack::Vec2;

namespace {

Vec2 apply(const Homography& h, const Vec2& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1);
  return q.head<2>() / q.z();
}

/// Mean corner error of `est` against `truth` over a W x H image (px).
double corner_error(const Homography& truth, const Homography& est, double w = 1920, double h = 1080) {
  double e = 0;
  for (const Vec2& c : {Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)}) e += (apply(truth, c) - apply(est, c)).norm();
  return e / 4;
}

Homography truth_for(gr::ModelKind kind) {
  Homography h;
  switch (kind) {
    case gr::ModelKind::projective:
      h << 0.98, -0.09, 35, 0.07, 1.01, -20, 2e-5, -3e-5, 1;
      break;
    case gr::ModelKind::affine:
      h << 1.02, -0.08, 35, 0.11, 0.97, -20, 0, 0, 1;
      break;
    case gr::ModelKind::similarity: {
      const double s = 1.03, a = 0.2;
      h << s * std::cos(a), -s * std::sin(a), 35, s * std::sin(a), s * std::cos(a), -20, 0, 0, 1;
      break;
    }
  }
  return h;
}

/// n correspondences of `truth` with Gaussian noise sigma (px) on dst and a fraction of uniform outliers.
std::vector<gr::Correspondence> synth(const Homography& truth, std::size_t n, double outliers, double sigma,
                                      std::uint32_t seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> ux(0, 1920), uy(0, 1080), u01(0, 1);
  std::normal_distribution<double> nz(0, sigma);
  std::vector<gr::Correspondence> c(n);
  for (auto& x : c) {
    x.src = Vec2(ux(g), uy(g));
    if (u01(g) < outliers)
      x.dst = Vec2(ux(g), uy(g));
    else
      x.dst = apply(truth, x.src) + Vec2(nz(g), nz(g));
  }
  return c;
}

template <class E>
gr::ModelKind kind_of() {
  if constexpr (std::is_same_v<E, gr::HomographyEstimator>)
    return gr::ModelKind::projective;
  else if constexpr (std::is_same_v<E, gr::AffineEstimator>)
    return gr::ModelKind::affine;
  else
    return gr::ModelKind::similarity;
}

}  // namespace

// Explicit instantiations, so every member of the class templates compiles.
template class gr::Ransac<gr::HomographyEstimator, gr::UniformSampler, gr::MagsacScorer>;
template class gr::Ransac<gr::AffineEstimator, gr::ProsacSampler, gr::MsacScorer>;

TEST_CASE("robust: MAGSAC++ loss and weight shape") {
  for (int dof = 2; dof <= 6; ++dof) {
    CAPTURE(dof);
    const gr::MagsacScorer s(2.0, dof);
    CHECK(s.loss(0) == doctest::Approx(0).epsilon(1e-12));
    CHECK(s.loss(4.0) == 1.0);
    CHECK(s.loss(100.0) == 1.0);
    CHECK(s.weight(0) == doctest::Approx(1));
    CHECK(s.weight(4.0) == 0.0);
    double prev_l = -1, prev_w = 2;
    for (int i = 0; i <= 100; ++i) {
      const double r2 = 4.0 * i / 100.0 * 0.9999;
      CHECK(s.loss(r2) >= prev_l);
      CHECK(s.weight(r2) <= prev_w);
      prev_l = s.loss(r2);
      prev_w = s.weight(r2);
      // The table matches the closed form.
      CHECK(s.loss(r2) == doctest::Approx(gr::MagsacScorer::exact_loss(dof, r2 / 4.0)).epsilon(1e-5));
      CHECK(s.weight(r2) == doctest::Approx(gr::MagsacScorer::exact_weight(dof, r2 / 4.0)).epsilon(1e-4));
    }
    // loss'(r) is proportional to r * weight(r) (IRLS consistency of sigma-consensus++).
    const double h = 1e-6;
    std::vector<double> ratio;
    for (const double u : {0.1, 0.3, 0.5, 0.7}) {
      const double r = 2.0 * std::sqrt(u);
      const double d = (gr::MagsacScorer::exact_loss(dof, (r + h) * (r + h) / 4) -
                        gr::MagsacScorer::exact_loss(dof, (r - h) * (r - h) / 4)) /
                       (2 * h);
      ratio.push_back(d / (r * gr::MagsacScorer::exact_weight(dof, u)));
    }
    for (const double q : ratio) CHECK(q == doctest::Approx(ratio[0]).epsilon(1e-4));
  }
  CHECK_THROWS_AS(gr::MagsacScorer(0.0), geotrack::Error);
  CHECK_THROWS_AS(gr::MagsacScorer(1.0, 7), geotrack::Error);
  const gr::MsacScorer m(2.0);
  CHECK(m.loss(1.0) == doctest::Approx(0.25));
  CHECK(m.loss(9.0) == 1.0);
  CHECK(m.weight(3.9) == 1.0);
  CHECK(m.weight(4.0) == 0.0);
}

TEST_CASE("robust: samplers draw distinct in-range indices deterministically") {
  gr::UniformSampler u(7), u2(7);
  gr::ProsacSampler p(7);
  u.reset(10, 4);
  u2.reset(10, 4);
  p.reset(50, 4);
  std::array<std::size_t, 4> a{}, b{};
  for (int i = 0; i < 500; ++i) {
    u.sample(a);
    u2.sample(b);
    CHECK(a == b);
    CHECK(std::set<std::size_t>(a.begin(), a.end()).size() == 4);
    for (auto v : a) CHECK(v < 10);
    p.sample(b);
    CHECK(std::set<std::size_t>(b.begin(), b.end()).size() == 4);
    for (auto v : b) CHECK(v < 50);
    if (i == 0)
      for (auto v : b) CHECK(v < 4);  // PROSAC starts from the best-ranked points
  }
  u.reset(10, 4);
  std::array<std::size_t, 4> first{};
  u.sample(first);
  u2.reset(10, 4);
  u2.sample(b);
  CHECK(first == b);  // reset restarts the stream
}

TEST_CASE_TEMPLATE_DEFINE("robust: estimator contract", E, estimator_contract) {
  const E est;
  const Homography truth = truth_for(kind_of<E>());
  const auto clean = synth(truth, 200, 0.0, 0.0, 3);
  std::vector<std::size_t> s(E::kMinSampleSize);
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = i * 7;
  CHECK_FALSE(est.is_degenerate(clean, s));
  std::vector<Homography> models;
  est.fit_minimal(clean, s, models);
  REQUIRE(models.size() == 1);
  CHECK(corner_error(truth, models[0]) < 1e-6);
  for (const auto& c : clean) CHECK(est.squared_residual(models[0], c) < 1e-12);
  // Weighted refit on noisy data: unit weights = least squares, close to the truth.
  const auto noisy = synth(truth, 300, 0.0, 0.5, 4);
  std::vector<std::size_t> all(noisy.size());
  std::vector<double> w(noisy.size(), 1.0);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  Homography m;
  REQUIRE(est.fit_weighted(noisy, all, w, m));
  CHECK(corner_error(truth, m) < 0.3);
  // Zero weights leave a point out.
  auto spoiled = clean;
  spoiled[0].dst += Vec2(500, 500);
  std::vector<double> w0(spoiled.size(), 1.0);
  w0[0] = 0;
  std::vector<std::size_t> all2(spoiled.size());
  for (std::size_t i = 0; i < all2.size(); ++i) all2[i] = i;
  REQUIRE(est.fit_weighted(spoiled, all2, w0, m));
  CHECK(corner_error(truth, m) < 1e-6);
  // Degenerate sample: coincident / collinear points.
  std::vector<gr::Correspondence> line(E::kMinSampleSize);
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = {Vec2(i * 10.0, i * 5.0), Vec2(i * 10.0, i * 5.0)};
  if constexpr (std::is_same_v<E, gr::SimilarityEstimator>) line[1] = line[0];
  std::vector<std::size_t> ls(E::kMinSampleSize);
  for (std::size_t i = 0; i < ls.size(); ++i) ls[i] = i;
  CHECK(est.is_degenerate(line, ls));
}
TEST_CASE_TEMPLATE_INVOKE(estimator_contract, gr::HomographyEstimator, gr::AffineEstimator, gr::SimilarityEstimator);

TEST_CASE("robust: homography sample with an orientation flip is degenerate") {
  const gr::HomographyEstimator est;
  std::vector<gr::Correspondence> c = {
      {Vec2(0, 0), Vec2(0, 0)}, {Vec2(10, 0), Vec2(10, 0)}, {Vec2(10, 10), Vec2(0, 10)}, {Vec2(0, 10), Vec2(10, 10)}};
  const std::vector<std::size_t> s = {0, 1, 2, 3};
  CHECK(est.is_degenerate(c, s));
}

TEST_CASE("robust: Fitter recovers models with known outlier ratios and noise") {
  for (const auto kind : {gr::ModelKind::projective, gr::ModelKind::affine, gr::ModelKind::similarity}) {
    for (const auto scorer : {gr::ScorerKind::magsac, gr::ScorerKind::msac}) {
      for (const double outliers : {0.0, 0.3, 0.6}) {
        for (const auto sampler : {gr::SamplerKind::uniform, gr::SamplerKind::prosac}) {
          CAPTURE(static_cast<int>(kind));
          CAPTURE(static_cast<int>(scorer));
          CAPTURE(outliers);
          CAPTURE(static_cast<int>(sampler));
          const Homography truth = truth_for(kind);
          const auto c = synth(truth, 500, outliers, 0.5, 11);
          gr::Fitter f({.model = kind,
                        .scorer = scorer,
                        .sampler = sampler,
                        .threshold_px = 2.0,
                        .magsac_max_threshold_px = 3.0});
          const auto r = f.fit(c);
          REQUIRE(r.ok());
          CHECK(corner_error(truth, r.model) < 0.25);
          CHECK(r.inlier_mask.size() == c.size());
          CHECK(r.num_inliers >= static_cast<std::size_t>(0.8 * (1 - outliers) * 500));
          CHECK(r.iterations >= 1);
          if (kind != gr::ModelKind::projective) {
            CHECK(r.model(2, 0) == 0.0);
            CHECK(r.model(2, 1) == 0.0);
          }
        }
      }
    }
  }
}

TEST_CASE("robust: Fitter is deterministic and reports statuses") {
  const Homography truth = truth_for(gr::ModelKind::projective);
  const auto c = synth(truth, 400, 0.5, 1.0, 5);
  gr::Fitter a, b;
  const auto ra = a.fit(c), rb = b.fit(c), ra2 = a.fit(c);
  CHECK(ra.model == rb.model);
  CHECK(ra.model == ra2.model);
  CHECK(ra.inlier_mask == rb.inlier_mask);
  gr::Fitter other({.seed = 99});
  CHECK(corner_error(truth, other.fit(c).model) < 0.5);
  // Too few correspondences.
  const std::vector<gr::Correspondence> three(c.begin(), c.begin() + 3);
  CHECK(a.fit(three).status == Status::too_few_matches);
  CHECK(a.fit({}).status == Status::too_few_matches);
  // All points collinear: no non-degenerate sample, no model.
  std::vector<gr::Correspondence> line(50);
  for (std::size_t i = 0; i < line.size(); ++i) line[i] = {Vec2(i, 2.0 * i), Vec2(i + 1.0, 2.0 * i)};
  CHECK_FALSE(gr::Fitter({.ransac = {.max_iterations = 200}}).fit(line).ok());
  // Pure noise: whatever it returns, it does not crash and the mask has the right size.
  const auto noise = synth(truth, 100, 1.0, 0.0, 8);
  CHECK(a.fit(noise).inlier_mask.size() == 100);
  // Exhaustive scoring (no SPRT) finds the model too.
  gr::Fitter s({.ransac = {.sprt = false}});
  CHECK(corner_error(truth, s.fit(c).model) < 0.5);
}

TEST_CASE("robust: Fitter defaults and validation") {
  const gr::Fitter::Options o;
  CHECK(o.model == gr::ModelKind::projective);
  CHECK(o.scorer == gr::ScorerKind::magsac);
  CHECK(o.sampler == gr::SamplerKind::uniform);
  CHECK(o.threshold_px == 2.0);
  CHECK(o.ransac.confidence == 0.999999);
  CHECK(o.ransac.max_iterations == 5000);
  CHECK(o.ransac.min_iterations == 0);
  CHECK(o.seed == 0);
  CHECK(o.magsac_dof == 4);
  CHECK(o.ransac.local_optimization);
  CHECK(o.ransac.lo_iterations == 10);
  CHECK(o.ransac.final_iterations == 20);
  CHECK(o.ransac.sprt);
  CHECK(o.ransac.sprt_delta == 0.01);
  CHECK(o.ransac.sprt_epsilon == 0.1);
  // A designated initialiser of one loop option keeps the others' defaults.
  CHECK(gr::Fitter::Options{.ransac = {.max_iterations = 200}}.ransac.sprt);
  CHECK(o.magsac_max_threshold_px == 7.5);
  CHECK_THROWS_AS(gr::Fitter({.threshold_px = 0}), geotrack::Error);
  CHECK_THROWS_AS(gr::Fitter({.ransac = {.confidence = 1.0}}), geotrack::Error);
  CHECK_THROWS_AS(gr::Fitter({.ransac = {.max_iterations = 0}}), geotrack::Error);
  CHECK_THROWS_AS(gr::Fitter({.magsac_dof = 1}), geotrack::Error);
  CHECK_THROWS_AS(gr::Fitter({.ransac = {.lo_iterations = -1}}), geotrack::Error);
  CHECK(gr::required_iterations(0.5, 4, 0.99, 5000) == 72);
  CHECK(gr::required_iterations(1.0, 4, 0.99, 5000) == 1);
  CHECK(gr::required_iterations(0.0, 4, 0.99, 5000) == 5000);
}

// ---- Contract suites: one templated suite per concept, run over every shipped policy. ----

namespace {
/// PROSAC grows its sampling prefix to the whole set over `max_samples` draws (uniform after):
/// 500 here, so that the 2000 draws below reach every datum.
template <class S>
S make_sampler(std::uint64_t seed) {
  if constexpr (std::is_same_v<S, gr::ProsacSampler>)
    return S(seed, 500);
  else
    return S(seed);
}
template <class S>
S make_scorer(double threshold) {
  if constexpr (std::is_same_v<S, gr::MagsacScorer>)
    return S(threshold, 4, threshold / 2);
  else
    return S(threshold);
}
}  // namespace

TEST_CASE_TEMPLATE_DEFINE("robust: Sampler contract", S, sampler_contract) {
  static_assert(gr::Sampler<S>);
  for (const std::size_t n : {4, 5, 37, 500}) {
    CAPTURE(n);
    S a = make_sampler<S>(11), b = make_sampler<S>(11);
    a.reset(n, 4);
    b.reset(n, 4);
    std::array<std::size_t, 4> x{}, y{};
    std::set<std::size_t> seen;
    for (int i = 0; i < 2000; ++i) {
      a.sample(x);
      b.sample(y);
      REQUIRE(x == y);                                                 // deterministic for a seed
      REQUIRE(std::set<std::size_t>(x.begin(), x.end()).size() == 4);  // distinct
      for (const auto v : x) REQUIRE(v < n);                           // in range
      seen.insert(x.begin(), x.end());
    }
    CHECK(seen.size() == n);  // every datum is eventually drawn (PROSAC: after max_samples)
    a.reset(n, 4);
    std::array<std::size_t, 4> again{};
    a.sample(again);
    b.reset(n, 4);
    b.sample(y);
    CHECK(again == y);  // reset restarts the stream
  }
}
TEST_CASE_TEMPLATE_INVOKE(sampler_contract, gr::UniformSampler, gr::ProsacSampler);

TEST_CASE_TEMPLATE_DEFINE("robust: Scorer contract", S, scorer_contract) {
  static_assert(gr::Scorer<S>);
  const S s = make_scorer<S>(3.0);
  const double t2 = s.squared_threshold();
  CHECK(t2 > 0);
  CHECK(s.loss(0.0) == doctest::Approx(0.0));
  CHECK(s.weight(0.0) == doctest::Approx(1.0));
  double prev_loss = -1, prev_weight = 2;
  for (double r2 = 0; r2 <= 20; r2 += 0.01) {
    const double l = s.loss(r2), w = s.weight(r2);
    REQUIRE(std::isfinite(l));
    REQUIRE((l >= 0 && l <= 1 + 1e-12));
    REQUIRE((w >= 0 && w <= 1 + 1e-12));
    REQUIRE(l >= prev_loss - 1e-12);    // a larger residual never scores better
    REQUIRE(w <= prev_weight + 1e-12);  // nor weighs more
    prev_loss = l, prev_weight = w;
  }
  CHECK(s.loss(1e6) == doctest::Approx(1.0));  // outliers cost a bounded 1
  CHECK(s.weight(1e6) == 0.0);
}
TEST_CASE_TEMPLATE_INVOKE(scorer_contract, gr::MsacScorer, gr::MagsacScorer);

TEST_CASE("robust: SPRT with an adaptive delta still finds the model deterministically") {
  const Homography truth = truth_for(gr::ModelKind::projective);
  const auto c = synth(truth, 600, 0.6, 0.5, 21);
  gr::Fitter fixed({.ransac = {.sprt_adaptive_delta = false}});
  gr::Fitter adaptive({.ransac = {.sprt_adaptive_delta = true}});
  const auto rf = fixed.fit(c), ra = adaptive.fit(c), ra2 = adaptive.fit(c);
  REQUIRE(rf.ok());
  REQUIRE(ra.ok());
  CHECK(corner_error(truth, rf.model) < 0.5);
  CHECK(corner_error(truth, ra.model) < 0.5);
  CHECK(ra.model == ra2.model);
}
