// SPDX-License-Identifier: MIT
/// @file Timestamp-anomaly repair on the geo-trax sample's real DJI subtitle file
/// (dji-srt/U_video_cut.srt, 151 records): a planted 2 s gap and a 100 ms step back split the clip
/// into the cut list `geotrack cut` reads; blanked timestamps are interpolated from the frame rate
/// to within 2 ms of DJI's own.
#include <doctest/doctest.h>

#include "geotrack/io/dji_srt.hpp"
#include "geotrack/wrangling/log_checks.hpp"
#include "geotrack/wrangling/recut.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("recut: the real log has no anomaly and stays one piece") {
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  const auto log = io::read_dji_srt(test::data_path("dji-srt/U_video_cut.srt"));
  REQUIRE(log.size() == 151);
  const auto pieces = wrangling::recut_at_anomalies(log, wrangling::check_flight_log(log));
  REQUIRE(pieces.size() == 1);
  CHECK(pieces[0].cut.start == log.front().frame + 1);
  CHECK(pieces[0].cut.end == log.back().frame + 1);
}

TEST_CASE("recut: a planted gap and a backwards step split the clip at the anomaly frames") {
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  auto log = io::read_dji_srt(test::data_path("dji-srt/U_video_cut.srt"));
  REQUIRE(log.size() == 151);
  for (std::size_t i = 60; i < log.size(); ++i)  // 2 s missing between frames 59 and 60
    log[i].timestamp = io::format_timestamp_ms(*io::parse_timestamp_ms(log[i].timestamp) + 2000);
  for (std::size_t i = 110; i < log.size(); ++i)  // the clock steps back 100 ms at frame 110
    log[i].timestamp = io::format_timestamp_ms(*io::parse_timestamp_ms(log[i].timestamp) - 100);
  const auto findings = wrangling::check_flight_log(log);
  const auto pieces = wrangling::recut_at_anomalies(log, findings, {.min_frames = 10});
  REQUIRE(pieces.size() == 3);
  CHECK(pieces[0].cut.start == 1);
  CHECK(pieces[0].cut.end == 60);  // log frames 0..59
  CHECK(pieces[0].ends_at == "timestamp_gap");
  CHECK(pieces[1].cut.start == 61);
  CHECK(pieces[1].cut.end == 110);  // up to frame 109 (1-based 110)
  CHECK(pieces[1].ends_at == "timestamp_backwards");
  CHECK(pieces[2].cut.start == 111);
  CHECK(pieces[2].cut.end == 151);
  // Short pieces are left out.
  CHECK(wrangling::recut_at_anomalies(log, findings, {.min_frames = 45}).size() == 2);
  // The list is what `geotrack cut --cuts` reads.
  test::TempDir dir;
  wrangling::write_recut_list(dir / "cuts.txt", pieces);
  const auto cuts = wrangling::read_cut_list(dir / "cuts.txt");
  REQUIRE(cuts.size() == 3);
  CHECK(cuts[1].start == 61);
  CHECK(cuts[1].end == 110);
  CHECK_THROWS_AS((void)wrangling::recut_at_anomalies(log, findings, {.min_frames = 0}), Error);
}

TEST_CASE("recut: blanked timestamps of the real log are interpolated from the frame rate") {
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  const auto truth = io::read_dji_srt(test::data_path("dji-srt/U_video_cut.srt"));
  auto log = truth;
  for (std::size_t i = 20; i < 50; ++i) log[i].timestamp.clear();
  log[0].timestamp.clear();
  CHECK(io::interpolate_timestamps(log, 30000.0 / 1001.0) == 31);
  std::int64_t worst = 0;
  for (std::size_t i = 0; i < log.size(); ++i)
    worst = std::max(worst,
                     std::abs(*io::parse_timestamp_ms(log[i].timestamp) - *io::parse_timestamp_ms(truth[i].timestamp)));
  CHECK(worst <= 2);  // DJI writes 33 or 34 ms steps, the frame rate gives 33.37 ms
  MESSAGE("largest interpolated timestamp error: ", worst, " ms");
  // And the repaired log passes the timestamp checks.
  for (const auto& f : wrangling::check_flight_log(log)) CHECK(f.kind.rfind("timestamp", 0) != 0);
}
