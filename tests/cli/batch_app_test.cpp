// SPDX-License-Identifier: MIT
/// @file app::run_batch called from C++ on a synthetic flight (its folder supplies the detections,
/// the orthophoto and the lanes) writes the bytes `geotrack batch` writes: the track file, the
/// homographies, the dataset CSV; it says what it ran, and a rerun skips every stage.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "cli_support.hpp"
#include "geotrack/app/batch.hpp"
#include "geotrack/app/synth.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

TEST_CASE("app: run_batch on a synthetic flight writes what geotrack batch writes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  app::SynthConfig s;
  s.seconds = 1, s.size = app::parse_frame_size("480x270"), s.seed = 7;
  (void)app::synthesize(test::data_path("songdo-scenes/00003.jpg"), dir / "flight", s);
  REQUIRE(test::run_geotrack("-q batch '" + (dir / "flight").string() + "' -o '" + (dir / "cli").string() + "'",
                             dir / "cli.log") == 0);

  app::global_options().quiet = true;
  app::BatchConfig c;
  c.input = dir / "flight";
  c.pipeline.output.folder = (dir / "lib").string();
  const app::BatchResult r = app::run_batch(c);
  CHECK(r.videos_found == 1);
  CHECK(r.stages_run == 3);  // extract, georeference, report
  CHECK(r.outcome.at(app::VideoState::ok) == 1);
  CHECK(r.not_ok() == 0);
  CHECK(r.index_html == dir / "lib/batch_report.html");
  for (const char* f : {"video.txt", "video_vid_transf.txt", "video.csv", "video_reg_sigma.txt"}) {
    CAPTURE(f);
    REQUIRE(fs::exists(dir / "lib" / f));
    CHECK(test::slurp(dir / "lib" / f) == test::slurp(dir / "cli" / f));
  }
  CHECK(fs::exists(dir / "lib/video_report.html"));
  const std::string record = test::slurp(dir / "lib/video_run.json");
  CHECK(record.find("\"name\": \"georeference\"") != std::string::npos);
  CHECK(record.find("\"tier\": \"ortho\"") != std::string::npos);

  const app::BatchResult again = app::run_batch(c);
  CHECK(again.stages_run == 0);
  CHECK(again.stages_skipped == 3);
  app::BatchConfig dry = c;
  dry.dry_run = true, dry.overwrite = true;
  const app::BatchResult plan = app::run_batch(dry);
  REQUIRE(plan.plan.size() == 3);
  CHECK(plan.plan[0].rfind("run: extract ", 0) == 0);
  CHECK(plan.plan[1].find("video.csv") != std::string::npos);
  app::global_options().quiet = false;
}
