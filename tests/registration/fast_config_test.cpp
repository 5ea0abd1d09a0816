// SPDX-License-Identifier: MIT
/// @file The fast policies chosen at run time (matcher simd, estimator geotrack) register a real
/// warped scene like the OpenCV policies, and invalid combinations are refused.
#include <doctest/doctest.h>

#include "geotrack/registration/make_registrar.hpp"
#include "registration_scenes.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("make_registrar builds the fast policy set from a runtime configuration") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  const auto scene = test::load_scene(test::data_path("songdo-scenes"), "00972");
  Rng rng(11);
  const auto warp = test::make_warp(scene, test::random_homography(rng, scene.image.cols, scene.image.rows));
  registration::RegistrationConfig c;
  registration::set_config_value(c, "matcher", "simd");
  registration::set_config_value(c, "estimator", "geotrack");
  auto fast = registration::make_registrar(c);
  auto paper = registration::make_registrar({});
  (void)fast.set_reference(scene.image, scene.boxes);
  (void)paper.set_reference(scene.image, scene.boxes);
  const auto rf = fast.register_frame(warp.image, warp.boxes);
  const auto rp = paper.register_frame(warp.image, warp.boxes);
  REQUIRE(rf.ok());
  REQUIRE(rp.ok());
  CHECK(rf.good_matches == rp.good_matches);  // the SIMD matcher keeps exactly BF's ratio-test matches
  const Homography truth = invert(warp.cur_from_ref).matrix;
  double err = 0;
  for (const Vec2& p : {Vec2(0, 0), Vec2(3840, 0), Vec2(3840, 2160), Vec2(0, 2160)})
    err += (apply(rf.ref_from_cur, p).point - apply(truth, p).point).norm() / 4;
  CHECK(err < 1.0);
}

TEST_CASE("The simd matcher is refused for float descriptors and unknown estimators are errors") {
  registration::RegistrationConfig c;
  registration::set_config_value(c, "detector", "sift");
  registration::set_config_value(c, "matcher", "simd");
  CHECK_THROWS_WITH_AS((void)registration::make_registrar(c), doctest::Contains("binary descriptors"), Error);
  CHECK_THROWS_WITH_AS(registration::set_config_value(c, "estimator", "ransac", {"cfg.yaml", 4, ""}),
                       doctest::Contains("cfg.yaml:4: field 'estimator'"), Error);
}
