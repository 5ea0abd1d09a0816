// SPDX-License-Identifier: MIT
/// @file The standstill detector (traffic/standstill.hpp) on constructed tracks with known standing
/// rows (tests/sim/standstill_sim_test.cpp: a synthetic flight's vehicles).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "geotrack/core/rng.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/standstill.hpp"

using namespace geotrack;

namespace {

constexpr double kFps = 30000.0 / 1001.0;

/// A vehicle standing for `stand_s`, then accelerating at 2 m/s^2 to 10 m/s along x, with AR(1)
/// position noise of `sd_m` per axis and correlation time 1 s.
struct Track {
  std::vector<FrameIndex> frame;
  std::vector<double> x, y, v;  // measured x, y (m), true speed (m/s)
};
Track stand_then_go(double stand_s, double seconds, double sd_m, std::uint32_t seed) {
  Track t;
  Rng rng(seed);
  const double rho = std::exp(-1 / kFps), innov = sd_m * std::sqrt(1 - rho * rho);
  double ex = rng.normal(0, sd_m), ey = rng.normal(0, sd_m);
  for (FrameIndex f = 0; f < static_cast<FrameIndex>(seconds * kFps); ++f) {
    const double s = static_cast<double>(f) / kFps, u = std::max(0.0, s - stand_s);
    const double v = std::min(10.0, 2 * u), x = u < 5 ? u * u : 25 + 10 * (u - 5);
    ex = rho * ex + rng.normal(0, innov), ey = rho * ey + rng.normal(0, innov);
    t.frame.push_back(f), t.x.push_back(x + ex), t.y.push_back(ey), t.v.push_back(v);
  }
  return t;
}

}  // namespace

TEST_CASE("standstill: a vehicle that stands then drives off reads 0 only while it stands") {
  const Track t = stand_then_go(10, 20, 0.08, 3);
  const auto st = traffic::standing_rows(t.frame, t.x, t.y, kFps);
  REQUIRE(st.size() == t.frame.size());
  std::size_t stood = 0, moving_zeroed = 0, fast = 0;
  double last_standing_s = -1;
  for (std::size_t i = 0; i < st.size(); ++i) {
    const double s = static_cast<double>(t.frame[i]) / kFps;
    if (s > 0.5 && s < 9.5) stood += st[i];
    if (st[i]) last_standing_s = s;
    if (t.v[i] > 1) fast += 1, moving_zeroed += st[i];
  }
  CHECK(stood == static_cast<std::size_t>(std::count_if(t.frame.begin(), t.frame.end(), [](FrameIndex f) {
          const double s = static_cast<double>(f) / kFps;
          return s > 0.5 && s < 9.5;
        })));
  CHECK(fast > 200);
  CHECK(moving_zeroed == 0);  // no row faster than 3.6 km/h reads 0
  // it moves again within 0.5 s of the start (window speed 2 km/h: 0.55 m/s at 2 m/s^2 after 0.28 s
  // plus half the window)
  CHECK(last_standing_s >= 10);
  CHECK(last_standing_s < 10.5);
}

TEST_CASE("standstill: edge cases keep the state and the options are checked") {
  const std::vector<FrameIndex> one{5};
  const std::vector<double> x{1}, y{2};
  CHECK(traffic::standing_rows(one, x, y, kFps) == std::vector<std::uint8_t>{0});
  CHECK(traffic::standing_rows({}, {}, {}, kFps).empty());
  // two rows 10 s apart: each half window holds one row, their times are too far apart for the
  // window (no estimate), the state stays "moving"
  const std::vector<FrameIndex> two{0, 300};
  const std::vector<double> x2{0, 0}, y2{0, 0};
  CHECK(traffic::standing_rows(two, x2, y2, kFps) == std::vector<std::uint8_t>{0, 0});
  CHECK_THROWS_WITH(traffic::validate(traffic::StandstillOptions{.window_s = 0}), doctest::Contains("window_s"));
  CHECK_THROWS_WITH(traffic::validate(traffic::StandstillOptions{.stop_kmh = 2, .go_kmh = 1}),
                    doctest::Contains("go_kmh"));
  DatasetTable d;
  CHECK_THROWS_WITH(traffic::zero_standing_speeds(d, 0), doctest::Contains("fps"));
}

TEST_CASE("standstill: zero_standing_speeds on a dataset table zeroes the standing rows and is idempotent") {
  const Track t = stand_then_go(6, 14, 0.08, 5);
  DatasetTable d;
  d.resize(t.frame.size());
  const traffic::smoothing::Gaussian g;
  const auto kin = traffic::track_kinematics(t.frame, t.x, t.y, g, {.fps = kFps});
  for (std::size_t i = 0; i < t.frame.size(); ++i) {
    d.vehicle_id[i] = 7, d.frame[i] = t.frame[i], d.local_x[i] = t.x[i], d.local_y[i] = t.y[i], d.visibility[i] = 1;
    d.speed_kmh[i] = kin.speed_mps[i] * 3.6, d.accel_mps2[i] = kin.accel_mps2[i];
  }
  const auto st = traffic::standing_rows(t.frame, t.x, t.y, kFps);
  const std::size_t expected = static_cast<std::size_t>(std::count(st.begin() + 1, st.end(), 1));
  DatasetTable z = d;
  CHECK(traffic::zero_standing_speeds(z, kFps) == expected);
  for (std::size_t i = 1; i < z.size(); ++i) {
    CAPTURE(i);
    CHECK(z.speed_kmh[i] == (st[i] ? 0.0 : d.speed_kmh[i]));
  }
  DatasetTable z2 = z;
  CHECK(traffic::zero_standing_speeds(z2, kFps) == expected);
  for (std::size_t i = 1; i < z.size(); ++i) CHECK(z2.speed_kmh[i] == z.speed_kmh[i]);
  CHECK(std::isnan(z.speed_kmh[0]));  // the first row keeps "no speed"
}
