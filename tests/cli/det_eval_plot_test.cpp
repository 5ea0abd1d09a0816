// SPDX-License-Identifier: MIT
/// @file End-to-end checks of `geotrack det-eval` (the exact JSON keys of docs/detection.md and hand-computed
/// values) and `geotrack plot` (every figure file is written) through the built program.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <set>

#include "geotrack/core/text.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

std::filesystem::path program() { return test::binary_dir() / "bin" / "geotrack"; }

/// Runs a shell command and returns its stdout and exit status.
std::pair<std::string, int> run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  return {out, WIFEXITED(st) ? WEXITSTATUS(st) : -1};
}

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (const auto& [key, v] : j.items()) k.insert(key);
  return k;
}

}  // namespace

TEST_CASE("det-eval --json prints exactly the keys of the issue with hand-computed values") {
  GEOTRACK_REQUIRE_FILE(program().string());
  test::TempDir dir;
  // The one-class fixture of tests/metrics/detection_test.cpp in a 1000 x 1000 image:
  // GT (50, 50) and (200, 50), 10 x 10; predictions TP .9, FP .8, TP at IoU 2/3 .7 (shift 2 px).
  std::filesystem::create_directories(dir / "gt"), std::filesystem::create_directories(dir / "pred");
  io::write_file_atomic(dir / "gt/a.txt", "0 0.05 0.05 0.01 0.01\n0 0.2 0.05 0.01 0.01\n");
  io::write_file_atomic(dir / "pred/a.txt",
                        "0 0.05 0.05 0.01 0.01 0.9\n0 0.4 0.4 0.01 0.01 0.8\n0 0.202 0.05 0.01 0.01 0.7\n");
  const auto [out, rc] = run(program().string() + " det-eval " + (dir / "gt").string() + " " + (dir / "pred").string() +
                             " --image-size 1000x1000 --json --no-plots");
  REQUIRE(rc == 0);
  const auto j = nlohmann::json::parse(out);
  CHECK(keys(j) == std::set<std::string>{"all", "classes", "center_error_px_mean", "center_error_px_sd"});
  const std::set<std::string> metric_keys{"precision", "recall", "ap50", "ap50_95"};
  CHECK(keys(j["all"]) == metric_keys);
  CHECK(keys(j["classes"]) == std::set<std::string>{"0"});
  CHECK(keys(j["classes"]["0"]) == metric_keys);
  const double ap_tp_fp_tp = 0.01 * (50.0 + 100.0 / 3.0 - 0.5), ap_tp_fp_fp = 0.58;
  CHECK(j["all"]["ap50"].get<double>() == doctest::Approx(ap_tp_fp_tp).epsilon(1e-6));
  CHECK(j["all"]["ap50_95"].get<double>() == doctest::Approx((4 * ap_tp_fp_tp + 6 * ap_tp_fp_fp) / 10).epsilon(1e-6));
  CHECK(j["all"]["precision"].get<double>() == doctest::Approx(2.0 / 3.0));
  CHECK(j["all"]["recall"].get<double>() == doctest::Approx(1.0));
  CHECK(j["center_error_px_mean"].get<double>() == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(j["center_error_px_sd"].get<double>() == doctest::Approx(1.0).epsilon(1e-6));

  // A missing image size is an error that names the file; exit status 1.
  const auto bad = run(program().string() + " det-eval " + (dir / "gt").string() + " " + (dir / "pred").string() +
                       " --json --no-plots 2>&1");
  CHECK(bad.second == 1);
  CHECK(bad.first.find("image size unknown") != std::string::npos);
}

TEST_CASE("plot writes every figure for a dataset CSV and the tracker comparison") {
  GEOTRACK_REQUIRE_FILE(program().string());
  GEOTRACK_REQUIRE_FILE(std::string("/usr/bin/gnuplot"));
  test::TempDir dir;
  // Two vehicles on one road section, two lanes; a third without section.
  std::string csv =
      "Vehicle_ID,Frame_Number,Ortho_X,Ortho_Y,Local_X,Local_Y,Latitude,Longitude,Vehicle_Length,Vehicle_Width,"
      "Vehicle_Class,Vehicle_Speed,Vehicle_Acceleration,Road_Section,Lane_Number,Visibility\n";
  char buf[256];
  for (int id = 1; id <= 3; ++id)
    for (int k = 0; k < 30; ++k) {
      std::snprintf(buf, sizeof buf, "%d,%d,%.1f,%.1f,%.2f,%.2f,37.0,126.0,%.2f,%.2f,%d,%.1f,%.2f,%s,%s,1\n", id, k,
                    100.0 + 10 * k, 50.0 * id, 1000.0 + 0.4 * k * id, 500.0 + 3.0 * id, 4.0 + id, 2.0, id - 1,
                    k ? 30.0 + id : 0.0, 0.1 * id, id < 3 ? "1_1" : "", id < 3 ? (id == 1 ? "1" : "2") : "");
      csv += buf;
    }
  io::write_file_atomic(dir / "d.csv", csv);
  io::write_file_atomic(dir / "a.txt", "0,1,1,1,1,1\n1,1,1,1,1,1\n0,2,1,1,1,1\n");
  io::write_file_atomic(dir / "b.txt", "0,1,1,1,1,1\n1,1,1,1,1,1\n2,1,1,1,1,1\n");
  const auto [out, rc] =
      run(program().string() + " plot " + (dir / "d.csv").string() + " --out " + (dir / "f").string() + " --compare " +
          (dir / "a.txt").string() + " " + (dir / "b.txt").string() + " --bins 3");
  REQUIRE(rc == 0);
  for (const char* f : {"trajectories.png", "speed_acc.png", "classes.png", "dimensions.png", "st_diagram_1_1.png",
                        "tracker_comparison.png"}) {
    INFO(f);
    CHECK(std::filesystem::file_size(dir / "f" / f) > 1000);
  }
  // Lengths {2, 1} vs {3} on bins [1, 3] / 3: p = (1/2, 1/2, 0), q = (0, 0, 1) (plus 1e-10).
  CHECK(out.find("KL(a || b) = ") != std::string::npos);
  // N outputs (geo-trax 1.1 compares its six trackers): one figure, the KL matrix of every pair.
  io::write_file_atomic(dir / "c.txt", "0,1,1,1,1,1\n1,1,1,1,1,1\n2,1,1,1,1,1\n0,2,1,1,1,1\n1,2,1,1,1,1\n");
  const auto [out3, rc3] =
      run(program().string() + " plot --out " + (dir / "g").string() + " --compare " + (dir / "a.txt").string() + " " +
          (dir / "b.txt").string() + " " + (dir / "c.txt").string() + " --labels A,B,C --bins 3");
  REQUIRE(rc3 == 0);
  CHECK(std::filesystem::file_size(dir / "g" / "tracker_comparison.png") > 1000);
  CHECK(out3.find("KL(row || column)") != std::string::npos);
  CHECK(out3.find("A 2, B 1, C 2") != std::string::npos);
  const auto [bad, rcb] = run(program().string() + " plot --out " + (dir / "h").string() + " --compare " +
                              (dir / "a.txt").string() + " " + (dir / "b.txt").string() + " --labels A,B,C 2>&1");
  CHECK(rcb != 0);
  CHECK(bad.find("--labels") != std::string::npos);
}
