// SPDX-License-Identifier: MIT
/// @file The georeferencing-asset tools of geo-trax 1.1 through the built program:
/// `overlay-segmentation` draws the lanes of scene 00003's segmentation (`geotrack layout
/// --to-segmentation`) on the real Songdo frame; `ortho-cutout` cuts intersection U out of a
/// GeoTIFF that gdal_translate built from that frame (gdalinfo reads the result).
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <iostream>

#include "cli_support.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/segmentation.hpp"

using namespace geotrack;

TEST_CASE("overlay-segmentation: every lane of scene 00003 is tinted and the rest of the frame is untouched") {
  GEOTRACK_REQUIRE_FILE(test::geotrack_exe().string());
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  test::TempDir dir;
  REQUIRE(test::run_geotrack("-q layout --builtin 00003 -o '" + (dir / "b.layout").string() + "' --to-segmentation '" +
                                 (dir / "seg.csv").string() + "'",
                             dir / "a.log") == 0);
  const auto scene = test::data_path("songdo-scenes/00003.jpg").string();
  REQUIRE(test::run_geotrack("overlay-segmentation '" + scene + "' --segmentation '" + (dir / "seg.csv").string() +
                                 "' --max-side 0 -o '" + (dir / "o.png").string() + "'",
                             dir / "b.log") == 0);
  const cv::Mat src = cv::imread(scene, cv::IMREAD_COLOR), out = cv::imread((dir / "o.png").string(), cv::IMREAD_COLOR);
  REQUIRE(out.size() == src.size());
  const auto seg = io::read_segmentation(dir / "seg.csv");
  REQUIRE(seg.lanes.size() > 5);
  CHECK(test::slurp(dir / "b.log").find(std::to_string(seg.lanes.size()) + " lanes drawn (0 outside") !=
        std::string::npos);
  // Inside each lane (a point 30 % of the way from the centroid to a corner: clear of the label; the
  // first corner whose point lies in the image, as lanes run past the frame's edge) the colour changed.
  const auto in_image = [&](const Vec2& q) { return q.x() >= 0 && q.y() >= 0 && q.x() < src.cols && q.y() < src.rows; };
  for (const auto& l : seg.lanes) {
    Vec2 c(0, 0);
    for (const auto& q : l.corners) c += q / 4.0;
    std::size_t k = 0;
    while (k < 3 && !in_image(c + 0.3 * (l.corners[k] - c))) ++k;
    const Vec2 p = c + 0.3 * (l.corners[k] - c);
    CAPTURE(l.section);
    REQUIRE(in_image(p));
    const cv::Vec3b a = src.at<cv::Vec3b>(static_cast<int>(p.y()), static_cast<int>(p.x())),
                    b = out.at<cv::Vec3b>(static_cast<int>(p.y()), static_cast<int>(p.x()));
    CHECK(cv::norm(cv::Vec3d(a) - cv::Vec3d(b)) > 5);
  }
  // Far from every lane (no corner or edge within 40 px: sampled on a grid) the pixels are the source's
  // (up to PNG-exact copies of the decoded JPEG).
  std::size_t far = 0, same = 0;
  for (int y = 5; y < src.rows; y += 37)
    for (int x = 5; x < src.cols; x += 37) {
      bool near = seg.find(Vec2(x, y)) >= 0;
      for (const auto& l : seg.lanes)
        for (std::size_t k = 0; k < 4 && !near; ++k) {
          const Vec2 a = l.corners[k], b = l.corners[(k + 1) % 4], p(x, y);
          const double t = std::clamp((p - a).dot(b - a) / std::max(1e-9, (b - a).squaredNorm()), 0.0, 1.0);
          near = (a + t * (b - a) - p).norm() < 40;
        }
      if (near) continue;
      ++far;
      same += src.at<cv::Vec3b>(y, x) == out.at<cv::Vec3b>(y, x);
    }
  REQUIRE(far > 500);
  CHECK(same == far);
  // A bad segmentation row is named.
  io::write_file_atomic(dir / "bad.csv", "Section,Lane,tlx,tly,blx,bly,brx,bry,trx,try\nA,1,0,0,10,0,10,10,0\n");
  CHECK(test::run_geotrack("overlay-segmentation '" + scene + "' --segmentation '" + (dir / "bad.csv").string() +
                               "' -o '" + (dir / "x.png").string() + "'",
                           dir / "c.log") != 0);
  CHECK(test::slurp(dir / "c.log").find("bad.csv:2") != std::string::npos);
}

