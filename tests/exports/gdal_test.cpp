// SPDX-License-Identifier: MIT
/// @file The GDAL exports (exports/gdal.hpp) on the geo-trax sample, verified with GDAL's own
/// programs (Debian gdal-bin): ogrinfo for layer names, feature counts, field types, CRS and the
/// provenance metadata, ogr2ogr for a round trip back to the CSV's values (tests/exports/agree.py).
#include <doctest/doctest.h>

#include "export_support.hpp"
#include "geotrack/exports/dataset_input.hpp"

#if GEOTRACK_HAVE_GIS
#include "geotrack/exports/gdal.hpp"
#include "geotrack/traffic/heading.hpp"

using namespace geotrack;
using test::agree;
using test::file_text;
using test::kSample;
using test::provenance;
using test::sh;

namespace {
bool have_gdal_programs() { return std::system("ogrinfo --version > /dev/null 2>&1") == 0; }

/// `ogrinfo -ro -so [opts] FILE [layer]` (`layer` "-al" for all layers).
std::string ogrinfo(const test::TempDir& dir, const std::filesystem::path& file, const std::string& layer,
                    const std::string& opts = "") {
  const auto log = dir / "ogrinfo.log";
  const int rc = sh("ogrinfo -ro -so " + opts + " '" + file.string() + "' " + layer, log);
  const std::string out = file_text(log);
  INFO(out);
  CHECK(rc == 0);
  return out;
}
/// ogr2ogr a layer to CSV (x, y columns or WKT) and compare it with the dataset CSV.
void round_trip(const test::TempDir& dir, const std::filesystem::path& file, const std::string& layer,
                const std::filesystem::path& csv, const std::string& crs = "wgs84") {
  const auto out = dir / (layer + "_rt.csv");
  std::filesystem::remove(out);
  const bool pts = layer == "points";
  const int rc =
      sh("ogr2ogr -f CSV '" + out.string() + "' '" + file.string() + "' " + (file.extension() == ".gpkg" ? layer : "") +
             (pts ? " -lco GEOMETRY=AS_XY" : " -lco GEOMETRY=AS_WKT"),
         dir / "ogr2ogr.log");
  INFO(file_text(dir / "ogr2ogr.log"));
  REQUIRE(rc == 0);
  agree(dir, std::string(pts ? "ogrcsv" : "ogrtraj") + " '" + out.string() + "' '" + csv.string() + "' crs=" + crs);
}
}  // namespace

TEST_CASE("gis: GeoPackage of the geo-trax sample has both layers with typed fields in WGS84 and provenance metadata") {
  GEOTRACK_REQUIRE_DATA(kSample);
  if (!have_gdal_programs()) {
    std::cout << "GEOTRACK-SKIPPED: ogrinfo missing (Debian gdal-bin)" << std::endl;
    return;
  }
  const auto csv = test::data_path(kSample);
  const auto in = exports::read_dataset_input(csv);
  const auto m = traffic::dataset_motion(in.table);
  test::TempDir dir;
  const auto file = dir / "U.gpkg";
  const auto rep = exports::write_gis(in, m, file, {.utc_offset_h = 9}, provenance(csv));
  CHECK(rep.status == Status::ok);
  REQUIRE(rep.files.size() == 1);
  const std::string all = ogrinfo(dir, file, "");
  CHECK(all.find("points (Point)") != std::string::npos);
  CHECK(all.find("trajectories (Line String)") != std::string::npos);
  const std::string pts = ogrinfo(dir, file, "points");
  CHECK(pts.find("Feature Count: " + std::to_string(in.table.size())) != std::string::npos);
  CHECK(pts.find("Timestamp: DateTime") != std::string::npos);
  CHECK(pts.find("Vehicle_ID: Integer64") != std::string::npos);
  CHECK(pts.find("Latitude: Real") != std::string::npos);
  CHECK(pts.find("Road_Section: String") != std::string::npos);
  CHECK(pts.find("heading_deg: Real") != std::string::npos);
  CHECK(pts.find("ID[\"EPSG\",4326]") != std::string::npos);
  CHECK(pts.find("geotrack_config_md5=0123456789abcdef0123456789abcdef") != std::string::npos);
  const std::string traj = ogrinfo(dir, file, "trajectories");
  CHECK(traj.find("Feature Count: " + std::to_string(rep.vehicles)) != std::string::npos);
  CHECK(traj.find("First_Time: DateTime") != std::string::npos);
  CHECK(traj.find("Mean_Speed: Real") != std::string::npos);
  const std::string meta = ogrinfo(dir, file, "points", "-mdd all");
  CHECK(meta.find("geotrack_local_crs=EPSG:5186") != std::string::npos);
  round_trip(dir, file, "points", csv);
  round_trip(dir, file, "trajectories", csv);
}

