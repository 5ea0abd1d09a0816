// SPDX-License-Identifier: MIT
/// @file Row-for-row parity of BoT-SORT and ByteTrack with the reference tracker's outputs on
/// tracker-golden-synth (Ultralytics 8.0.202's tracker run on it).
#include "golden_support.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
const std::filesystem::path kDir = "tracker-golden-synth";

struct Golden {
  std::map<FrameIndex, Detections> frames;
  FrameIndex last = 59;
};
Golden load() {
  Golden g;
  g.frames = io::detections_by_frame(io::read_mot(test::data_path(kDir / "det.txt")));
  return g;
}
}  // namespace

TEST_CASE("golden synth: BoT-SORT without GMC reproduces the reference rows") {
  GEOTRACK_REQUIRE_DATA(kDir / "trk_botsort_nogmc.txt");
  const Golden g = load();
  tracking::BotSort<> t;
  const auto rows = test::run_frames(t, g.frames, g.last, [](FrameIndex) { return nullptr; });
  const auto c = test::compare_rows(io::read_mot(test::data_path(kDir / "trk_botsort_nogmc.txt")), rows);
  MESSAGE("nogmc rows " << c.rows_got << "/" << c.rows_ref << " max box err " << c.max_box_err);
  test::check_parity(c);
}

TEST_CASE("golden synth: BoT-SORT with the true warps reproduces the reference rows") {
  GEOTRACK_REQUIRE_DATA(kDir / "trk_botsort_truewarp.txt");
  const Golden g = load();
  tracking::BotSort<tracking::ExternalWarps> t(
      {}, tracking::ExternalWarps(io::read_warps(test::data_path(kDir / "true_warps.txt"))));
  std::vector<FrameIndex> ks(static_cast<std::size_t>(g.last + 1));
  for (FrameIndex k = 0; k <= g.last; ++k) ks[static_cast<std::size_t>(k)] = k;
  const auto rows =
      test::run_frames(t, g.frames, g.last, [&](FrameIndex k) { return &ks[static_cast<std::size_t>(k)]; });
  const auto c = test::compare_rows(io::read_mot(test::data_path(kDir / "trk_botsort_truewarp.txt")), rows);
  MESSAGE("truewarp rows " << c.rows_got << "/" << c.rows_ref << " max box err " << c.max_box_err);
  test::check_parity(c);
}

TEST_CASE("golden synth: ByteTrack reproduces the reference rows") {
  GEOTRACK_REQUIRE_DATA(kDir / "trk_bytetrack.txt");
  const Golden g = load();
  tracking::ByteTrack t;
  const auto rows = test::run_frames(t, g.frames, g.last, [](FrameIndex) { return nullptr; });
  const auto c = test::compare_rows(io::read_mot(test::data_path(kDir / "trk_bytetrack.txt")), rows);
  MESSAGE("bytetrack rows " << c.rows_got << "/" << c.rows_ref << " max box err " << c.max_box_err);
  test::check_parity(c);
}
