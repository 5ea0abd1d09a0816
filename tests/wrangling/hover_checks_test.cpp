// SPDX-License-Identifier: MIT
/// @file Hover segmentation and flight-log checks on synthesised logs with known truth, and on the
/// real sample's log (which must be clean).
#include <doctest/doctest.h>

#include <cmath>

#include "geotrack/core/rng.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/hover.hpp"
#include "geotrack/wrangling/log_checks.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

constexpr double kFps = 30000.0 / 1001.0;

struct Phase {
  bool hover;
  double seconds;
  double dx_m, dy_m, dz_m;  // displacement of a transition
};

/// A flight of hovers (small wind drift) and transitions (smooth accelerate/cruise/decelerate),
/// quantised to the DJI log's 5 decimals. Returns the log and the true hover frame ranges.
std::pair<io::FlightLog, std::vector<std::pair<FrameIndex, FrameIndex>>> synth_flight(std::uint32_t seed) {
  const std::vector<Phase> phases = {{true, 40, 0, 0, 0},      {false, 25, 180, 60, 10}, {true, 60, 0, 0, 0},
                                     {false, 12, -40, 30, -5}, {true, 30, 0, 0, 0},      {false, 30, 250, -90, 0},
                                     {true, 45, 0, 0, 0}};
  Rng rng(seed);
  io::FlightLog log;
  std::vector<std::pair<FrameIndex, FrameIndex>> truth;
  double x = 0, y = 0, z = 140, wx = 0, wy = 0;
  const wrangling::LocalFrame lf(37.38892, 126.66295);
  const double m_per_deg_n = lf.to_local(37.38892 + 1e-3, 126.66295).y() / 1e-3;
  const double m_per_deg_e = lf.to_local(37.38892, 126.66295 + 1e-3).x() / 1e-3;
  FrameIndex k = 0;
  for (const auto& ph : phases) {
    const auto n = static_cast<FrameIndex>(std::llround(ph.seconds * kFps));
    if (ph.hover) truth.emplace_back(k, k + n - 1);
    const double x0 = x, y0 = y, z0 = z;
    for (FrameIndex i = 0; i < n; ++i, ++k) {
      if (ph.hover) {
        // wind drift: a slow random walk of the velocity, |v| ~ 0.05 m/s
        wx = 0.98 * wx + 0.002 * rng.standard_normal();
        wy = 0.98 * wy + 0.002 * rng.standard_normal();
        x += wx / kFps, y += wy / kFps;
      } else {
        // smoothstep profile: zero speed at both ends
        const double s = static_cast<double>(i + 1) / static_cast<double>(n), f = s * s * (3 - 2 * s);
        x = x0 + ph.dx_m * f, y = y0 + ph.dy_m * f, z = z0 + ph.dz_m * f;
      }
      io::FlightLogRecord r;
      r.frame = k;
      r.timestamp = io::format_timestamp_ms(1665165133500LL + std::llround(static_cast<double>(k) * 1000.0 / kFps));
      r.iso = 270, r.shutter = "1/100.0", r.fnum = 2.8, r.ev = 0, r.ct = 6545, r.color_md = "default", r.focal_len = 24;
      r.latitude = std::round((37.38892 + y / m_per_deg_n) * 1e5) / 1e5;
      r.longitude = std::round((126.66295 + x / m_per_deg_e) * 1e5) / 1e5;
      r.rel_alt = std::round(z * 10) / 10;
      r.abs_alt = 94.465;
      log.push_back(r);
    }
  }
  return {log, truth};
}

}  // namespace

TEST_CASE("Hover segmentation finds every synthetic hover within one second of its boundaries") {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    const auto [log, truth] = synth_flight(seed);
    const auto segs = wrangling::find_hover_segments(log, {.fps = kFps});
    REQUIRE(segs.size() == truth.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      CAPTURE(i);
      CHECK(std::abs(static_cast<double>(segs[i].first_frame - truth[i].first)) / kFps <= 1.0);
      CHECK(std::abs(static_cast<double>(segs[i].last_frame - truth[i].second)) / kFps <= 1.0);
      CHECK(segs[i].duration_s >= 10.0);
    }
  }
}

TEST_CASE("Transitions are never reported as hovers and short hovers are dropped") {
  const auto [log, truth] = synth_flight(4);
  const auto segs = wrangling::find_hover_segments(log, {.fps = kFps, .min_duration_s = 35.0});
  // Only the 40 s, 60 s and 45 s hovers are long enough.
  REQUIRE(segs.size() == 3);
  for (const auto& s : segs) {
    bool inside_truth = false;
    for (const auto& [a, b] : truth) inside_truth |= s.first_frame >= a - 30 && s.last_frame <= b + 30;
    CHECK(inside_truth);
  }
  CHECK_THROWS_AS((void)wrangling::find_hover_segments(log, {.fps = 0}), Error);
  CHECK(wrangling::find_hover_segments({}, {}).empty());
}

TEST_CASE("The checks find every planted anomaly") {
  auto [log, truth] = synth_flight(5);
  io::FlightLog clip(log.begin() + truth[1].first, log.begin() + truth[1].second + 1);  // the 60 s hover
  REQUIRE(wrangling::check_flight_log(clip, {.fps = kFps}).empty());
  for (std::size_t i = 300; i < 330; ++i) clip[i].focal_len = 48;  // zoom change
  clip[600].iso = 800;                                             // ISO jump
  clip[900].timestamp = io::format_timestamp_ms(*io::parse_timestamp_ms(clip[900].timestamp) + 2000);
  for (std::size_t i = 901; i < clip.size(); ++i)  // timestamp gap of 2 s
    clip[i].timestamp = io::format_timestamp_ms(*io::parse_timestamp_ms(clip[i].timestamp) + 2000);
  for (std::size_t i = 1500; i < clip.size(); ++i) clip[i].latitude = *clip[i].latitude + 1e-4;  // 11 m drift
  const auto f = wrangling::check_flight_log(clip, {.fps = kFps, .video_frames = 1700});
  auto has = [&](const char* kind, FrameIndex near) {
    for (const auto& x : f)
      if (x.kind == kind && x.first_frame <= near + 1 && x.last_frame >= near - 1) return true;
    return false;
  };
  const FrameIndex base = clip.front().frame;
  CHECK(has("zoom_change", base + 300));
  CHECK(has("zoom_change", base + 330));
  CHECK(has("iso_jump", base + 600));
  CHECK(has("timestamp_gap", base + 900));
  CHECK(has("hover_drift", base + 1500));
  CHECK(has("frame_count_mismatch", base));
  for (const auto& x : f)
    CHECK_MESSAGE((x.kind == "zoom_change" || x.kind == "iso_jump" || x.kind == "timestamp_gap" ||
                   x.kind == "hover_drift" || x.kind == "frame_count_mismatch"),
                  x.kind << ": " << x.message);
}

TEST_CASE("The real sample's flight log is clean") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/U_video_cut_flightlog.csv");
  const auto log = io::read_flight_log(test::data_path("geotrax-U/U_video_cut_flightlog.csv"));
  const auto f = wrangling::check_flight_log(log, {.video_frames = 151});
  for (const auto& x : f) MESSAGE(x.kind << " " << x.first_frame << "-" << x.last_frame << ": " << x.message);
  CHECK(f.empty());
}
