// SPDX-License-Identifier: MIT
/// @file app::synthesize and app::run_sweep called from C++ write the program's bytes (`geotrack
/// synth`, `geotrack sweep`: every file but the sweep's timings), and their configurations'
/// errors name the key and the value.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "cli_support.hpp"
#include "error_of.hpp"
#include "geotrack/app/sweep.hpp"
#include "geotrack/app/synth.hpp"

using namespace geotrack;
using geotrack::test::error_of;

TEST_CASE("app: synthesize writes the bytes geotrack synth writes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  const std::filesystem::path scene = test::data_path("songdo-scenes/00003.jpg");
  REQUIRE(test::run_geotrack("-q synth --scene '" + scene.string() + "' --out '" + (dir / "cli").string() +
                                 "' --seconds 1 --size 320x180 --seed 4 --det-miss 0.05 --photo-gain 0.01",
                             dir / "s.log") == 0);
  app::SynthConfig c;
  c.seconds = 1, c.size = app::parse_frame_size("320x180"), c.seed = 4, c.det_miss = 0.05, c.photo_gain = 0.01;
  const app::SynthResult r = app::synthesize(scene, dir / "lib", c);
  CHECK(r.report.frames == 29);
  CHECK(r.summary["frame_w"] == 320);
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "cli"))
    if (e.is_regular_file()) {
      const auto rel = std::filesystem::relative(e.path(), dir / "cli");
      CAPTURE(rel.string());
      CHECK(test::slurp(dir / "lib" / rel) == test::slurp(e.path()));
    }
}

TEST_CASE("app: the synth and sweep configurations' errors name the key and the value") {
  app::SynthConfig s;
  s.seconds = 0;
  CHECK(error_of([&] { app::validate(s); }).find("seconds") != std::string::npos);
  s = {};
  s.size = {10, 10};
  CHECK(error_of([&] { app::validate(s); }).find("10x10") != std::string::npos);
  s = {};
  s.codec = "h264x";
  CHECK(error_of([&] { app::validate(s); }).find("'codec'") != std::string::npos);
  s = {};
  s.camera = "nosuchcam";
  CHECK(error_of([&] { app::validate(s); }).find("nosuchcam") != std::string::npos);
  CHECK(error_of([] { (void)app::parse_frame_size("12by7"); }).find("12by7") != std::string::npos);

  app::SweepConfig w;
  CHECK_NOTHROW(app::validate(w));
  w.runs = "1-x";
  const std::string e = error_of([&] { app::validate(w); });
  CHECK(e.find("runs") != std::string::npos);
  CHECK(e.find("x") != std::string::npos);
  w = {};
  w.hea_eps = {1, -2};
  CHECK(error_of([&] { app::validate(w); }).find("hea_eps") != std::string::npos);
  w = {};
  w.threads = 0;
  CHECK(error_of([&] { app::validate(w); }).find("threads") != std::string::npos);
  CHECK(app::parse_run_ranges("9, 1-10,31") == std::vector<std::pair<int, int>>{{9, 9}, {1, 10}, {31, 31}});
  CHECK(app::parse_campaign_policies("opencv") == campaign::CampaignPolicies::opencv);
  CHECK(error_of([] { (void)app::parse_trial_image("gray"); }).find("gray") != std::string::npos);
  CHECK(campaign::to_string(campaign::CampaignPolicies::exact_fast) == "exact-fast");
}

TEST_CASE("app: run_sweep writes what geotrack sweep writes but for the timings") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  const std::filesystem::path spec = dir / "spec.json", scenes = test::data_path("songdo-scenes");
  { std::ofstream(spec) << R"({"N": [1], "seed": [0], "detector_name": ["orb"], "max_features": [300, 600]})"; }
  REQUIRE(test::run_geotrack("-q sweep '" + spec.string() + "' --scenes '" + scenes.string() + "' --out '" +
                                 (dir / "cli").string() + "' --no-plot --runs 2",
                             dir / "s.log") == 0);
  app::SweepConfig c;
  c.no_plot = true, c.runs = "2", c.threads = 2;
  const app::SweepResult r = app::run_sweep(spec, scenes, dir / "lib", c);
  CHECK(r.selected == 1);
  CHECK(r.report.computed == 1);
  CHECK_FALSE(r.plotted);
  const auto a = app::numbered_results(campaign::read_result_set(dir / "cli"));
  const auto b = app::numbered_results(campaign::read_result_set(dir / "lib"));
  REQUIRE(a.size() == 1);
  REQUIRE(b.size() == 1);
  CHECK(a[0].first == 2);
  CHECK(b[0].first == 2);
  CHECK(a[0].second.params == b[0].second.params);
  REQUIRE(a[0].second.scenes.size() == b[0].second.scenes.size());
  for (std::size_t i = 0; i < a[0].second.scenes.size(); ++i)
    CHECK(a[0].second.scenes[i].mean_corner_error == b[0].second.scenes[i].mean_corner_error);
  // the comparison of a set with itself agrees on every trial
  const std::string table = app::compare_sweeps(dir / "lib", dir / "cli", {1.0});
  CHECK(table.find("3/3; 3/3") != std::string::npos);
}
