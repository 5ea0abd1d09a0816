// SPDX-License-Identifier: MIT
/// @file Tests of sweep specifications: the reference's simple benchmark expands to its RUNS.json,
/// per-detector values resolve, and malformed files give clear errors.
#include <doctest/doctest.h>

#include <string>

#include "geotrack/campaign/spec.hpp"
#include "geotrack/core/text.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::campaign;

namespace {
std::string error_of(const std::string& text) {
  try {
    (void)expand_spec(Json::parse(text), "s.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("a small spec expands last key fastest with per-detector values resolved") {
  const auto combos = expand_spec(Json::parse(R"({"N": [5], "seed": [3], "detector_name": ["orb", "sift"],
      "filter_ratio": [0.5, 0.9], "ransac_epipolar_threshold": [{"orb": 2.0, "sift": 3}]})"));
  REQUIRE(combos.size() == 4);
  CHECK(combos[0].run == 1);
  CHECK(combos[0].reg.detector_name == "orb");
  CHECK(combos[0].reg.filter_ratio == 0.5);
  CHECK(combos[1].reg.filter_ratio == 0.9);
  CHECK(combos[2].reg.detector_name == "sift");
  CHECK(combos[2].reg.ransac_epipolar_threshold == 3.0);
  CHECK(combos[0].reg.ransac_epipolar_threshold == 2.0);
  CHECK(combos[3].trials == 5);
  CHECK(combos[3].seed == 3);
  CHECK(!combos[0].params.contains("N"));
  CHECK(combos[2].params["ransac_epipolar_threshold"] == 3);
  // defaults for keys the spec does not name are the paper's
  CHECK(combos[0].reg.max_features == 2000);
  CHECK(combos[0].reg.ransac_method == 38);
}

TEST_CASE("the simple benchmark expands to the authors' RUNS.json") {
  GEOTRACK_REQUIRE_DATA("stabilo-optimize-results/simple_benchmark.json");
  const auto combos = load_spec(test::data_path("stabilo-optimize-results/simple_benchmark.json"));
  REQUIRE(combos.size() == 60);
  const Json runs = Json::parse(io::read_file(test::data_path("stabilo-optimize-results/RUNS.json")))["run_number"];
  REQUIRE(runs.size() == 60);
  for (const auto& c : combos) {
    const Json& want = runs[std::to_string(c.run)];
    for (const auto& [k, v] : c.params.items()) CHECK_MESSAGE(want[k] == v, "run ", c.run, " key ", k);
    CHECK(want["N"] == c.trials);
    CHECK(want["seed"] == c.seed);
  }
  CHECK(combos[8].reg.detector_name == "orb");  // run 9: the paper's ORB setting
  CHECK(combos[8].reg.filter_ratio == 0.9);
  CHECK(combos[8].reg.ransac_epipolar_threshold == 2.0);
  CHECK(combos[59].reg.detector_name == "akaze");
  CHECK(combos[59].reg.ransac_epipolar_threshold == 2.5);
}

TEST_CASE("malformed specs give errors naming the file field and value") {
  CHECK(error_of("[1, 2]").find("must be a JSON object") != std::string::npos);
  CHECK(error_of(R"({"detector": ["orb"]})").find("field 'detector': unknown parameter") != std::string::npos);
  CHECK(error_of(R"({"max_features": 2000})").find("non-empty list") != std::string::npos);
  CHECK(error_of(R"({"max_features": []})").find("non-empty list") != std::string::npos);
  CHECK(error_of(R"({"detector_name": ["surf"]})").find("unknown detector") != std::string::npos);
  CHECK(error_of(R"({"detector_name": ["surf"]})").find("\"surf\"") != std::string::npos);
  CHECK(error_of(R"({"filter_ratio": [1.5]})").find("must be in (0, 1]") != std::string::npos);
  CHECK(error_of(R"({"max_features": ["many"]})").find("expected an integer") != std::string::npos);
  CHECK(error_of(R"({"clahe": [1]})").find("expected true or false") != std::string::npos);
  CHECK(error_of(R"({"gpu": [true]})").find("GPU") != std::string::npos);
  const std::string per = error_of(R"({"detector_name": ["orb", "kaze"], "ransac_epipolar_threshold": [{"orb": 2}]})");
  CHECK(per.find("lack detector 'kaze'") != std::string::npos);
  CHECK(per.find("s.json") == 0);
  test::TempDir dir;
  io::write_file_atomic(dir / "bad.json", "{\"N\": [100],\n \"seed\": [0,]}\n");
  try {
    (void)load_spec(dir / "bad.json");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("bad.json: malformed JSON") != std::string::npos);
  }
  CHECK_THROWS_AS((void)load_spec(dir / "missing.json"), Error);
}