TEST_CASE("ortho-cutout: intersection U cut out of a GeoTIFF in EPSG:5186") {
  GEOTRACK_REQUIRE_FILE(test::geotrack_exe().string());
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  if (std::system("gdalinfo --version > /dev/null 2>&1 && gdal_translate --version > /dev/null 2>&1 && command -v "
                  "cs2cs > /dev/null 2>&1") != 0) {
    std::cout << "GEOTRACK-SKIPPED: gdalinfo / gdal_translate (gdal-bin) or cs2cs (proj-bin) not installed"
              << std::endl;
    return;
  }
  test::TempDir dir;
  // EPSG:5186 coordinates of U (cs2cs takes latitude first and prints northing first).
  REQUIRE(
      std::system(("echo '37.38862 126.66307' | cs2cs -f %.4f EPSG:4326 EPSG:5186 > '" + (dir / "u.txt").string() + "'")
                      .c_str()) == 0);
  const std::string u_text = test::slurp(dir / "u.txt");
  const auto f = io::split_fields(io::trim(u_text));
  REQUIRE(f.size() >= 2);
  const double n = std::stod(std::string(f[0])), e = std::stod(std::string(f[1]));
  const double ulx = e - 1920 * 0.1, uly = n + 1080 * 0.1;  // U at the frame centre, 0.1 m/px
  char cmd[1024];
  std::snprintf(cmd, sizeof cmd,
                "gdal_translate -q -a_srs EPSG:5186 -a_ullr %.4f %.4f %.4f %.4f '%s' '%s' > /dev/null 2>&1", ulx, uly,
                ulx + 384, uly - 216, test::data_path("songdo-scenes/00003.jpg").c_str(), (dir / "o.tif").c_str());
  REQUIRE(std::system(cmd) == 0);
  io::write_file_atomic(dir / "c.json", R"({"U": [37.38862, 126.66307], "J": [37.38815, 126.64189]})");
  REQUIRE(test::run_geotrack("ortho-cutout '" + (dir / "o.tif").string() + "' --centres '" + (dir / "c.json").string() +
                                 "' --size 50 -o '" + (dir / "cut").string() + "'",
                             dir / "a.log") == 0);
  const auto log = test::slurp(dir / "a.log");
  CHECK(log.find("J: outside the orthophoto") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "cut" / "J.tif"));
  REQUIRE(
      std::system(("gdalinfo -json '" + (dir / "cut" / "U.tif").string() + "' > '" + (dir / "i.json").string() + "'")
                      .c_str()) == 0);
  const auto j = nlohmann::json::parse(test::slurp(dir / "i.json"));
  CHECK(j["size"][0] == 500);
  CHECK(j["size"][1] == 500);
  // The window starts at round(1920 - 250) = 1670, round(1080 - 250) = 830.
  // gdalinfo prints the corners to the millimetre.
  CHECK(std::abs(j["cornerCoordinates"]["upperLeft"][0].get<double>() - (ulx + 1670 * 0.1)) <= 0.0005 + 1e-9);
  CHECK(std::abs(j["cornerCoordinates"]["upperLeft"][1].get<double>() - (uly - 830 * 0.1)) <= 0.0005 + 1e-9);
  CHECK(std::abs(j["cornerCoordinates"]["lowerRight"][0].get<double>() - (ulx + 2170 * 0.1)) <= 0.0005 + 1e-9);
  CHECK(j["geoTransform"][0].get<double>() == doctest::Approx(ulx + 1670 * 0.1).epsilon(1e-12));
  // Nothing on the orthophoto: an error naming it.
  io::write_file_atomic(dir / "far.json", R"({"J": [37.38815, 126.64189]})");
  CHECK(test::run_geotrack("ortho-cutout '" + (dir / "o.tif").string() + "' --centres '" + (dir / "far.json").string() +
                               "' -o '" + (dir / "cut2").string() + "'",
                           dir / "b.log") != 0);
  CHECK(test::slurp(dir / "b.log").find("o.tif") != std::string::npos);
}
