// SPDX-License-Identifier: MIT
/// @file DJI SRT parsing against the real geo-trax flight log, the older layout, and bad blocks.
#include <doctest/doctest.h>

#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("The reconstructed SRT of the sample parses back to its flight-log CSV exactly") {
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  GEOTRACK_REQUIRE_DATA("geotrax-U/U_video_cut_flightlog.csv");
  const auto log = io::read_dji_srt(test::data_path("dji-srt/U_video_cut.srt"));
  REQUIRE(log.size() == 151);
  CHECK(log.front().frame == 0);
  CHECK(log.back().frame == 150);
  test::TempDir dir;
  io::write_flight_log(dir / "log.csv", log);
  CHECK(io::read_file(dir / "log.csv") == io::read_file(test::data_path("geotrax-U/U_video_cut_flightlog.csv")));
  // The CSV reader gives back the same records, and SRT -> CSV -> SRT -> CSV is stable.
  const auto again = io::read_flight_log(test::data_path("geotrax-U/U_video_cut_flightlog.csv"));
  REQUIRE(again.size() == log.size());
  CHECK(*again[17].latitude == *log[17].latitude);
  io::write_dji_srt(dir / "back.srt", again);
  io::write_flight_log(dir / "log2.csv", io::read_dji_srt(dir / "back.srt"));
  CHECK(io::read_file(dir / "log2.csv") == io::read_file(dir / "log.csv"));
}

TEST_CASE("The older DJI layout parses with its fields mapped") {
  GEOTRACK_REQUIRE_DATA("dji-srt/older_dji_layout.srt");
  const auto log = io::read_dji_srt(test::data_path("dji-srt/older_dji_layout.srt"), {.fps = 30.0});
  REQUIRE(log.size() == 3);
  CHECK(log[0].frame == 0);
  CHECK(log[1].frame == 30);  // one block per second
  CHECK(*log[0].fnum == 2.8);
  CHECK(log[0].shutter == "1/206.14");
  CHECK(*log[0].iso == 150);
  CHECK(*log[1].iso == 140);
  CHECK(*log[0].ev == 0);
  CHECK(*log[0].longitude == -82.6669);
  CHECK(*log[0].latitude == 27.7716);
  CHECK(*log[0].abs_alt == 10);
  CHECK(*log[0].rel_alt == 0);
  CHECK(log[0].timestamp.empty());
  CHECK_FALSE(log[0].focal_len.has_value());
}

TEST_CASE("Malformed SRT blocks give errors with the line number") {
  io::LineReader bad_index("a.srt", "1\n00:00:00,000 --> 00:00:00,033\nFrameCnt: 1\n\nx2\n");
  CHECK_THROWS_WITH_AS((void)io::parse_dji_srt(bad_index), doctest::Contains("a.srt:5: field 'index'"), Error);
  io::LineReader bad_time("b.srt", "1\n00:00:00 -> 1\n[iso: 100]\n");
  CHECK_THROWS_WITH_AS((void)io::parse_dji_srt(bad_time), doctest::Contains("b.srt:2: field 'time'"), Error);
  io::LineReader bad_bracket("c.srt", "1\n00:00:00,000 --> 00:00:00,033\n[iso: 100\n");
  CHECK_THROWS_WITH_AS((void)io::parse_dji_srt(bad_bracket), doctest::Contains("c.srt:3: unterminated"), Error);
  // Missing and non-numeric fields are empty, not a crash.
  io::LineReader sparse("d.srt", "1\n00:00:00,000 --> 00:00:00,033\nFrameCnt: 7\n[iso: N/A] [latitude: 37.5]\n");
  const auto log = io::parse_dji_srt(sparse);
  REQUIRE(log.size() == 1);
  CHECK(log[0].frame == 6);
  CHECK_FALSE(log[0].iso.has_value());
  CHECK(*log[0].latitude == 37.5);
}

TEST_CASE("Timestamps parse and format and missing ones are interpolated from the frame rate") {
  const auto t = io::parse_timestamp_ms("2022-10-07 17:52:13.500");
  REQUIRE(t);
  CHECK(io::format_timestamp_ms(*t) == "2022-10-07 17:52:13.500");
  CHECK(io::format_timestamp_ms(*t + 86400000LL * 30) == "2022-11-06 17:52:13.500");
  CHECK_FALSE(io::parse_timestamp_ms("0000-00-00 00:00:00.000"));
  io::FlightLog log(4);
  for (int i = 0; i < 4; ++i) log[static_cast<std::size_t>(i)].frame = i;
  log[1].timestamp = "2022-10-07 23:59:59.990";
  CHECK(io::interpolate_timestamps(log, 30000.0 / 1001.0) == 3);
  CHECK(log[0].timestamp == "2022-10-07 23:59:59.957");
  CHECK(log[2].timestamp == "2022-10-08 00:00:00.023");
  CHECK(log[3].timestamp == "2022-10-08 00:00:00.057");
}

TEST_CASE("The flight-log reader needs only frame and timestamp and rejects repeated frames") {
  test::TempDir dir;
  io::write_file_atomic(dir / "a.csv", "timestamp,frame,latitude\n2022-10-07 17:52:13.500,0,37.5\n,1,\n");
  const auto log = io::read_flight_log(dir / "a.csv");
  REQUIRE(log.size() == 2);
  CHECK(*log[0].latitude == 37.5);
  CHECK_FALSE(log[1].latitude);
  CHECK_FALSE(log[0].iso);
  io::write_file_atomic(dir / "b.csv", "frame,timestamp\n0,x\n0,y\n");
  CHECK_THROWS_WITH_AS((void)io::read_flight_log(dir / "b.csv"),
                       doctest::Contains("b.csv:3: field 'frame': frame listed twice"), Error);
  io::write_file_atomic(dir / "c.csv", "frame,latitude\n0,1\n");
  CHECK_THROWS_WITH_AS((void)io::read_flight_log(dir / "c.csv"), doctest::Contains("field 'timestamp'"), Error);
}
