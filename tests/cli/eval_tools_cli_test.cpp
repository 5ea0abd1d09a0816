// SPDX-License-Identifier: MIT
/// @file The evaluation tools of geo-trax 1.1 through the built program: `dimension-stats` on the
/// geo-trax sample's CSV, `azimuth-steps` on its tracks (the length and width the reference wrote
/// in the track file), `tune-smoothing` on a probe vehicle with a known speed profile.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <random>

#include "cli_support.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/dataset_csv.hpp"

using namespace geotrack;

TEST_CASE("dimension-stats: the geo-trax sample's per-class table and JSON and histogram") {
  GEOTRACK_REQUIRE_FILE(test::geotrack_exe().string());
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.csv");
  GEOTRACK_REQUIRE_FILE(std::string("/usr/bin/gnuplot"));
  test::TempDir dir;
  const auto csv = test::data_path("geotrax-U/results-full/U_video_cut.csv").string();
  REQUIRE(test::run_geotrack("dimension-stats '" + csv + "' -o '" + (dir / "out").string() + "' --svg",
                             dir / "log.txt") == 0);
  const auto table = test::slurp(dir / "out" / "dimension_stats.csv");
  CHECK(table.starts_with("class,class_name,quantity,count,mean,sd,min,q05,q25,median,q75,q95,max\n"));
  CHECK(std::count(table.begin(), table.end(), '\n') == 1 + 5 * 3);              // 4 classes + all, 3 quantities each
  CHECK(table.find("0,car,ratio,127,2.23743,0.0874461,") != std::string::npos);  // pandas: mean 2.237428, sd 0.087446
  const auto j = nlohmann::json::parse(test::slurp(dir / "out" / "dimension_stats.json"));
  CHECK(j["vehicles"] == 140);
  CHECK(j["classes"]["2"]["name"] == "truck");
  CHECK(j["classes"]["2"]["ratio"]["count"] == 10);
  CHECK(j["classes"]["3"]["ratio"]["sd"].is_null());  // one motorcycle
  CHECK(std::filesystem::file_size(dir / "out" / "dimension_stats.png") > 10000);
  CHECK(test::slurp(dir / "out" / "dimension_stats.svg").find("<svg") != std::string::npos);
  // A CSV without dimensions: a clear error naming the file.
  io::write_file_atomic(dir / "empty.csv", test::slurp(csv).substr(0, test::slurp(csv).find('\n') + 1));
  CHECK(test::run_geotrack("dimension-stats '" + (dir / "empty.csv").string() + "' -o '" + (dir / "e").string() + "'",
                           dir / "log2.txt") != 0);
  CHECK(test::slurp(dir / "log2.txt").find("empty.csv") != std::string::npos);
}

TEST_CASE("azimuth-steps: one vehicle of the geo-trax sample gives the reference's length and width") {
  GEOTRACK_REQUIRE_FILE(test::geotrack_exe().string());
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  GEOTRACK_REQUIRE_FILE(std::string("/usr/bin/gnuplot"));
  test::TempDir dir;
  const auto tracks = test::data_path("geotrax-U/results-full/U_video_cut.txt").string();
  // The reference wrote each track's pixel length and width in the last two columns.
  std::map<long, std::pair<double, double>> ref;
  const std::string track_text = test::slurp(tracks);
  for (const auto& line : io::split(track_text, '\n')) {
    const auto f = io::split(line, ',');
    if (f.size() >= 14)
      ref[std::stol(std::string(f[1]))] = {std::stod(std::string(f[12])), std::stod(std::string(f[13]))};
  }
  for (const long id : {1L, 7L}) {
    CAPTURE(id);
    const auto png = dir / ("v" + std::to_string(id) + ".png");
    REQUIRE(test::run_geotrack("azimuth-steps '" + tracks + "' --vehicle-id " + std::to_string(id) + " -o '" +
                                   png.string() + "' --json",
                               dir / "log.txt") == 0);
    const auto j = nlohmann::json::parse(test::slurp(dir / "log.txt"));
    CHECK(j["vehicle_id"] == id);
    CHECK(j["length_px"].get<double>() == doctest::Approx(ref.at(id).first).epsilon(1e-5));
    CHECK(j["width_px"].get<double>() == doctest::Approx(ref.at(id).second).epsilon(1e-5));
    CHECK(j["accepted_frames"].size() + j["rejected_frames"].size() == j["visible_rows"].get<std::size_t>());
    CHECK(std::filesystem::file_size(png) > 10000);
  }
  CHECK(test::run_geotrack("azimuth-steps '" + tracks + "' --vehicle-id 99999 -o '" + (dir / "x.png").string() + "'",
                           dir / "log3.txt") != 0);
  CHECK(test::slurp(dir / "log3.txt").find("99999") != std::string::npos);
}

