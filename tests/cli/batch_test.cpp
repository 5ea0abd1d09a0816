// SPDX-License-Identifier: MIT
/// @file `geotrack batch` on a folder of three short Songdo clips: two shards in two processes
/// give exactly the files of one unsharded run; a run killed midway and rerun completes with
/// identical outputs; --dry-run runs nothing; finished outputs are skipped unless --overwrite.
#include <doctest/doctest.h>

#include <map>
#include <thread>

#include "cli_support.hpp"
#include "geotrack/app/config.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

namespace {

/// Relative path -> content of every output file under `root`, except the run records (`_run.json`,
/// `_extract.json`), which hold wall times and dates, and the batch's own report and records
/// (batch_report.json/.txt, batch_status/), which hold times; `root` itself in `_config.yaml`
/// (the output folder of the effective configuration) reads `<output folder>`.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const auto name = e.path().filename().string();
    const std::string rel = fs::relative(e.path(), root).string();
    const auto ends = [&](const std::string& suffix) {
      return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (!e.is_regular_file() || rel.rfind("batch_status", 0) == 0 || name == "batch_report.json" ||
        name == "batch_report.txt" || ends("_run.json") || ends("_extract.json"))
      continue;
    out[rel] = test::slurp(e.path());
    if (ends("_config.yaml"))  // the effective configuration names the output folder: compared without it
      for (std::size_t p; (p = out[rel].find(root.string())) != std::string::npos;)
        out[rel].replace(p, root.string().size(), "<output folder>");
  }
  return out;
}

/// Three clips (different motions) in dir/videos/{a,b,c}.avi with detections {stem}_det.txt.
void make_videos(const fs::path& dir) {
  fs::create_directories(dir / "videos" / "sub");
  const auto scene = test::data_path("songdo-scenes/00003.jpg");
  (void)test::make_scene_clip(scene, dir / "videos/a.avi", dir / "videos/a_det.txt", 4, 0.25, 2, 1, 0.2);
  (void)test::make_scene_clip(scene, dir / "videos/b.avi", dir / "videos/b_det.txt", 4, 0.25, -1.5, 2, -0.3);
  (void)test::make_scene_clip(scene, dir / "videos/sub/c.avi", dir / "videos/sub/c_det.txt", 4, 0.25, 1, -2, 0.1);
}

std::string batch_args(const fs::path& videos, const fs::path& out, const std::string& extra) {
  return "-q batch '" + videos.string() + "' --detections '{dir}/{stem}_det.txt' -o '" + out.string() + "' " + extra;
}

}  // namespace

