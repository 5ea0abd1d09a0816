// SPDX-License-Identifier: MIT
/// @file CRS test vectors (PROJ / GeographicLib, ../shared/data/geodesy) to 1 mm, round trips,
/// UTM and general transverse Mercator definitions, CRS names.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include "geotrack/geo/crs.hpp"
#include "geotrack/core/rng.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("EPSG:5186 equals the PROJ and GeographicLib test vectors to 1 mm") {
  GEOTRACK_REQUIRE_DATA("geodesy/test_vectors_epsg5186.csv");
  std::ifstream in(test::data_path("geodesy/test_vectors_epsg5186.csv"));
  std::string line;
  std::getline(in, line);
  const geo::TransverseMercatorCrs crs = geo::epsg5186();
  int n = 0;
  double worst = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string f[6];
    for (auto& x : f) std::getline(s, x, ',');
    const double lat = std::stod(f[0]), lon = std::stod(f[1]);
    const Vec2 en = crs.forward(lat, lon);
    INFO(line);
    for (int k : {2, 4}) {
      CHECK(std::abs(en.x() - std::stod(f[k])) < 1e-3);
      CHECK(std::abs(en.y() - std::stod(f[k + 1])) < 1e-3);
      worst = std::max({worst, std::abs(en.x() - std::stod(f[k])), std::abs(en.y() - std::stod(f[k + 1]))});
    }
    const Vec2 back = crs.inverse(en);
    CHECK(std::abs(back.x() - lat) < 1e-11);
    CHECK(std::abs(back.y() - lon) < 1e-11);
    ++n;
  }
  MESSAGE(n << " vectors, worst " << worst * 1000 << " mm (vectors printed to 0.1 mm)");
  CHECK(n == 7);
}

TEST_CASE("The fast series equals GeographicLib's Forward to 1e-8 m") {
  Rng rng(11);
  double worst = 0;
  for (const auto& crs :
       {geo::epsg5186(), geo::utm(31, true), geo::crs_from_name("tmerc:6378388,297,45,10,0.9996,100,200")}) {
    const double lon0 = crs.options().lon0_deg;
    for (int i = 0; i < 5000; ++i) {
      const double lat = -88 + 176 * rng.uniform01(), lon = lon0 - 29 + 58 * rng.uniform01();
      const Vec2 a = crs.forward(lat, lon), b = crs.forward_geographiclib(lat, lon);
      worst = std::max(worst, (a - b).norm());
    }
    CHECK(crs.forward(10, lon0 + 100).x() == crs.forward_geographiclib(10, lon0 + 100).x());  // falls back
  }
  MESSAGE("worst fast-series vs GeographicLib difference " << worst << " m");
  CHECK(worst < 1e-8);
}

TEST_CASE("WGS84 to local and back round-trips over Songdo and far away") {
  Rng rng(7);
  const geo::TransverseMercatorCrs crs = geo::epsg5186();
  for (int i = 0; i < 1000; ++i) {
    const double lat = 37.3 + 0.2 * rng.uniform01(), lon = 126.55 + 0.2 * rng.uniform01();
    const Vec2 back = crs.inverse(crs.forward(lat, lon));
    CHECK(std::abs(back.x() - lat) < 1e-12);
    CHECK(std::abs(back.y() - lon) < 1e-12);
  }
  const geo::TransverseMercatorCrs utm = geo::utm(56, false);
  const Vec2 b = utm.inverse(utm.forward(-33.8688, 151.2093));
  CHECK(b.x() == doctest::Approx(-33.8688).epsilon(1e-13));
  CHECK(b.y() == doctest::Approx(151.2093).epsilon(1e-13));
}

TEST_CASE("UTM zones and a general transverse Mercator agree with cs2cs and TransverseMercatorProj") {
  // cs2cs -f %.6f EPSG:4326 EPSG:326zz / 327zz (PROJ 9.1.1)
  struct V {
    int zone;
    bool north;
    double lat, lon, e, n;
  };
  for (const V& v : {V{52, true, 37.39, 126.64, 291078.150909, 4140751.380541},
                     V{56, false, -33.8688, 151.2093, 334368.633648, 6250948.345385},
                     V{30, true, 51.4778, -0.0014, 708220.893119, 5707224.827113}}) {
    const Vec2 en = geo::utm(v.zone, v.north).forward(v.lat, v.lon);
    CHECK(std::abs(en.x() - v.e) < 1e-3);
    CHECK(std::abs(en.y() - v.n) < 1e-3);
  }
  // TransverseMercatorProj -s -l 3 -k 0.9996 -e 6378388 1/297: (48.8584, 2.2945) -> (-51750.451816, 5412062.048822)
  const auto tm = geo::crs_from_name("tmerc:6378388,297,0,3,0.9996,0,0");
  const Vec2 en = tm.forward(48.8584, 2.2945);
  CHECK(std::abs(en.x() - -51750.451816) < 1e-3);
  CHECK(std::abs(en.y() - 5412062.048822) < 1e-3);
  CHECK(geo::crs_from_name("EPSG:5186").options().lon0_deg == 127);
  CHECK(geo::crs_from_name("epsg:5187").options().lon0_deg == 129);
  CHECK(geo::crs_from_name("epsg:32652").options().k0 == 0.9996);
  CHECK_THROWS_WITH_AS((void)geo::crs_from_name("epsg:4326"), doctest::Contains("unsupported EPSG"), Error);
  CHECK_THROWS_WITH_AS((void)geo::crs_from_name("tmerc:1,2,3"), doctest::Contains("7 numbers"), Error);
  CHECK_THROWS_AS((void)geo::utm(61, true), Error);
  CHECK_THROWS_AS(geo::TransverseMercatorCrs({.k0 = 0}), Error);
}
