// SPDX-License-Identifier: MIT
/// @file Pins every default of the registration options to the paper's values, and checks the
/// validation and the runtime configuration parser.
#include <doctest/doctest.h>

#include <string>

#include "geotrack/registration.hpp"

using namespace geotrack;
using namespace geotrack::registration;

TEST_CASE("registrar options default to the paper optimum") {
  const RegistrarOptions o;
  CHECK(o.max_features == 2000);
  CHECK(o.ref_multiplier == 2.0);
  CHECK(o.reference_features() == 4000);
  CHECK(o.filter.kind == matching::FilterKind::ratio);
  CHECK(o.filter.ratio == 0.9);
  CHECK(o.downsample == 0.5);
  CHECK(o.use_masks);
  CHECK(o.mask_margin == 0.15);
  CHECK_FALSE(o.clahe);
  CHECK(o.clahe_clip_limit == 1.0);
  CHECK(o.clahe_tile == 8);
  CHECK_FALSE(o.benchmark_mode);
  CHECK_FALSE(o.allow_size_mismatch);
  CHECK(o.warn_good_matches == 20);
  CHECK(o.warn_inliers == 10);
  CHECK_NOTHROW(validate(o));
}

TEST_CASE("fitter and matcher options default to the paper optimum") {
  const robust::OpenCvFitter::Options f;
  CHECK(f.model == robust::ModelKind::projective);
  CHECK(f.method == 38);
  CHECK(f.threshold_px == 2.0);
  CHECK(f.confidence == 0.999999);
  CHECK(f.max_iterations == 5000);
  CHECK(f.refine_iterations == 10);
  const matching::FlannMatcher::Options m;
  CHECK(m.lsh_table_number == 6);
  CHECK(m.lsh_key_size == 12);
  CHECK(m.lsh_multi_probe_level == 1);
  CHECK(m.checks == 100);
  CHECK(m.lsh_seed == std::optional<std::uint64_t>(0));
  const features::Sift::Options s;
  CHECK_FALSE(s.enable_precise_upscale);
  const features::ThresholdOptions t;
  CHECK_FALSE(t.threshold.has_value());
  CHECK(t.use_model);
  CHECK(t.masked);
  CHECK_FALSE(t.clahe);
}

TEST_CASE("runtime configuration defaults to the paper optimum") {
  const RegistrationConfig c;
  CHECK(c.detector == DetectorKind::orb);
  CHECK(c.matcher == MatcherKind::bf);
  CHECK(c.filter == matching::FilterKind::ratio);
  CHECK(c.ratio == 0.9);
  CHECK(c.model == robust::ModelKind::projective);
  CHECK(c.method == 38);
  CHECK(c.threshold_px == 2.0);
  CHECK(c.confidence == 0.999999);
  CHECK(c.max_iterations == 5000);
  CHECK(c.max_features == 2000);
  CHECK(c.ref_multiplier == 2.0);
  CHECK(c.downsample == 0.5);
  CHECK_FALSE(c.clahe);
  CHECK(c.mask);
  CHECK(c.mask_margin == 0.15);
  CHECK_FALSE(c.benchmark_mode);
  CHECK_FALSE(c.sift_precise_upscale);
  CHECK_FALSE(c.detector_threshold.has_value());
  // The configuration maps onto the templated path's options unchanged.
  const RegistrarOptions o = registrar_options(c);
  CHECK(o.max_features == RegistrarOptions{}.max_features);
  CHECK(o.reference_features() == 4000);
  CHECK(o.filter.ratio == 0.9);
  const auto f = fitter_options(c);
  CHECK(f.method == robust::OpenCvFitter::Options{}.method);
  CHECK(f.threshold_px == 2.0);
}

TEST_CASE("K_ref rounds half to even like Python") {
  RegistrarOptions o;
  o.max_features = 5;
  o.ref_multiplier = 0.5;  // 2.5 -> 2
  CHECK(o.reference_features() == 2);
  o.max_features = 7;  // 3.5 -> 4
  CHECK(o.reference_features() == 4);
  o.max_features = 1000;
  o.ref_multiplier = 1.5;
  CHECK(o.reference_features() == 1500);
}