TEST_CASE("cli: batch shards in two processes give the files of one run and a killed run resumes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  make_videos(dir.path());
  const fs::path videos = dir / "videos";

  // One unsharded run.
  REQUIRE(test::run_geotrack(batch_args(videos, dir / "all", ""), dir / "all.log") == 0);
  const auto all = snapshot(dir / "all");
  INFO(test::slurp(dir / "all.log"));
  REQUIRE(all.size() == 15);  // 3 x (track file + _vid_transf + _registration.csv + _reg_sigma + _config.yaml)
  CHECK(all.count("a.txt") == 1);
  CHECK(all.count("c_vid_transf.txt") == 1);
  CHECK(all.count("b_registration.csv") == 1);
  CHECK(all.count("c_reg_sigma.txt") == 1);
  CHECK(all.count("b_config.yaml") == 1);
  // the effective configuration loads back to the same configuration
  const std::string written = test::slurp(dir / "all/b_config.yaml");
  CHECK(app::to_yaml(app::load_pipeline_config(dir / "all/b_config.yaml")) == written);
  CHECK(written.find("folder: " + (dir / "all").string()) != std::string::npos);
  // the run record of each video: version, inputs, configuration, each stage's command and time
  const std::string rec = test::slurp(dir / "all/a_run.json");
  CHECK(rec.find("\"geotrack\": \"geotrack ") != std::string::npos);
  CHECK(rec.find("\"name\": \"extract\"") != std::string::npos);
  CHECK(rec.find("\"wall_s\"") != std::string::npos);
  CHECK(rec.find("\"configuration\"") != std::string::npos);
  CHECK(fs::exists(dir / "all/a_extract.json"));
  CHECK_FALSE(fs::exists(dir / "all/batch_report.html"));  // no georeference, no report

  // Two shards in two concurrent processes into one folder.
  const std::string s1 =
      "'" + test::geotrack_exe().string() + "' " + batch_args(videos, dir / "sharded", "--shard 1/2");
  const std::string s2 =
      "'" + test::geotrack_exe().string() + "' " + batch_args(videos, dir / "sharded", "--shard 2/2");
  REQUIRE(std::system(("(" + s1 + " > '" + (dir / "s1.log").string() + "' 2>&1 & " + s2 + " > '" +
                       (dir / "s2.log").string() + "' 2>&1; wait)")
                          .c_str()) == 0);
  CHECK(snapshot(dir / "sharded") == all);
  // The shard is taken from a Slurm job array when --shard is absent: task 2 of 2 (ids 1..2) = shard 2/2.
  REQUIRE(test::run_geotrack(batch_args(videos, dir / "slurm", "--dry-run"), dir / "slurm.log",
                             "SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=1") == 0);
  const std::string dry = test::slurp(dir / "slurm.log");
  CHECK(dry.find("b.avi") != std::string::npos);  // sorted: a, b, sub/c -> shard 2 has b only
  CHECK(dry.find("a.avi") == std::string::npos);
  CHECK_FALSE(fs::exists(dir / "slurm"));  // a dry run writes nothing

  // Killed after its first stage (SIGKILL, a deterministic stand-in for a node dying), then rerun.
  const int killed =
      test::run_geotrack(batch_args(videos, dir / "resumed", ""), dir / "k.log", "GEOTRACK_BATCH_KILL_AFTER_STAGES=1");
  CHECK(killed == 128 + 9);
  const auto partial = snapshot(dir / "resumed");
  CHECK(partial.size() == 5);  // the first video's files only, no partial or temporary file
  REQUIRE(test::run_geotrack(batch_args(videos, dir / "resumed", "--verbose"), dir / "r.log") == 0);
  CHECK(snapshot(dir / "resumed") == all);
  const std::string resumed_log = test::slurp(dir / "r.log");
  CHECK(resumed_log.find("skip extract") != std::string::npos);  // the finished video is not redone

  // A rerun skips everything; --overwrite redoes it with the same result.
  const auto before = fs::last_write_time(dir / "all/a.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  REQUIRE(test::run_geotrack(batch_args(videos, dir / "all", ""), dir / "again.log") == 0);
  CHECK(fs::last_write_time(dir / "all/a.txt") == before);
  REQUIRE(test::run_geotrack(batch_args(videos, dir / "all", "--overwrite"), dir / "over.log") == 0);
  CHECK(fs::last_write_time(dir / "all/a.txt") != before);
  CHECK(snapshot(dir / "all") == all);
}

TEST_CASE("cli: batch from a manifest and bad shards") {
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  std::ofstream(dir / "x.avi") << "x";
  std::ofstream(dir / "list.txt") << "# videos\nx.avi\n\n";
  REQUIRE(test::run_geotrack("batch '" + (dir / "list.txt").string() + "' --detections '{dir}/{stem}.txt' --dry-run",
                             dir / "m.log") == 0);
  CHECK(test::slurp(dir / "m.log").find("x.avi") != std::string::npos);
  CHECK(test::run_geotrack("batch '" + dir.path().string() + "' --shard 3/2", dir / "s.log") == 1);
  CHECK(test::slurp(dir / "s.log").find("3/2") != std::string::npos);
  std::ofstream(dir / "bad.txt") << "missing.avi\n";
  CHECK(test::run_geotrack("batch '" + (dir / "bad.txt").string() + "' --dry-run", dir / "b.log") == 1);
  CHECK(test::slurp(dir / "b.log").find("bad.txt:1") != std::string::npos);
}
