// SPDX-License-Identifier: MIT
/// @file The typed batch configuration of the application layer: its defaults, its validation
/// (errors name the option and value), the videos it finds in a folder or a manifest, and the
/// per-video path templates.
#include <doctest/doctest.h>

#include <fstream>

#include "geotrack/app/batch.hpp"
#include "error_of.hpp"
#include "test_support.hpp"

using geotrack::test::error_of;

using namespace geotrack;
using namespace geotrack::app;
namespace fs = std::filesystem;

TEST_CASE("app: the batch's defaults are geotrack batch's") {
  const BatchConfig c;
  CHECK(c.detection.format == DetectionFormat::automatic);
  CHECK_FALSE(c.ortho_format.has_value());
  CHECK(c.geo_transf == "{out}/{stem}_geo_transf.txt");
  CHECK(c.pipeline.output.folder == "results");
  CHECK_FALSE(c.shard.has_value());
  CHECK(c.discovery.extensions == std::vector<std::string>{"mp4", "mov", "avi", "mkv"});
  CHECK(c.discovery.folders_exclude == std::vector<std::string>{"results"});
  CHECK_FALSE(c.overwrite);
  CHECK_FALSE(c.no_report);
}

TEST_CASE("app: a bad batch configuration names the option and the value") {
  BatchConfig c;
  CHECK(error_of([&] { validate(c); }).find("input") != std::string::npos);
  c.input = "videos";
  c.shards = -5;
  const std::string e = error_of([&] { validate(c); });
  CHECK(e.find("shards") != std::string::npos);
  CHECK(e.find("-5") != std::string::npos);
  c.shards = 0;
  c.discovery.extensions.push_back("");
  CHECK(error_of([&] { validate(c); }).find("extensions") != std::string::npos);
}

TEST_CASE("app: the batch's videos from a folder (sorted and recursive) and from a manifest (in order)") {
  test::TempDir dir;
  fs::create_directories(dir / "v/sub"), fs::create_directories(dir / "v/results");
  for (const char* f : {"v/b.MP4", "v/a.avi", "v/sub/c.mkv", "v/results/r.mp4", "v/notes.txt", "v/a_preview.mp4"})
    std::ofstream(dir / f) << "x";
  VideoDiscovery d;
  d.exclude_patterns = {"_preview"};
  const auto found = discover_videos(dir / "v", d);
  REQUIRE(found.size() == 3);
  CHECK(found[0] == dir / "v/a.avi");
  CHECK(found[1] == dir / "v/b.MP4");
  CHECK(found[2] == dir / "v/sub/c.mkv");
  std::ofstream(dir / "list.txt") << "# two videos\nv/sub/c.mkv\n\nv/a.avi\n";
  const auto listed = discover_videos(dir / "list.txt");
  REQUIRE(listed.size() == 2);
  CHECK(listed[0] == dir / "v/sub/c.mkv");
  std::ofstream(dir / "bad.txt") << "v/a.avi\nmissing.mp4\n";
  const std::string e = error_of([&] { (void)discover_videos(dir / "bad.txt"); });
  CHECK(e.find("bad.txt:2") != std::string::npos);
  CHECK(e.find("missing.mp4") != std::string::npos);
}

TEST_CASE("app: per-video path templates and the batch's folders") {
  CHECK(expand_path_template("{dir}/{stem}_det.txt", "/data/f/a.mp4", "/data/f/results") == "/data/f/a_det.txt");
  CHECK(expand_path_template("{out}/{name}.json", "/data/f/a.mp4", "/out") == "/out/a.mp4.json");
  BatchConfig c;
  c.input = "/no/such/list.txt";
  c.pipeline.output.folder = "/shared/out";
  CHECK(batch_report_dir(c) == "/shared/out");
  CHECK(batch_index_path(c) == "/shared/out/batch_report.html");
  c.pipeline.output.folder = "results";
  CHECK(batch_report_dir(c) == "/no/such/results");
  CHECK(batch_index_path(c) == "/no/such/batch_report.html");
  c.report_dir = "/records";
  CHECK(batch_report_dir(c) == "/records");
}
