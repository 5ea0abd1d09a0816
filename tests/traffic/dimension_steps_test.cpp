// SPDX-License-Identifier: MIT
/// @file The azimuth filter step by step (traffic/dimension_steps.hpp): the steps of constructed
/// tracks (an east-bound vehicle: every stretch accepted; a diagonal one: every stretch
/// rejected; a stationary one: the kappa filter), and the same result as
/// AzimuthFilterEstimator::estimate on every track of the geo-trax sample.
#include <doctest/doctest.h>

#include "geotrack/io/tracks.hpp"
#include "geotrack/traffic/dimension_steps.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
struct Track {
  std::vector<FrameIndex> fr;
  std::vector<double> cx, cy, w, h;
  [[nodiscard]] traffic::TrackView view(ClassId c = 0) const { return {fr, cx, cy, w, h, cx, cy, c}; }
};
/// n frames moving (dx, dy) px per frame from (1000, 1000); boxes alternate 100x40 and 96x42.
Track moving(int n, double dx, double dy) {
  Track t;
  for (int k = 0; k < n; ++k) {
    t.fr.push_back(k), t.cx.push_back(1000 + dx * k), t.cy.push_back(1000 + dy * k);
    t.w.push_back(k % 2 ? 96 : 100), t.h.push_back(k % 2 ? 42 : 40);
  }
  return t;
}
}  // namespace

TEST_CASE("dimension steps: east-bound stretches are accepted and diagonal ones rejected") {
  const traffic::AzimuthFilterEstimator e;  // r = 1.25 m / 0.02725 m/px = 45.9 px, theta_bar 15 deg
  const auto east = moving(10, 50, 0);
  const auto s = traffic::azimuth_filter_steps(e, east.view());
  CHECK(s.visible.size() == 10);
  CHECK(s.any_azimuth);
  REQUIRE(s.stretches.size() == 9);  // every 50 px step is >= r
  for (const auto& st : s.stretches)
    CHECK((st.accepted && st.azimuth_deg == doctest::Approx(0) && st.to == st.from + 1));
  CHECK(s.accepted_count() == 9);  // the last row starts no stretch
  CHECK(s.accepted.back() == 0);
  CHECK(s.result.length_px == doctest::Approx(e.estimate(east.view()).length_px));
  CHECK(s.result.width_px == doctest::Approx(e.estimate(east.view()).width_px));

  const auto north = moving(10, 0, -20);  // 20 px a frame: a stretch every 3 frames, azimuth +90
  const auto n = traffic::azimuth_filter_steps(e, north.view());
  REQUIRE(n.stretches.size() == 3);
  CHECK(n.stretches[0].to == 3);
  CHECK(n.stretches[0].azimuth_deg == doctest::Approx(90));
  CHECK(n.accepted_count() == 9);

  const auto diag = moving(10, 40, 40);
  const auto d = traffic::azimuth_filter_steps(e, diag.view());
  CHECK(d.any_azimuth);
  CHECK(d.stretches.size() == 9);
  CHECK(d.stretches[0].azimuth_deg == doctest::Approx(-45));
  CHECK(d.accepted_count() == 0);
  CHECK_FALSE(d.result.valid());
  CHECK_FALSE(e.estimate(diag.view()).valid());
}

TEST_CASE("dimension steps: a stationary vehicle falls back to the kappa ratio filter") {
  const traffic::AzimuthFilterEstimator e;
  auto still = moving(6, 0, 0);
  still.w[2] = 60;  // ratio 60 / 40 = 1.5 < kappa_car 1.83: rejected
  const auto s = traffic::azimuth_filter_steps(e, still.view(0));
  CHECK_FALSE(s.any_azimuth);
  CHECK(s.stretches.empty());
  CHECK(s.kappa == doctest::Approx(1.83));
  CHECK(s.accepted_count() == 5);
  CHECK(s.accepted[2] == 0);
  CHECK(s.result.length_px == doctest::Approx(e.estimate(still.view(0)).length_px));
}

TEST_CASE("dimension steps: equal to the estimator on every track of the geo-trax sample") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  const auto t = io::read_tracks(test::data_path("geotrax-U/results-full/U_video_cut.txt"));
  const traffic::AzimuthFilterEstimator e;  // the reference's defaults, 3840 x 2160
  std::size_t tracks = 0, with_azimuth = 0, kappa_only = 0, undecided = 0;
  traffic::for_each_track(t, [&](const traffic::TrackView& v, std::span<const std::size_t>) {
    const auto s = traffic::azimuth_filter_steps(e, v);
    const auto d = e.estimate(v);
    ++tracks;
    CHECK(s.result.valid() == d.valid());
    if (d.valid()) {
      CHECK(s.result.length_px == d.length_px);  // bit for bit
      CHECK(s.result.width_px == d.width_px);
    } else {
      ++undecided;
    }
    (s.any_azimuth ? with_azimuth : kappa_only) += 1;
    std::size_t in_stretches = 0;
    for (const auto& st : s.stretches) in_stretches += st.accepted ? st.to - st.from : 0;
    if (s.any_azimuth) CHECK(in_stretches == s.accepted_count());
  });
  CHECK(tracks > 100);
  CHECK(with_azimuth > 50);  // moving vehicles
  CHECK(kappa_only > 0);     // and stopped ones at the intersection
  MESSAGE("geo-trax U: ", tracks, " tracks, ", with_azimuth, " with an azimuth, ", kappa_only, " kappa only, ",
          undecided, " undecided");
}
