// SPDX-License-Identifier: MIT
/// @file Orthophoto cut-outs (exports/ortho_cutout.hpp) checked with GDAL's own programs
/// (gdal_translate builds the source, gdalinfo reads what we write): a real Songdo scene given a
/// north-up geotransform in EPSG:5186 around intersection U, and the rotated geotransform of
/// geodesy/geomatrix.tif. The cut-out's corners must be the source's pixel corners, its pixels
/// the source's window.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <iostream>

#include "export_support.hpp"

#if GEOTRACK_HAVE_GIS
#include "geotrack/exports/ortho_cutout.hpp"

using namespace geotrack;
using test::file_text;
using test::sh;

namespace {
bool have_gdal_programs() {
  return std::system("gdalinfo --version > /dev/null 2>&1 && gdal_translate --version > /dev/null 2>&1") == 0;
}

nlohmann::json gdalinfo(const test::TempDir& dir, const std::filesystem::path& f) {
  const auto log = dir / "gdalinfo.json";
  REQUIRE(sh("gdalinfo -json '" + f.string() + "'", log) == 0);
  return nlohmann::json::parse(file_text(log));
}

/// Source geotransform applied to pixel (px, py).
std::array<double, 2> at(const std::array<double, 6>& g, double px, double py) {
  return {g[0] + px * g[1] + py * g[2], g[3] + px * g[4] + py * g[5]};
}

std::vector<unsigned char> read_window(const std::filesystem::path& f, int x0, int y0, int w, int h) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset, exports::detail::GdalDatasetCloser> d(
      static_cast<GDALDataset*>(GDALOpen(f.string().c_str(), GA_ReadOnly)));
  REQUIRE(d);
  std::vector<unsigned char> v(static_cast<std::size_t>(w * h * d->GetRasterCount()));
  REQUIRE(d->RasterIO(GF_Read, x0, y0, w, h, v.data(), w, h, GDT_Byte, d->GetRasterCount(), nullptr, 0, 0, 0,
                      nullptr) == CE_None);
  return v;
}

/// gdalinfo's corners of `file` equal the source pixel corners of the window.
void check_corners(const test::TempDir& dir, const exports::Cutout& c, const std::array<double, 6>& src_gt) {
  const auto j = gdalinfo(dir, c.file);
  CHECK(j["size"][0] == c.width);
  CHECK(j["size"][1] == c.height);
  for (int k = 0; k < 6; ++k)
    CHECK(j["geoTransform"][k].get<double>() ==
          doctest::Approx(c.geotransform[static_cast<std::size_t>(k)]).epsilon(1e-12));
  const auto ul = at(src_gt, c.x0, c.y0), lr = at(src_gt, c.x0 + c.width, c.y0 + c.height);
  // gdalinfo prints the corners to the millimetre: equal up to its rounding.
  const auto mm = [](const nlohmann::json& v, double want) {
    return std::abs(v.get<double>() - want) <= 0.0005 + 1e-9;
  };
  CHECK(mm(j["cornerCoordinates"]["upperLeft"][0], ul[0]));
  CHECK(mm(j["cornerCoordinates"]["upperLeft"][1], ul[1]));
  CHECK(mm(j["cornerCoordinates"]["lowerRight"][0], lr[0]));
  CHECK(mm(j["cornerCoordinates"]["lowerRight"][1], lr[1]));
}
}  // namespace

