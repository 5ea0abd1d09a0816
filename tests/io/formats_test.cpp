// SPDX-License-Identifier: MIT
/// @file Tests of the homography files and the YOLO box files, on the real geo-trax sample too.
#include <doctest/doctest.h>

#include "geotrack/io/transforms.hpp"
#include "geotrack/io/yolo.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("vid_transf and geo_transf files round-trip and reject malformed rows") {
  test::TempDir dir;
  io::FrameHomographies hs;
  Homography h = Homography::Identity();
  h(0, 2) = 1.0 / 3.0;
  hs[1] = h;
  hs[5] = Homography::Identity();
  io::write_vid_transf(dir / "v_vid_transf.txt", hs);
  const auto back = io::read_vid_transf(dir / "v_vid_transf.txt");
  REQUIRE(back.size() == 2);
  CHECK(back.at(1)(0, 2) == doctest::Approx(1.0 / 3.0).epsilon(1e-15));
  io::write_geo_transf(dir / "g.txt", h);
  CHECK(io::read_geo_transf(dir / "g.txt") == h);  // %.20g round-trips exactly
  io::write_file_atomic(dir / "bad.txt", "1,1,0,0,0,1,0,0,0\n");
  CHECK_THROWS_WITH_AS((void)io::read_vid_transf(dir / "bad.txt"), doctest::Contains("bad.txt:1: expected 10"), Error);
  io::write_file_atomic(dir / "bad8.txt", "1,0,0,0,1,0,0,0\n");
  CHECK_THROWS_WITH_AS((void)io::read_geo_transf(dir / "bad8.txt"), doctest::Contains("found 8"), Error);
}

TEST_CASE("The geo-trax sample's homography files parse") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut_vid_transf.txt");
  const auto hs = io::read_vid_transf(test::data_path("geotrax-U/results-full/U_video_cut_vid_transf.txt"));
  CHECK(hs.size() == 149);
  CHECK(hs.begin()->first == 1);
  CHECK(hs.rbegin()->first == 149);
  const Homography g = io::read_geo_transf(test::data_path("geotrax-U/results-full/U_video_cut_geo_transf.txt"));
  CHECK(g(0, 2) == doctest::Approx(1099.6459149465281371));
}

TEST_CASE("YOLO labels convert to pixel boxes and report bad lines") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.txt");
  const auto dets = io::read_yolo_labels(test::data_path("songdo-scenes/00003.txt"), 3840, 2160);
  CHECK(dets.size() == 69);
  CHECK(dets[0].box.cx == doctest::Approx(0.962075 * 3840));
  CHECK(dets[0].score == 1.0);
  test::TempDir dir;
  io::write_file_atomic(dir / "l.txt", "0 0.5 0.5 0.1 0.1\n1 0.5 abc 0.1 0.1\n");
  CHECK_THROWS_WITH_AS((void)io::read_yolo_labels(dir / "l.txt", 100, 100),
                       doctest::Contains("l.txt:2: field 'yc': not a number (value 'abc')"), Error);
  io::write_yolo_labels(dir / "o.txt", dets, 3840, 2160, true);
  const auto again = io::read_yolo_labels(dir / "o.txt", 3840, 2160);
  CHECK(again.size() == dets.size());
  CHECK(again[3].box.w == doctest::Approx(dets[3].box.w).epsilon(1e-5));
}
