// SPDX-License-Identifier: MIT
/// @file The robust::RobustFitter contract, run over both shipped fitters (OpenCV's and
/// geotrack's): each model family recovered from noisy data with outliers, the minimal sample
/// size, the inlier mask, determinism and statuses for degenerate input.
#include <doctest/doctest.h>

#include <vector>

#include "geotrack/core/homography.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/robust/fitter.hpp"
#include "geotrack/robust/opencv_fitter.hpp"

using namespace geotrack;
using robust::Correspondence;
using robust::ModelKind;

namespace {

Homography truth_for(ModelKind kind) {
  Homography h;
  switch (kind) {
    case ModelKind::projective:
      h << 0.98, -0.09, 35, 0.07, 1.01, -20, 2e-5, -3e-5, 1;
      break;
    case ModelKind::affine:
      h << 1.02, -0.08, 35, 0.11, 0.97, -20, 0, 0, 1;
      break;
    case ModelKind::similarity:
      h << 1.03 * 0.98007, -1.03 * 0.19867, 35, 1.03 * 0.19867, 1.03 * 0.98007, -20, 0, 0, 1;
      break;
  }
  return h;
}

std::vector<Correspondence> synthetic(const Homography& dst_from_src, int n, double outlier_fraction,
                                      std::uint32_t seed) {
  Rng rng(seed);
  std::vector<Correspondence> c;
  for (int i = 0; i < n; ++i) {
    const Vec2 s(rng.uniform(0, 1920), rng.uniform(0, 1080));
    Vec2 d = apply(dst_from_src, s).point;
    if (rng.uniform01() < outlier_fraction)
      d = Vec2(rng.uniform(0, 1920), rng.uniform(0, 1080));
    else
      d += Vec2(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    c.push_back({s, d});
  }
  return c;
}

double max_corner_diff(const Homography& a, const Homography& b) {
  double m = 0;
  for (const Vec2& c : {Vec2(0, 0), Vec2(1920, 0), Vec2(1920, 1080), Vec2(0, 1080)})
    m = std::max(m, (apply(a, c).point - apply(b, c).point).norm());
  return m;
}

/// The fitter of each model with its usual robust method (OpenCV: MAGSAC++ where OpenCV has it
/// for the model, RANSAC for the similarity).
template <class F>
F make_fitter(ModelKind m) {
  if constexpr (std::is_same_v<F, robust::OpenCvFitter>)
    return F(
        {.model = m, .method = m == ModelKind::similarity ? robust::method::kRansac : robust::method::kUsacMagsac});
  else
    return F({.model = m});
}

}  // namespace

TEST_CASE_TEMPLATE_DEFINE("robust: RobustFitter contract", F, fitter_contract) {
  static_assert(robust::RobustFitter<F>);
  static_assert(robust::MinimalSampleAware<F>);
  for (const ModelKind m : {ModelKind::projective, ModelKind::affine, ModelKind::similarity}) {
    CAPTURE(static_cast<int>(m));
    F f = make_fitter<F>(m);
    CHECK(robust::min_correspondences(f) == robust::min_sample_size(m));
    const Homography truth = truth_for(m);
    const auto c = synthetic(truth, 400, 0.4, 5);
    const robust::Report r = f.fit(c);
    REQUIRE(r.status == Status::ok);
    CHECK(max_corner_diff(truth, r.model) < 1.0);
    REQUIRE(r.inlier_mask.size() == c.size());
    std::size_t counted = 0;
    for (const auto v : r.inlier_mask) counted += v != 0;
    CHECK(counted == r.num_inliers);
    CHECK(r.num_inliers > 200);  // ~60 % inliers
    CHECK(r.fit_ms >= 0);
    // Deterministic: the same input gives the same model.
    CHECK(f.fit(c).model == r.model);
    // Below the minimal sample: too_few_matches, with a mask of the input's size.
    const std::span<const Correspondence> few = std::span(c).first(robust::min_sample_size(m) - 1);
    const robust::Report rf = f.fit(few);
    CHECK(rf.status == Status::too_few_matches);
    CHECK(rf.inlier_mask.size() == few.size());
    // Degenerate data: every point on one line -> a status, never a crash or a non-finite model.
    std::vector<Correspondence> line(60);
    for (std::size_t i = 0; i < line.size(); ++i) line[i] = {Vec2(10.0 * i, 5.0 * i), Vec2(10.0 * i + 3, 5.0 * i)};
    const robust::Report rl = f.fit(line);
    CHECK((rl.status != Status::ok || rl.model.allFinite()));
    CHECK(rl.inlier_mask.size() == line.size());
  }
}
TEST_CASE_TEMPLATE_INVOKE(fitter_contract, robust::OpenCvFitter, robust::Fitter);
