// SPDX-License-Identifier: MIT
/// @file The footage commands of the geotrack program, run as a user runs them.
#include <doctest/doctest.h>

#include "geotrack/core/text.hpp"
#include "cli_support.hpp"
#include "test_support.hpp"

namespace {

struct RunResult {
  int rc = -1;
  std::string out;
};

/// Runs the built program through the suite's shared runner, capturing stdout and stderr.
RunResult run(const std::string& args) {
  geotrack::test::TempDir logs;
  RunResult r;
  r.rc = geotrack::test::run_geotrack(args, logs / "out.log");
  r.out = geotrack::test::slurp(logs / "out.log");
  return r;
}

}  // namespace

TEST_CASE("geotrack srt2csv reproduces the sample flight log byte for byte") {
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  geotrack::test::TempDir dir;
  const auto r = run("srt2csv " + geotrack::test::data_path("dji-srt/U_video_cut.srt").string() + " -o " +
                     (dir / "u.csv").string());
  REQUIRE(r.rc == 0);
  CHECK(geotrack::io::read_file(dir / "u.csv") ==
        geotrack::io::read_file(geotrack::test::data_path("geotrax-U/U_video_cut_flightlog.csv")));
}

TEST_CASE("geotrack check-log exits 3 on a planted anomaly and names it") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/U_video_cut_flightlog.csv");
  geotrack::test::TempDir dir;
  auto text = geotrack::io::read_file(geotrack::test::data_path("geotrax-U/U_video_cut_flightlog.csv"));
  const auto pos = text.find(",24.0,", text.find("\n100,"));
  REQUIRE(pos != std::string::npos);
  text.replace(pos, 6, ",48.0,");
  geotrack::io::write_file_atomic(dir / "log.csv", text);
  const auto clean = run("check-log " + geotrack::test::data_path("geotrax-U/U_video_cut_flightlog.csv").string());
  CHECK(clean.rc == 0);
  const auto bad = run("check-log " + (dir / "log.csv").string());
  CHECK(bad.rc == 3);
  CHECK(bad.out.find("zoom_change") != std::string::npos);
  CHECK(bad.out.find("frames 99-101") != std::string::npos);
}

TEST_CASE("geotrack reports malformed input with the file and line") {
  geotrack::test::TempDir dir;
  geotrack::io::write_file_atomic(dir / "bad.srt", "1\n00:00:00,000 --> 00:00:00,033\n[iso: 100\n");
  const auto r = run("srt2csv " + (dir / "bad.srt").string());
  CHECK(r.rc == 1);
  CHECK(r.out.find("bad.srt:3") != std::string::npos);
  const auto u = run("check-log --no-such-option x");
  CHECK(u.rc != 0);
}
