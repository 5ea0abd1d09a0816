// SPDX-License-Identifier: MIT
/// @file Orthophoto affine sources (text, centre file, GeoTIFF tags) and the georeferencing chain.
#include <doctest/doctest.h>

#include "geotrack/core/text.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/geotiff.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/io/transforms.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("GeoTIFF tags of a rotated PixelIsPoint raster give the GDAL geotransform") {
  GEOTRACK_REQUIRE_DATA("geodesy/geomatrix.tif");
  const geo::GeoTiffTags t = geo::read_geotiff_tags(test::data_path("geodesy/geomatrix.tif"));
  CHECK(t.model_transformation.size() == 16);
  CHECK(t.raster_is_point);
  // GDAL reports (1841001.75, 1.5, -5, 1144003.25, -5, -1.5) for this file: the corner of pixel
  // (0, 0), i.e. the raw PixelIsPoint tags shifted by half a pixel.
  const geo::OrthoAffine gdal = geo::affine_from_geotiff(t, true);
  CHECK(gdal.lng0 == doctest::Approx(1841001.75));
  CHECK(gdal.dlng == 1.5);
  CHECK(gdal.skew_x == -5);
  CHECK(gdal.lat0 == doctest::Approx(1144003.25));
  CHECK(gdal.skew_y == -5);  // the reference would read index 2 here (0): the rotation lost
  CHECK(gdal.dlat == -1.5);
  const geo::OrthoAffine raw = geo::affine_from_geotiff(t);
  CHECK(raw.lng0 == doctest::Approx(1841001.75 + 0.5 * (1.5 - 5)));
  CHECK(raw.lat0 == doctest::Approx(1144003.25 + 0.5 * (-5 - 1.5)));
}

TEST_CASE("GeoTIFF reader rejects non-TIFF and truncated files") {
  test::TempDir dir;
  io::write_file_atomic(dir / "a.tif", "hello world");
  CHECK_THROWS_WITH_AS((void)geo::read_geotiff_tags(dir / "a.tif"), doctest::Contains("not a TIFF"), Error);
  io::write_file_atomic(dir / "b.tif", std::string("II*\0\x40\0\0\0", 8));
  CHECK_THROWS_WITH_AS((void)geo::read_geotiff_tags(dir / "b.tif"), doctest::Contains("truncated"), Error);
  CHECK_THROWS_AS((void)geo::affine_from_geotiff(geo::GeoTiffTags{}), Error);
  geo::GeoTiffTags tp;
  tp.model_tiepoint = {0, 0, 0, 126.5, 37.5, 0};
  tp.model_pixel_scale = {1e-6, 2e-6, 0};
  const auto a = geo::affine_from_geotiff(tp);
  CHECK(a.lng0 == 126.5);
  CHECK(a.lat0 == 37.5);
  CHECK(a.dlat == -2e-6);
}

TEST_CASE("Orthophoto text file and centre file") {
  test::TempDir dir;
  io::write_file_atomic(dir / "o.txt", "126.1 37.2 1e-6 -2e-6\n");
  const auto a = geo::read_ortho_text(dir / "o.txt");
  CHECK(a.skew_x == 0);
  CHECK(a.dlat == -2e-6);
  io::write_file_atomic(dir / "o5.txt", "1 2 3 4 5\n");
  CHECK_THROWS_WITH_AS((void)geo::read_ortho_text(dir / "o5.txt"), doctest::Contains("found 5"), Error);
  io::write_file_atomic(dir / "bad.txt", "1 2 x 4\n");
  CHECK_THROWS_WITH_AS((void)geo::read_ortho_text(dir / "bad.txt"), doctest::Contains("bad.txt:1: field 'dlng'"),
                       Error);
  io::write_file_atomic(dir / "c.txt", "8000, 9000\n");
  const Vec2 c = geo::read_ortho_center(dir / "c.txt");
  const geo::OrthoAffine large{126.0, 38.0, 1e-6, -1e-6, 1e-9, 2e-9};
  const auto cut = geo::affine_from_center(large, c, 15000, 8000);
  CHECK(cut.lng0 == doctest::Approx(126.0 + 500 * 1e-6 + 1500 * 1e-9).epsilon(1e-15));
  CHECK(cut.lat0 == doctest::Approx(38.0 - 1500 * 1e-6 + 500 * 2e-9).epsilon(1e-15));
  CHECK(cut.dlng == doctest::Approx(1e-6 * 15000.0 / 8000.0));
  // The cut-out's centre pixel maps where the large orthophoto's centre point does.
  const Vec2 ll_cut = cut.lat_lon({4000, 4000});
  const Vec2 ll_large = large.lat_lon({8000, 9000});
  CHECK(ll_cut.x() == doctest::Approx(ll_large.x()).epsilon(1e-14));
  CHECK(ll_cut.y() == doctest::Approx(ll_large.y()).epsilon(1e-14));
}

TEST_CASE("Chain composes H_master->ortho with H_ref->master and maps points to infinity as NaN") {
  Homography a = Homography::Identity(), b = Homography::Identity();
  a(0, 2) = 10;
  b(1, 1) = 2;
  const geo::Chain chain(geo::ortho_from_ref(a, b), {126.0, 37.0, 1e-6, -1e-6, 0, 0});
  const auto g = chain.georeference({1, 2});
  CHECK(g.ortho.x() == 11);
  CHECK(g.ortho.y() == 4);
  CHECK(g.lat_deg == doctest::Approx(37.0 - 4e-6));
  Homography inf = Homography::Identity();
  inf(2, 2) = 0;
  const auto bad = geo::Chain(inf, {}).georeference({0, 0});
  CHECK(!bad.ok);
  CHECK(std::isnan(bad.local.x()));
}