TEST_CASE("ortho cut-out: a Songdo scene in EPSG:5186 checked with gdalinfo") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  if (!have_gdal_programs()) {
    std::cout << "GEOTRACK-SKIPPED: gdalinfo / gdal_translate (Debian gdal-bin) not installed" << std::endl;
    return;
  }
  test::TempDir dir;
  // Intersection U of songdo_intersections.json at pixel (1900.3, 1000.7) of the 3840 x 2160
  // scene, 0.1 m per pixel.
  const double lat = 37.38862, lon = 126.66307;
  OGRSpatialReference wgs, korea;
  wgs.SetWellKnownGeogCS("WGS84"), wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  korea.importFromEPSG(5186), korea.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> t(OGRCreateCoordinateTransformation(&wgs, &korea));
  double e = lon, n = lat;
  REQUIRE(t->Transform(1, &e, &n));
  const double ulx = e - 1900.3 * 0.1, uly = n + 1000.7 * 0.1;
  const auto src = dir / "songdo.tif";
  char cmd[1024];
  std::snprintf(cmd, sizeof cmd, "gdal_translate -q -of GTiff -a_srs EPSG:5186 -a_ullr %.6f %.6f %.6f %.6f '%s' '%s'",
                ulx, uly, ulx + 384.0, uly - 216.0, test::data_path("songdo-scenes/00003.jpg").c_str(), src.c_str());
  REQUIRE(sh(cmd, dir / "translate.log") == 0);
  const auto sj = gdalinfo(dir, src);
  std::array<double, 6> gt{};
  for (int k = 0; k < 6; ++k) gt[static_cast<std::size_t>(k)] = sj["geoTransform"][k].get<double>();
  // U (inside), a location 150 m east of U (crosses the right edge), J (1.8 km away: outside).
  const double east_lon = lon + 150.0 / (111320.0 * std::cos(lat * M_PI / 180.0));
  const std::vector<exports::CutoutLocation> locs{{"U", lat, lon}, {"edge", lat, east_lon}, {"J", 37.38815, 126.64189}};
  const auto cuts = exports::ortho_cutouts(src, locs, dir / "out", {.size_m = 100});
  REQUIRE(cuts.size() == 3);
  const auto& u = cuts[0];
  CHECK(u.status == Status::ok);
  CHECK_FALSE(u.clipped);
  CHECK(u.centre_px == doctest::Approx(1900.3).epsilon(1e-6));
  CHECK(u.centre_py == doctest::Approx(1000.7).epsilon(1e-6));
  CHECK(u.width == 1000);
  CHECK(u.height == 1000);
  CHECK(u.x0 == 1400);  // round(1900.3 - 500)
  CHECK(u.y0 == 501);   // round(1000.7 - 500)
  check_corners(dir, u, gt);
  CHECK(read_window(u.file, 0, 0, u.width, u.height) == read_window(src, u.x0, u.y0, u.width, u.height));
  const auto uj = gdalinfo(dir, u.file);
  CHECK(uj["coordinateSystem"]["wkt"].get<std::string>().find("Korea 2000") != std::string::npos);
  CHECK(uj["bands"].size() == 3);
  const auto& edge = cuts[1];
  CHECK(edge.status == Status::ok);
  CHECK(edge.clipped);
  CHECK(edge.x0 + edge.width == 3840);
  CHECK(edge.height == 1000);
  check_corners(dir, edge, gt);
  CHECK(cuts[2].status == Status::degenerate);
  CHECK_FALSE(std::filesystem::exists(dir / "out" / "J.tif"));
  CHECK_THROWS_AS((void)exports::ortho_cutouts(src, locs, dir / "out", {.size_m = 0}), Error);
}

TEST_CASE("ortho cut-out: a rotated geotransform is kept (geomatrix.tif)") {
  GEOTRACK_REQUIRE_DATA("geodesy/geomatrix.tif");
  if (!have_gdal_programs()) {
    std::cout << "GEOTRACK-SKIPPED: gdalinfo (Debian gdal-bin) not installed" << std::endl;
    return;
  }
  test::TempDir dir;
  const auto src = test::data_path("geodesy/geomatrix.tif");
  const auto sj = gdalinfo(dir, src);
  std::array<double, 6> gt{};
  for (int k = 0; k < 6; ++k) gt[static_cast<std::size_t>(k)] = sj["geoTransform"][k].get<double>();
  REQUIRE(gt[2] != 0);  // rotated
  // The location of source pixel (10.2, 9.6), in WGS84.
  const auto p = at(gt, 10.2, 9.6);
  OGRSpatialReference wgs, utm;
  wgs.SetWellKnownGeogCS("WGS84"), wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  utm.importFromEPSG(32611), utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> t(OGRCreateCoordinateTransformation(&utm, &wgs));
  double lon = p[0], lat = p[1];
  REQUIRE(t->Transform(1, &lon, &lat));
  const double step = std::hypot(gt[1], gt[4]);
  const auto cuts = exports::ortho_cutouts(src, {{"mid", lat, lon}}, dir / "out", {.size_m = 8 * step});
  REQUIRE(cuts.size() == 1);
  const auto& c = cuts[0];
  CHECK(c.status == Status::ok);
  CHECK(c.centre_px == doctest::Approx(10.2).epsilon(1e-6));
  CHECK(c.centre_py == doctest::Approx(9.6).epsilon(1e-6));
  CHECK(c.width == 8);
  CHECK(c.x0 == 6);                   // round(10.2 - 4)
  CHECK(c.y0 == 6);                   // round(5.6)
  CHECK(c.geotransform[2] == gt[2]);  // the rotation terms are the source's
  CHECK(c.geotransform[4] == gt[4]);
  check_corners(dir, c, gt);
  const auto cj = gdalinfo(dir, c.file);
  CHECK(cj["metadata"][""]["AREA_OR_POINT"] == "Point");  // PixelIsPoint kept
  CHECK(read_window(c.file, 0, 0, c.width, c.height) == read_window(src, c.x0, c.y0, c.width, c.height));
}
#endif