TEST_CASE("gis: the local CRS on request (EPSG:5186) and the refusals") {
  GEOTRACK_REQUIRE_DATA(kSample);
  if (!have_gdal_programs()) {
    std::cout << "GEOTRACK-SKIPPED: ogrinfo missing (Debian gdal-bin)" << std::endl;
    return;
  }
  const auto csv = test::data_path(kSample);
  const auto in = exports::read_dataset_input(csv);
  const auto m = traffic::dataset_motion(in.table);
  test::TempDir dir;
  exports::GisOptions o;
  o.local_crs = true, o.local_srs = "EPSG:5186", o.trajectories = false;
  (void)exports::write_gis(in, m, dir / "local.gpkg", o, provenance(csv));
  const std::string info = ogrinfo(dir, dir / "local.gpkg", "points");
  CHECK(info.find("Korea 2000 / Central Belt 2010") != std::string::npos);
  round_trip(dir, dir / "local.gpkg", "points", csv, "local");
  // a tmerc CRS given as a PROJ string
  o.local_srs = exports::proj_string(geo::epsg5186());
  (void)exports::write_gis(in, m, dir / "tm.fgb",
                           {.format = exports::GisOptions::Format::flatgeobuf,
                            .trajectories = false,
                            .local_crs = true,
                            .local_srs = o.local_srs},
                           provenance(csv));
  CHECK(ogrinfo(dir, dir / "tm.fgb", "-al").find("METHOD[\"Transverse Mercator\"") != std::string::npos);
  // GeoJSON is WGS84 only; a missing column is named
  o.format = exports::GisOptions::Format::geojson;
  CHECK_THROWS_WITH_AS((void)exports::write_gis(in, m, dir / "x.geojson", o, {}), doctest::Contains("RFC 7946"), Error);
  test::TempDir d2;
  io::write_file_atomic(d2 / "a.csv", "Vehicle_ID,Frame_Number,Latitude\n1,0,37\n");
  const auto bad = exports::read_dataset_input(d2 / "a.csv");
  CHECK_THROWS_WITH_AS((void)exports::write_gis(bad, traffic::dataset_motion(bad.table), d2 / "a.gpkg", {}, {}),
                       doctest::Contains("Longitude"), Error);
  CHECK_FALSE(std::filesystem::exists(d2 / "a.gpkg"));
}

TEST_CASE("gis: GeoJSON (RFC 7946) and FlatGeobuf write one file per layer that round-trips to the CSV") {
  GEOTRACK_REQUIRE_DATA(kSample);
  if (!have_gdal_programs()) {
    std::cout << "GEOTRACK-SKIPPED: ogrinfo missing (Debian gdal-bin)" << std::endl;
    return;
  }
  const auto csv = test::data_path(kSample);
  const auto in = exports::read_dataset_input(csv);
  const auto m = traffic::dataset_motion(in.table);
  test::TempDir dir;
  for (const auto fmt : {exports::GisOptions::Format::geojson, exports::GisOptions::Format::flatgeobuf}) {
    const bool gj = fmt == exports::GisOptions::Format::geojson;
    const auto out = dir / (gj ? "U.geojson" : "U.fgb");
    const auto rep = exports::write_gis(in, m, out, {.format = fmt}, provenance(csv));
    const auto pts = dir / (gj ? "U_points.geojson" : "U_points.fgb"),
               traj = dir / (gj ? "U_trajectories.geojson" : "U_trajectories.fgb");
    REQUIRE(std::filesystem::exists(pts));
    REQUIRE(std::filesystem::exists(traj));
    CHECK(ogrinfo(dir, pts, "-al").find("Point") != std::string::npos);
    round_trip(dir, pts, "points", csv);
    round_trip(dir, traj, "trajectories", csv);
    if (gj) {
      const std::string text = file_text(pts).substr(0, 2000);
      CHECK(text.find("\"geotrack\"") != std::string::npos);  // provenance as a foreign member
      CHECK(text.find("\"crs\"") == std::string::npos);       // RFC 7946: no crs member
    } else {
      CHECK(std::filesystem::exists(dir / "U_points.fgb.provenance.json"));
      CHECK(rep.files.size() == 4);
    }
  }
}

#else
TEST_CASE("gis: GDAL exports") { std::cout << "GEOTRACK-SKIPPED: built without GDAL (geotrack::gis)" << std::endl; }
#endif
