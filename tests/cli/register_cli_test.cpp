// SPDX-License-Identifier: MIT
/// @file `geotrack register` end to end (skipped when the program is not built): JSON keys,
/// errors naming the file, line and value.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

#include "cli_support.hpp"

namespace {

struct Run {
  int rc = -1;
  std::string out;
};

/// `geotrack register ARGS` with stdout and stderr captured.
Run run(const std::string& args) {
  static geotrack::test::TempDir logs;
  static int n = 0;
  const auto log = logs / ("register" + std::to_string(n++) + ".log");
  Run r;
  r.rc = geotrack::test::run_geotrack("register " + args, log);
  r.out = geotrack::test::slurp(log);
  return r;
}

}  // namespace

TEST_CASE("geotrack register prints JSON and names bad input") {
  GEOTRACK_REQUIRE_FILE((geotrack::test::binary_dir() / "bin" / "geotrack").string());
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  GEOTRACK_REQUIRE_FILE(dir + "graf1.png");
  const std::string g1 = dir + "graf1.png", g3 = dir + "graf3.png";
  geotrack::test::TempDir tmp;

  // Pixel boxes by extension; JSON output with the documented keys.
  {
    std::ofstream(tmp / "boxes.csv") << "100 100 40 20\n400,300,30,30\n";
    const Run r = run(g1 + " " + g3 + " --ref-boxes " + (tmp / "boxes.csv").string() + " --max-features 500 --json");
    REQUIRE(r.rc == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j.at("H").size() == 9);
    CHECK(j.at("status") == "ok");
    for (const char* k : {"keypoints_ref", "keypoints_cur", "good_matches", "inliers", "ms"}) CHECK(j.contains(k));
    CHECK(j.at("keypoints_cur").get<int>() <= 500);
  }
  // Malformed YOLO line: file and line named.
  {
    std::ofstream(tmp / "bad.txt") << "0 0.5 0.5 0.1 0.1\n0 0.5 x 0.1 0.1\n";
    const Run r = run(g1 + " " + g3 + " --cur-boxes " + (tmp / "bad.txt").string());
    CHECK(r.rc == 1);
    CHECK(r.out.find("bad.txt:2") != std::string::npos);
    CHECK(r.out.find("'x'") != std::string::npos);
  }
  // Unreadable image.
  {
    std::ofstream(tmp / "broken.png") << "not a png";
    const Run r = run(g1 + " " + (tmp / "broken.png").string());
    CHECK(r.rc == 1);
    CHECK(r.out.find("broken.png") != std::string::npos);
  }
  // Bad option values and unknown options.
  CHECK(run(g1 + " " + g3 + " --method 34").out.find("34") != std::string::npos);
  CHECK(run(g1 + " " + g3 + " --detector surf").rc != 0);
  CHECK(run(g1 + " " + g3 + " --no-such-option").rc != 0);
  // Config file value with its file and line.
  {
    std::ofstream(tmp / "c.yaml") << "detector: orb\nmatcher: annoy\n";
    const Run r = run(g1 + " " + g3 + " --config " + (tmp / "c.yaml").string());
    CHECK(r.rc == 1);
    CHECK(r.out.find("c.yaml:2") != std::string::npos);
    CHECK(r.out.find("annoy") != std::string::npos);
  }
}

TEST_CASE("geotrack register --fast = the fast registration choices given one by one") {
  GEOTRACK_REQUIRE_FILE((geotrack::test::binary_dir() / "bin" / "geotrack").string());
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  GEOTRACK_REQUIRE_FILE(dir + "graf1.png");
  const std::string pair = dir + "graf1.png " + dir + "graf3.png --max-features 500 --json";
  geotrack::test::TempDir tmp;
  // register has no --orb option: geotrack's ORB comes from a key file.
  const std::string orb = (tmp / "orb.yaml").string(), paper = (tmp / "paper.yaml").string();
  std::ofstream(orb) << "orb: geotrack\n";
  std::ofstream(paper) << "matcher: bf\nestimator: opencv\norb: opencv\n";
  const auto same = [&](const std::string& a, const std::string& b) {
    const Run ra = run(pair + " " + a), rb = run(pair + " " + b);
    REQUIRE(ra.rc == 0);
    REQUIRE(rb.rc == 0);
    const auto ja = nlohmann::json::parse(ra.out), jb = nlohmann::json::parse(rb.out);
    CAPTURE(a);
    CAPTURE(b);
    CHECK(ja.at("H") == jb.at("H"));  // the same doubles, bit for bit
    for (const char* k : {"status", "keypoints_ref", "keypoints_cur", "good_matches", "inliers"})
      CHECK(ja.at(k) == jb.at(k));
  };
  same("--fast", "--matcher simd --estimator geotrack --config " + orb);
  // --fast is applied after the --config file and before the options given with it, which win.
  same("--fast --config " + paper, "--matcher simd --estimator geotrack --config " + orb);
  same("--fast --estimator opencv", "--matcher simd --config " + orb);
}