TEST_CASE("invalid registrar options throw naming field and value") {
  const auto message = [](RegistrarOptions o) {
    try {
      validate(o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  RegistrarOptions o;
  o.max_features = 0;
  CHECK(message(o).find("max_features") != std::string::npos);
  o = {};
  o.downsample = 1.5;
  CHECK(message(o).find("downsample") != std::string::npos);
  CHECK(message(o).find("1.5") != std::string::npos);
  o = {};
  o.filter.ratio = 0;
  CHECK(message(o).find("ratio") != std::string::npos);
  o = {};
  o.mask_margin = -0.1;
  CHECK(message(o).find("mask_margin") != std::string::npos);
  CHECK_THROWS_AS(PaperRegistrar(RegistrarOptions{.max_features = -1}), Error);
}

TEST_CASE("configuration keys parse with located errors") {
  RegistrationConfig c;
  set_config_value(c, "detector", "sift");
  set_config_value(c, "matcher", "flann");
  set_config_value(c, "filter", "distance");
  set_config_value(c, "ratio", "0.7");
  set_config_value(c, "method", "8");
  set_config_value(c, "threshold", "3.5");
  set_config_value(c, "max_features", "1500.0");
  set_config_value(c, "downsample", "1");
  set_config_value(c, "ref_multiplier", "1.5");
  set_config_value(c, "clahe", "true");
  set_config_value(c, "mask", "false");
  CHECK(c.detector == DetectorKind::sift);
  CHECK(c.matcher == MatcherKind::flann);
  CHECK(c.filter == matching::FilterKind::distance);
  CHECK(c.ratio == 0.7);
  CHECK(c.method == 8);
  CHECK(c.threshold_px == 3.5);
  CHECK(c.max_features == 1500);
  CHECK(c.downsample == 1.0);
  CHECK(c.ref_multiplier == 1.5);
  CHECK(c.clahe);
  CHECK_FALSE(c.mask);
  try {
    set_config_value(c, "detector", "surf", {"params.json", 3, ""});
    FAIL("no error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK(m.find("params.json:3") != std::string::npos);
    CHECK(m.find("detector") != std::string::npos);
    CHECK(m.find("surf") != std::string::npos);
  }
  CHECK_THROWS_AS(set_config_value(c, "no_such_key", "1"), Error);
  CHECK_THROWS_AS(set_config_value(c, "ratio", "abc"), Error);
  CHECK_THROWS_AS(set_config_value(c, "max_features", "12.5"), Error);
  CHECK_THROWS_AS(set_config_value(c, "clahe", "maybe"), Error);
}

TEST_CASE("stabilo-optimize parameter names apply directly") {
  // The parameters of the authors' run 9 (stabilo-optimize-results/0000009.json).
  const std::pair<const char*, const char*> run9[] = {{"detector_name", "orb"},
                                                      {"matcher_name", "bf"},
                                                      {"filter_type", "ratio"},
                                                      {"transformation_type", "projective"},
                                                      {"clahe", "False"},
                                                      {"downsample_ratio", "0.5"},
                                                      {"max_features", "2000"},
                                                      {"ref_multiplier", "2.0"},
                                                      {"mask_use", "True"},
                                                      {"filter_ratio", "0.9"},
                                                      {"ransac_method", "38"},
                                                      {"ransac_epipolar_threshold", "2.0"},
                                                      {"ransac_max_iter", "5000"},
                                                      {"ransac_confidence", "0.999999"},
                                                      {"gpu", "False"}};
  RegistrationConfig c;
  c.max_features = 1;
  c.mask = false;
  for (const auto& [k, v] : run9) set_config_value(c, k, v);
  const RegistrationConfig d;
  CHECK(c.detector == d.detector);
  CHECK(c.max_features == d.max_features);
  CHECK(c.mask == d.mask);
  CHECK(c.model == d.model);
  CHECK(c.confidence == d.confidence);
  CHECK(c.max_iterations == d.max_iterations);
  set_config_value(c, "transformation_type", "affine");
  CHECK(c.model == robust::ModelKind::similarity);
  CHECK_THROWS_WITH_AS(set_config_value(c, "gpu", "true"), doctest::Contains("GPU"), Error);
}

TEST_CASE("make_registrar builds every detector and matcher and refuses bad methods") {
  for (const char* d : {"orb", "sift", "rsift", "brisk", "kaze", "akaze"})
    for (const char* m : {"bf", "flann"}) {
      RegistrationConfig c;
      set_config_value(c, "detector", d);
      set_config_value(c, "matcher", m);
      CHECK_NOTHROW((void)make_registrar(c));
    }
  RegistrationConfig c;
  c.method = 34;
  CHECK_THROWS_WITH_AS((void)make_registrar(c), doctest::Contains("34"), Error);
  c = {};
  c.model = robust::ModelKind::similarity;
  CHECK_THROWS_WITH_AS((void)make_registrar(c), doctest::Contains("similarity"), Error);
  c.method = 8;
  CHECK_NOTHROW((void)make_registrar(c));
  c = {};
  c.sift_precise_upscale = true;
  c.detector = DetectorKind::sift;
  if (!features::kHasSiftPreciseUpscale) {
    CHECK_THROWS_WITH_AS((void)make_registrar(c), doctest::Contains("OpenCV >= 4.8"), Error);
  }
}
