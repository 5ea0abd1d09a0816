// SPDX-License-Identifier: MIT
/// @file `geotrack report`: the page of a small run folder, written to a bare file name (in the
/// current folder) as well as to a path, with the same bytes but the link to the CSV.
#include <doctest/doctest.h>

#include "cli_support.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/report/write.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

namespace {

/// Two vehicles over five frames, moving right and down at constant speed.
traffic::DatasetTable small_dataset() {
  traffic::DatasetTable t;
  for (TrackId id = 1; id <= 2; ++id)
    for (FrameIndex f = 0; f < 5; ++f) {
      t.vehicle_id.push_back(id), t.frame.push_back(f);
      t.ortho_x.push_back(100.0 * id + 3.0 * f), t.ortho_y.push_back(50.0 + 2.0 * f * id);
      t.local_x.push_back(10.0 * id + 0.3 * f), t.local_y.push_back(5.0 + 0.2 * f * id);
      t.latitude.push_back(37.38 + 1e-6 * f), t.longitude.push_back(126.65 + 1e-6 * id);
      t.length_m.push_back(4.5), t.width_m.push_back(1.8), t.vehicle_class.push_back(0);
      t.speed_kmh.push_back(30.0 + id), t.accel_mps2.push_back(0.0), t.visibility.push_back(1);
    }
  return t;
}

}  // namespace

TEST_CASE("cli: report -o with a bare file name writes into the current folder") {
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  fs::create_directories(dir / "run");
  io::write_dataset(dir / "run/v.csv", small_dataset());
  const std::string cd = "cd '" + dir.path().string() + "' &&";
  REQUIRE(test::run_geotrack("-q report run -o page.html", dir / "bare.log", cd) == 0);
  INFO(test::slurp(dir / "bare.log"));
  REQUIRE(fs::is_regular_file(dir / "page.html"));
  const std::string page = test::slurp(dir / "page.html");
  CHECK(page.find("run/v.csv") != std::string::npos);  // the CSV linked relative to the current folder
  REQUIRE(test::run_geotrack("-q report run", dir / "default.log", cd) == 0);
  CHECK(fs::is_regular_file(dir / "run/v_report.html"));
}

TEST_CASE("report: relative_href from an empty folder is relative to the current folder") {
  const fs::path here = fs::current_path();
  CHECK(report::relative_href(here / "run" / "a b.csv", "") == "run/a%20b.csv");
  CHECK(report::relative_href(here / "run" / "v.csv", here / "run") == "v.csv");
}

TEST_CASE("report: the measures folder beside the CSV is found and its tables are the page's data") {
  test::TempDir dir;
  fs::create_directories(dir / "run/v_measures");
  io::write_dataset(dir / "run/v.csv", small_dataset());
  write_file_atomic(dir / "run/v_measures/summary.json", R"({"gates": 2, "approaches": []})");
  write_file_atomic(dir / "run/v_measures/od_matrix.csv", "Entry\\Exit,S,Total\nN,3,3\nTotal,3,3\n");
  // rows out of time order: the page's series are by time all the same
  write_file_atomic(dir / "run/v_measures/queues.csv",
                    "Time_s,Approach,Gate,Vehicles,Back_Of_Queue_m,Spillback\n1.000,N,N_in,2,12.34,0\n"
                    "0.000,N,N_in,1,6.00,0\n0.000,S,S_in,0,0.00,0\n1.000,S,S_in,3,20.00,1\n");
  const report::RunFiles f = report::discover_run_files(dir / "run", {});
  CHECK(f.measures == dir / "run/v_measures/summary.json");
  const auto data = nlohmann::json::parse(report::build_report_data(f, {}).json);
  const auto& m = data["measures"];
  CHECK(m["summary"]["gates"] == 2);
  CHECK(m["od"]["rows"] == nlohmann::json({"N", "Total"}));
  CHECK(m["od"]["v"][0] == nlohmann::json({3, 3}));
  CHECK(m["queues"]["t"] == nlohmann::json({0.0, 1.0}));
  CHECK(m["queues"]["approaches"] == nlohmann::json({"N", "S"}));
  CHECK(m["queues"]["back"][0] == nlohmann::json({6.0, 12.3}));
  CHECK(m["queues"]["veh"][1] == nlohmann::json({0.0, 3.0}));
  CHECK(!m.contains("conflicts"));  // no conflicts.csv
  write_file_atomic(dir / "run/v_measures/queues.csv",
                    "Time_s,Approach,Gate,Vehicles,Back_Of_Queue_m,Spillback\n,N,N_in,2,12.34,0\n");
  CHECK_THROWS_WITH((void)report::build_report_data(f, {}), doctest::Contains("queues.csv:2: field 'Time_s'"));
  // without a measures folder the key is null
  fs::remove_all(dir / "run/v_measures");
  const auto none =
      nlohmann::json::parse(report::build_report_data(report::discover_run_files(dir / "run", {}), {}).json);
  CHECK(none["measures"].is_null());
}