namespace {
/// A vehicle along x accelerating from 8 to 12 m/s over 10 s at 29.97 fps; measured positions
/// with 5 cm Gaussian noise (seeded), the probe's (true) positions and speeds every 3rd frame.
void write_probe_case(const std::filesystem::path& dataset, const std::filesystem::path& reference) {
  const double fps = 29.97002997;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  traffic::DatasetTable t;
  std::string ref = "x,y,speed\n";
  for (FrameIndex k = 0; k < 300; ++k) {
    const double s = static_cast<double>(k) / fps, x = 200000 + 8 * s + 0.2 * s * s, v = 8 + 0.4 * s;
    t.vehicle_id.push_back(3), t.frame.push_back(k), t.ortho_x.push_back(0), t.ortho_y.push_back(0);
    t.local_x.push_back(x + noise(rng)), t.local_y.push_back(550000 + noise(rng));
    t.latitude.push_back(37), t.longitude.push_back(127), t.length_m.push_back(4.5), t.width_m.push_back(2);
    t.vehicle_class.push_back(0), t.speed_kmh.push_back(v * 3.6), t.accel_mps2.push_back(0.4),
        t.visibility.push_back(1);
    if (k % 3 == 0) ref += std::to_string(x) + ",550000," + std::to_string(v * 3.6) + "\n";
  }
  io::write_dataset(dataset, t);
  io::write_file_atomic(reference, ref);
}
}  // namespace

TEST_CASE("tune-smoothing: the grid's table and best setting against a probe") {
  GEOTRACK_REQUIRE_FILE(test::geotrack_exe().string());
  test::TempDir dir;
  write_probe_case(dir / "d.csv", dir / "ref.csv");
  const auto cmd = [&](int id) {
    return "tune-smoothing '" + (dir / "d.csv").string() + "' --vehicle-id " + std::to_string(id) + " --reference '" +
           (dir / "ref.csv").string() + "'";
  };
  const std::string base = cmd(3);
  REQUIRE(test::run_geotrack(base + " -o '" + (dir / "t.csv").string() + "' --json", dir / "log.txt") == 0);
  const auto j = nlohmann::json::parse(test::slurp(dir / "log.txt"));
  CHECK(j["settings"] == 13 + 7 * 3);
  CHECK(j["trajectory_points"] == 300);
  CHECK(j["reference_points"] == 100);
  const auto table = test::slurp(dir / "t.csv");
  CHECK(std::count(table.begin(), table.end(), '\n') == 1 + 34);
  const auto lines = io::split(table, '\n');
  double sigma1 = 0, best = 1e9, best_marked = -1;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = io::split(lines[i], ',');
    if (f.size() < 12) continue;
    const double abs_dv = std::stod(std::string(f[9]));
    if (f[0] == "gaussian" && f[1] == "1") sigma1 = abs_dv;
    best = std::min(best, abs_dv);
    if (f[11].starts_with("abs_dv")) best_marked = abs_dv;
  }
  CHECK(best_marked == best);
  CHECK(j["best_abs_dv"]["mean_abs_dv_kmh"].get<double>() == doctest::Approx(best).epsilon(1e-5));
  CHECK(best < 0.6 * sigma1);  // 5 cm position noise at 30 fps: sigma 1 leaves most of it in the speeds
  CHECK(j["best_abs_dv"]["mean_d_p_m"].get<double>() < 0.06);
  // Bad grids are named.
  CHECK(test::run_geotrack(base + " --windows 4 -o '" + (dir / "u.csv").string() + "'", dir / "log2.txt") != 0);
  CHECK(test::slurp(dir / "log2.txt").find("--windows") != std::string::npos);
  CHECK(test::run_geotrack(cmd(4) + " -o '" + (dir / "u.csv").string() + "'", dir / "log3.txt") != 0);
  CHECK(test::slurp(dir / "log3.txt").find("Vehicle_ID") != std::string::npos);
}
