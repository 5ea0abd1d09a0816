// SPDX-License-Identifier: MIT
/// @file `geotrack batch` under a real Slurm (slurm-wlm, munge; a one-machine cluster started by
/// the test): eight synthetic flights through the job array of `--slurm-script` give every output
/// file of a one-process run byte for byte, and `geotrack aggregate` over the shards' CSVs equals
/// the one-process aggregate; an array task cancelled with scancel in the middle of a video and
/// submitted again finishes with the same files.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "slurm_cluster.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

namespace {

/// Relative path -> content of the product files under `root` (track files, homographies,
/// CSVs, the effective configurations): not the batch's own records, reports, logs and script, nor the run records
/// (`_run.json`, `_extract.json`) and the HTML reports that show them, whose times differ.
std::map<std::string, std::string> products(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), root).string();
    if (rel.find("/results/") == std::string::npos || rel.find("batch_") != std::string::npos ||
        rel.find("slurm") != std::string::npos)
      continue;
    const auto ends = [&](const std::string& suffix) {
      return rel.size() >= suffix.size() && rel.compare(rel.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (ends("_run.json") || ends("_extract.json") || ends("_report.html") || ends(".georef.json"))
      continue;  // times, paths
    out[rel] = test::slurp(e.path());
    if (ends("_config.yaml")) {  // checkpoint_every sets how a run resumes, not what it writes: compared without it
      std::string& text = out[rel];
      const auto at = text.find("checkpoint_every:");
      if (at != std::string::npos) text.erase(at, text.find('\n', at) - at);
    }
  }
  return out;
}

/// Polls `done` every 200 ms for at most `seconds`.
template <class F>
bool wait_for(F&& done, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds * 5); ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return done();
}

}  // namespace

