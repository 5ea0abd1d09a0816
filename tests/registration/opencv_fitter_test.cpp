// SPDX-License-Identifier: MIT
/// @file robust::OpenCvFitter: every method code the reference accepts for homographies, the
/// affine and similarity models with the codes OpenCV 4.6 supports, clear refusals, statuses.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "geotrack/core/homography.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/robust/opencv_fitter.hpp"

using namespace geotrack;
using robust::Correspondence;
using robust::ModelKind;
using robust::OpenCvFitter;

namespace {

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

}  // namespace

TEST_CASE("every accepted legacy method code fits a homography") {
  Homography h;
  h << 1.02, 0.03, 12, -0.02, 0.99, -7, 1e-5, -2e-5, 1;
  const auto c = synthetic(h, 400, 0.3, 7);
  for (int code : {4, 8, 16, 32, 33, 35, 36, 37, 38}) {
    INFO("method " << code);
    const OpenCvFitter f({.method = code});
    const robust::Report r = f.fit(c);
    REQUIRE(r.ok());
    CHECK(r.inlier_mask.size() == c.size());
    CHECK(r.num_inliers > 200);
    CHECK(max_corner_diff(r.model, h) < 1.5);
    CHECK(r.model(2, 2) == doctest::Approx(1.0));
  }
}

TEST_CASE("method 34 and unknown codes are refused with a clear error") {
  for (ModelKind m : {ModelKind::projective, ModelKind::affine, ModelKind::similarity}) {
    try {
      OpenCvFitter f({.model = m, .method = 34});
      FAIL("34 accepted");
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find("34") != std::string::npos);
      CHECK(std::string(e.what()).find("fundamental") != std::string::npos);
    }
  }
  CHECK_THROWS_WITH_AS(OpenCvFitter({.method = 0}), doctest::Contains("method"), Error);
  CHECK_THROWS_WITH_AS(OpenCvFitter({.method = 99}), doctest::Contains("99"), Error);
  CHECK_THROWS_WITH_AS(OpenCvFitter({.threshold_px = 0}), doctest::Contains("threshold_px"), Error);
  CHECK_THROWS_WITH_AS(OpenCvFitter({.confidence = 1.0}), doctest::Contains("confidence"), Error);
  CHECK_THROWS_WITH_AS(OpenCvFitter({.max_iterations = 0}), doctest::Contains("max_iterations"), Error);
}

TEST_CASE("affine model works with LMEDS RANSAC and the USAC codes") {
  Homography a = Homography::Identity();
  a.topRows<2>() << 1.01, 0.05, 20, -0.04, 0.98, -11;
  const auto c = synthetic(a, 300, 0.25, 3);
  for (int code : {4, 8, 32, 33, 35, 36, 37, 38}) {
    INFO("method " << code);
    const robust::Report r = OpenCvFitter({.model = ModelKind::affine, .method = code}).fit(c);
    REQUIRE(r.ok());
    CHECK(r.model(2, 0) == 0);
    CHECK(r.model(2, 1) == 0);
    CHECK(r.model(2, 2) == 1);
    CHECK(max_corner_diff(r.model, a) < 1.0);
  }
  CHECK_THROWS_WITH_AS(OpenCvFitter({.model = ModelKind::affine, .method = 16}), doctest::Contains("affine"), Error);
}

TEST_CASE("similarity model works with LMEDS and RANSAC and refuses the USAC codes") {
  Homography s = Homography::Identity();
  const double k = 1.03, t = 0.05;
  s.topRows<2>() << k * std::cos(t), -k * std::sin(t), 15, k * std::sin(t), k * std::cos(t), 8;
  const auto c = synthetic(s, 300, 0.25, 5);
  for (int code : {4, 8}) {
    const robust::Report r = OpenCvFitter({.model = ModelKind::similarity, .method = code}).fit(c);
    REQUIRE(r.ok());
    CHECK(max_corner_diff(r.model, s) < 1.0);
  }
  for (int code : {16, 32, 33, 35, 36, 37, 38}) {
    INFO("method " << code);
    CHECK_THROWS_WITH_AS(OpenCvFitter({.model = ModelKind::similarity, .method = code}),
                         doctest::Contains("similarity"), Error);
  }
}

TEST_CASE("degenerate correspondences give statuses not crashes") {
  const OpenCvFitter f;
  CHECK(f.fit({}).status == Status::too_few_matches);
  std::vector<Correspondence> three{{{0, 0}, {1, 1}}, {{10, 0}, {11, 1}}, {{0, 10}, {1, 11}}};
  CHECK(f.fit(three).status == Status::too_few_matches);
  CHECK(OpenCvFitter({.model = ModelKind::affine}).fit(std::span(three).first(2)).status == Status::too_few_matches);
  // Collinear or all-identical points: no valid model.
  std::vector<Correspondence> line, same;
  for (int i = 0; i < 50; ++i) {
    line.push_back({{double(i), 2.0 * i}, {double(i) + 1, 2.0 * i}});
    same.push_back({{5, 5}, {6, 6}});
  }
  for (int code : {4, 8, 16, 38}) {
    const OpenCvFitter g({.method = code});
    CHECK_FALSE(g.fit(same).ok());
    const auto r = g.fit(line);
    CHECK(r.inlier_mask.size() == line.size());
  }
}
