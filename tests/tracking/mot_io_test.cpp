// SPDX-License-Identifier: MIT
/// @file MOTChallenge files: track output format (4 / 6 decimals, 1-based frames), read back,
/// warp files round trip, and the golden files' layouts.
#include "geotrack/io/mot.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("mot io: track rows are written 1-based with 4 and 6 decimals and read back 0-based") {
  test::TempDir dir;
  const std::vector<io::MotTrackRow> rows = {{0, 1, Box{12.5, 20.25, 5, 10.5}, 0.7236, 2},
                                             {4, 17, Box{1, 1, 2, 2}, 1.0, 0}};
  io::write_mot_tracks(dir / "t.txt", rows);
  CHECK(io::read_file(dir / "t.txt") ==
        "1,1,10.0000,15.0000,5.0000,10.5000,0.723600,2\n5,17,0.0000,0.0000,2.0000,2.0000,1.000000,0\n");
  const io::MotTable t = io::read_mot(dir / "t.txt");
  REQUIRE(t.size() == 2);
  CHECK(t.frame[1] == 4);
  CHECK(t.id[1] == 17);
  CHECK(t.box(0).cx == doctest::Approx(12.5));
  CHECK(t.class_id[0] == 2);
  CHECK(t.extra[0] == -1);
}

TEST_CASE("mot io: warp files round trip and reject malformed rows") {
  test::TempDir dir;
  std::map<FrameIndex, tracking::Affine2> w;
  w[0] = tracking::identity_warp();
  w[5] = tracking::identity_warp();
  w[5](0, 2) = 1.602533, w[5](1, 0) = 0.000120179324;
  io::write_warps(dir / "w.txt", w);
  CHECK(io::read_file(dir / "w.txt") == "1 1 0 0 0 1 0\n6 1 0 1.602533 0.000120179324 1 0\n");
  const auto back = io::read_warps(dir / "w.txt");
  REQUIRE(back.size() == 2);
  CHECK(back.at(5)(0, 2) == 1.602533);
  io::write_file_atomic(dir / "bad.txt", "1 1 0 0 0 1\n");
  CHECK_THROWS_WITH_AS((void)io::read_warps(dir / "bad.txt"), doctest::Contains("bad.txt:1"), Error);
  io::write_file_atomic(dir / "rep.txt", "1 1 0 0 0 1 0\n1 1 0 0 0 1 0\n");
  CHECK_THROWS_WITH_AS((void)io::read_warps(dir / "rep.txt"), doctest::Contains("repeated"), Error);
}

TEST_CASE("mot io: the golden files' layouts") {
  GEOTRACK_REQUIRE_DATA("tracker-golden-synth/trk_botsort_gmc.txt");
  const io::MotTable det = io::read_mot(test::data_path("tracker-golden-synth/det.txt"));
  CHECK(det.size() == 624);
  CHECK(det.id[0] == -1);
  CHECK(det.frame[0] == 0);
  const io::MotTable trk = io::read_mot(test::data_path("tracker-golden-synth/trk_botsort_gmc.txt"));
  CHECK(trk.extra[0] == 0);  // 9th column: detection index
  const auto frames = io::detections_by_frame(det);
  CHECK(frames.size() == 59);  // frame 45 has no detections
  CHECK(frames.count(44) == 0);
}
