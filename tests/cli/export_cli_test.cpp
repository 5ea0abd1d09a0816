// SPDX-License-Identifier: MIT
/// @file `geotrack export` as a user runs it, on the geo-trax sample and on a synthetic flight
/// (`geotrack synth`): every format of the same dataset agrees with the CSV on positions, times
/// and IDs, read back by its real consumer (GDAL's ogr2ogr, sumolib, pandas, json; agree.py), and
/// an input without a needed column is refused with a message naming it.
#include <doctest/doctest.h>

#include "../exports/export_support.hpp"
#include "cli_support.hpp"

using namespace geotrack;

namespace {
struct Run {
  int rc = -1;
  std::string out;
};
Run run(const test::TempDir& dir, const std::string& args) {
  Run r;
  r.rc = test::run_geotrack(args, dir / "cli.log");
  r.out = test::slurp(dir / "cli.log");
  return r;
}
bool consumers_present() {
  return std::system("ogr2ogr --version > /dev/null 2>&1") == 0 && test::python_has("sumolib") &&
         test::python_has("pandas");
}
/// ogr2ogr's CSV of a GIS layer (points as X, Y; lines as WKT).
std::filesystem::path ogr_csv(const test::TempDir& dir, const std::filesystem::path& file, const std::string& layer,
                              bool points) {
  const auto out = dir / (file.stem().string() + "_" + layer + ".ogr.csv");
  std::filesystem::remove(out);
  const int rc = test::sh("ogr2ogr -f CSV '" + out.string() + "' '" + file.string() + "' " + layer +
                              (points ? " -lco GEOMETRY=AS_XY" : " -lco GEOMETRY=AS_WKT"),
                          dir / "ogr.log");
  INFO(test::slurp(dir / "ogr.log"));
  CHECK(rc == 0);
  return out;
}
/// Every format of `csv`; `stamps`: the CSV has Timestamp (kepler in Unix ms), `lanes`: Road_Section / Lane_Number.
void export_all_and_agree(const test::TempDir& dir, const std::filesystem::path& csv, bool stamps, bool lanes) {
  const std::string in = "'" + csv.string() + "'";
  auto ok = [&](const std::string& args) {
    const Run r = run(dir, "export " + in + " " + args);
    INFO(r.out);
    REQUIRE(r.rc == 0);
  };
  const std::string d = dir.path().string() + "/";
  ok("--format gpkg --out " + d + "a.gpkg");
  test::agree(dir, "ogrcsv '" + ogr_csv(dir, dir / "a.gpkg", "points", true).string() + "' " + in);
  test::agree(dir, "ogrtraj '" + ogr_csv(dir, dir / "a.gpkg", "trajectories", false).string() + "' " + in);
  ok("--format gpkg --crs local --layers points --out " + d + "local.gpkg");
  test::agree(dir, "ogrcsv '" + ogr_csv(dir, dir / "local.gpkg", "points", true).string() + "' " + in + " crs=local");
  ok("--format geojson --layers points --out " + d + "p.geojson");
  test::agree(dir, "ogrcsv '" + ogr_csv(dir, dir / "p.geojson", "", true).string() + "' " + in);
  ok("--format fgb --layers trajectories --out " + d + "t.fgb");
  test::agree(dir, "ogrtraj '" + ogr_csv(dir, dir / "t.fgb", "", false).string() + "' " + in);
  ok("--format kepler --kepler-time seconds --out " + d + "trips_s.geojson");
  test::agree(dir, "kepler '" + d + "trips_s.geojson' " + in + " time=seconds");
  if (stamps) {
    ok("--format kepler --utc-offset 9 --out " + d + "trips.geojson");
    test::agree(dir, "kepler '" + d + "trips.geojson' " + in + " time=unix_ms utc_offset_h=9");
    CHECK(std::filesystem::exists(dir / "trips.kepler.json"));
  }
  ok("--format sumo --out " + d + "fcd.xml");
  test::agree(dir, "sumo '" + d + "fcd.xml' " + in);
  if (lanes) {
    ok("--format levelx --recording-id 7 --out " + d + "levelx");
    CHECK(std::filesystem::exists(dir / "levelx" / "07_tracksMeta.csv"));
    test::agree(dir, "levelx '" + d + "levelx' " + in);
  }
}
}  // namespace

TEST_CASE("export: every format of the geo-trax sample agrees with its CSV") {
  GEOTRACK_REQUIRE_DATA(test::kSample);
  if (test::geotrack_exe().empty() || !consumers_present()) {
    std::cout << "GEOTRACK-SKIPPED: needs the geotrack program, ogr2ogr (gdal-bin), sumolib (sumo-tools) and pandas"
              << std::endl;
    return;
  }
  test::TempDir dir;
  export_all_and_agree(dir, test::data_path(test::kSample), true, true);
  // MOTChallenge from the track file
  const auto txt = test::data_path("geotrax-U/results-full/U_video_cut.txt");
  const Run r = run(dir, "export '" + txt.string() + "' --format mot --out " + (dir / "mot.txt").string());
  REQUIRE(r.rc == 0);
  test::agree(dir, "mot '" + (dir / "mot.txt").string() + "' '" + txt.string() + "'");
}

TEST_CASE("export: every format of a synthetic flight agrees with its CSV and a missing column is named") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  if (test::geotrack_exe().empty() || !consumers_present()) {
    std::cout << "GEOTRACK-SKIPPED: needs the geotrack program, ogr2ogr (gdal-bin), sumolib (sumo-tools) and pandas"
              << std::endl;
    return;
  }
  test::TempDir dir;
  const Run s = run(dir, "-q synth --scene '" + test::data_path("songdo-scenes/00003.jpg").string() + "' --out '" +
                             (dir / "flight").string() +
                             "' --seconds 6 --size 960x540 --warmup 30 --no-video --no-detections --seed 4");
  INFO(s.out);
  REQUIRE(s.rc == 0);
  const auto csv = dir / "flight" / "truth" / "trajectories.csv";
  export_all_and_agree(dir, csv, false, false);
  // the truth has no Timestamp and no Road_Section / Lane_Number: the exports that need them say so
  const Run k = run(dir, "export '" + csv.string() + "' --format kepler --out " + (dir / "k.geojson").string());
  CHECK(k.rc == 1);
  CHECK(k.out.find("Timestamp") != std::string::npos);
  const Run l = run(dir, "export '" + csv.string() + "' --format levelx --out " + (dir / "lx").string());
  CHECK(l.rc == 1);
  CHECK(l.out.find("Road_Section") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "lx" / "01_tracks.csv"));
  const Run f = run(dir, "export '" + csv.string() + "' --format shapefile --out " + (dir / "x.shp").string());
  CHECK(f.rc == 1);
  CHECK(f.out.find("unknown format") != std::string::npos);
}