TEST_CASE("slurm: a batch job array equals one process byte for byte and survives a cancelled task") {
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  if (const std::string why = test::SlurmCluster::unavailable(); !why.empty()) {
    std::cout << "GEOTRACK-SKIPPED: " << why << std::endl;
    return;
  }
  test::TempDir dir;
  // Eight short synthetic flights (each a folder with its video, detections and georeferencing).
  const fs::path flights = dir / "flights";
  const auto scene = test::source_dir() / "examples/data/00003.jpg";
  for (int i = 0; i < 8; ++i) {
    // D2 (the first video of task 1) is longer: the task is cancelled while extracting it.
    const fs::path f = flights / ("D" + std::to_string(i + 1)) / "flight";
    REQUIRE(test::run_geotrack("-q synth --scene '" + scene.string() + "' --out '" + f.string() + "' --seconds " +
                                   (i == 1  ? "6"
                                    : i % 2 ? "1.5"
                                            : "2") +
                                   " --size 480x270 --seed " + std::to_string(i + 1),
                               dir / "synth.log") == 0);
    // A flight log (frame, timestamp) beside the video, so the dataset CSVs carry the timestamps
    // that `aggregate` merges the drones of one session by (all drones start at 08:00:00).
    const int frames = nlohmann::json::parse(test::slurp(f / "synth.json"))["frames"].get<int>();
    std::ofstream log(f / "video.csv");
    log << "frame,timestamp\n";
    for (int k = 0; k < frames; ++k) {
      const long long ms = std::llround(k * 1000.0 / 29.97);
      char row[64];
      std::snprintf(row, sizeof row, "%d,2022-10-04 08:00:%02lld.%03lld\n", k, ms / 1000, ms % 1000);
      log << row;
    }
  }
  fs::copy(flights, dir / "one", fs::copy_options::recursive);
  fs::copy(flights, dir / "array", fs::copy_options::recursive);
  fs::copy(flights, dir / "cancel", fs::copy_options::recursive);

  // One process.
  REQUIRE(test::run_geotrack("-q batch '" + (dir / "one").string() + "'", dir / "one.log") == 0);
  const auto one = products(dir / "one");
  INFO(test::slurp(dir / "one.log"));
  std::string names;
  for (const auto& [rel, text] : one) names += rel + "\n";
  INFO(names);
  // track file, _vid_transf.txt, _registration.csv, _reg_sigma.txt, _config.yaml and dataset CSV per flight
  REQUIRE(one.size() == 8 * 6);

  const test::SlurmCluster slurm;
  INFO(slurm.logs());
  // The script of four shards, then `sbatch --wait`.
  REQUIRE(
      test::run_geotrack("batch '" + (dir / "array").string() + "' --slurm-script 4 --cpus 1 --time 00:20:00 --mem 1G",
                         dir / "script.log") == 0);
  const fs::path script = dir / "array/results/geotrack_batch.sbatch";
  REQUIRE(fs::exists(script));
  const std::string text = test::slurp(script);
  CHECK(text.find("#SBATCH --array=0-3") != std::string::npos);
  CHECK(text.find("#SBATCH --requeue") != std::string::npos);
  CHECK(text.find("#SBATCH --cpus-per-task=1") != std::string::npos);
  CHECK(text.find("--shard \"$((SLURM_ARRAY_TASK_ID + 1))/4\"") != std::string::npos);
  const std::string exec_line = text.substr(text.find("\nexec "));
  CHECK(exec_line.find("--slurm-script") == std::string::npos);  // the batch arguments without the script's own
  CHECK(exec_line.find("--cpus") == std::string::npos);
  const auto [rc, out] = slurm.run("sbatch --wait --parsable '" + script.string() + "'");
  INFO(out);
  REQUIRE(rc == 0);
  for (int t = 0; t < 4; ++t) {
    const fs::path log = dir / ("array/results/slurm-logs/geotrack-batch_task-" + std::to_string(t) + ".log");
    CHECK(fs::exists(log));
    CHECK(test::slurp(log).find("shard " + std::to_string(t + 1) + "/4") != std::string::npos);
  }
  CHECK(products(dir / "array") == one);
  const auto report = nlohmann::json::parse(test::slurp(dir / "array/results/batch_report.json"));
  CHECK(report["counts"]["ok"] == 8);
  CHECK(report["complete"] == true);

  // geotrack aggregate over the shards' CSVs equals the one-process aggregate.
  const auto aggregate = [&](const fs::path& root, const fs::path& to) {
    std::string args = "-q aggregate";
    for (int i = 0; i < 8; ++i)
      args += " '" + (root / ("D" + std::to_string(i + 1)) / "flight/results/video.csv").string() + ":" +
              std::to_string(i + 1) + "'";
    return test::run_geotrack(args + " -o '" + to.string() + "'", dir / "agg.log");
  };
  REQUIRE(aggregate(dir / "one", dir / "one.csv") == 0);
  REQUIRE(aggregate(dir / "array", dir / "array.csv") == 0);
  CHECK(test::slurp(dir / "one.csv").size() > 1000);
  CHECK(test::slurp(dir / "array.csv") == test::slurp(dir / "one.csv"));

  // Cancel task 1 (flights 2 and 6) in the middle of its first video, then submit it again.
  REQUIRE(test::run_geotrack("batch '" + (dir / "cancel").string() + "' --slurm-script 4 --cpus 1 --checkpoint-every 5",
                             dir / "script2.log") == 0);
  const fs::path script2 = dir / "cancel/results/geotrack_batch.sbatch";
  const auto [rc2, job] = slurm.run("sbatch --parsable '" + script2.string() + "'");
  REQUIRE(rc2 == 0);
  const fs::path ckpt = dir / "cancel/D2/flight/results/video.checkpoint/state";
  const bool mid_video = wait_for([&] { return fs::exists(ckpt); }, 120);
  CHECK(mid_video);
  REQUIRE(slurm.run("scancel '" + job + "_1'").first == 0);
  REQUIRE(wait_for([&] { return slurm.run("squeue -h -j '" + job + "'").second.empty(); }, 180));
  const auto record = nlohmann::json::parse(test::slurp(dir / "cancel/results/batch_report.json"));
  MESSAGE("after scancel: " << record["counts"].dump());
  CHECK_FALSE(fs::exists(dir / "cancel/D6/flight/results/video.txt"));  // task 1 never got to its second video
  const auto [rc3, out3] = slurm.run("sbatch --wait --array=1 '" + script2.string() + "'");
  INFO(out3);
  REQUIRE(rc3 == 0);
  CHECK(products(dir / "cancel") == one);
  const std::string task1 = test::slurp(dir / "cancel/results/slurm-logs/geotrack-batch_task-1.log");
  CHECK(task1.find("shard 2/4") != std::string::npos);
  const auto final_report = nlohmann::json::parse(test::slurp(dir / "cancel/results/batch_report.json"));
  CHECK(final_report["counts"]["ok"] == 8);
}
