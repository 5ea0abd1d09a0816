// SPDX-License-Identifier: MIT
/// @file The error draws (traffic/error_draws.hpp): their spread equals the reported sds, their
/// dependence is the model's (one georeferencing draw per clip, one registration offset per
/// frame, an AR(1) sequence per vehicle), and a travel time propagated through them covers the
/// truth at the nominal rate where the per-row sds, taken as independent, do not.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "geotrack/core/rng.hpp"
#include "geotrack/traffic/error_draws.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/uncertainty.hpp"
#include "plane_fixtures.hpp"

using namespace geotrack;

namespace {
constexpr double kFps = 29.97, kGsd = 0.05;

using test::PlaneGeo;
traffic::PositionModel plane_model(double rel_sigma, double shift_sigma_m, double c0_m) {
  return test::plane_model(kGsd, rel_sigma, shift_sigma_m, c0_m);
}

/// Vehicles along x at `speed_mps`, one per `y0` (px), frames 0 .. n-1: the observed boxes are
/// the truth plus `noise` (px) per row.
TrackTable straight_tracks(std::size_t n, double speed_mps, const std::vector<double>& y0,
                           const std::vector<Vec2>* noise = nullptr) {
  TrackTable t;
  const double v_px = speed_mps / kFps / kGsd;
  for (std::size_t v = 0; v < y0.size(); ++v)
    for (std::size_t k = 0; k < n; ++k) {
      TrackRow r;
      r.frame = static_cast<FrameIndex>(k), r.id = static_cast<TrackId>(v + 1);
      Vec2 c(500 + v_px * static_cast<double>(k), y0[v]);
      if (noise) c += (*noise)[v * n + k];
      r.box = {c.x(), c.y(), 90, 42};
      r.stabilized = r.box;
      r.length_px = 90, r.width_px = 42;
      t.push_back(r);
    }
  return t;
}

traffic::PostprocessOptions post_options() { return test::all_visible(kFps); }

/// Time (s) at which the rows of vehicle `id` (frame order) first reach x >= line (linear
/// interpolation between frames); NaN when they do not.
double crossing_time(std::span<const double> xs, double line) {
  for (std::size_t k = 1; k < xs.size(); ++k)
    if (xs[k - 1] < line && xs[k] >= line)
      return (static_cast<double>(k - 1) + (line - xs[k - 1]) / (xs[k] - xs[k - 1])) / kFps;
  return std::nan("");
}
}  // namespace

TEST_CASE("error draws: the position draws' sd is Position_Sigma and the speed draws' the noise part of Speed_Sigma") {
  const traffic::smoothing::Gaussian smoother({.sigma = 14});
  const TrackTable tr = straight_tracks(240, 12.0, {800, 1400});
  traffic::DatasetTable d = traffic::postprocess(tr, PlaneGeo{}, post_options(), {}, smoother);
  const traffic::PositionModel geo = plane_model(0.01, 0.3, 0.2);
  traffic::RegistrationSigma reg;
  reg.fallback_px = 0.4;
  reg.reference_frame = 0;
  const traffic::UncertaintyOptions uo{.fps = kFps, .speed_bias_term = false, .smoother_bias_term = false};
  (void)traffic::add_uncertainty(d, tr, geo, reg, smoother, uo);
  const auto draws = traffic::draw_errors(d, tr, geo, reg, smoother, uo, {.draws = 1500, .seed = 7});
  REQUIRE(draws.draws == 1500);
  REQUIRE(draws.rows == d.size());
  std::size_t checked = 0;
  for (std::size_t i = 0; i < d.size(); i += 13) {
    double sx = 0, sy = 0, sv = 0;
    std::size_t nv = 0;
    for (std::size_t r = 0; r < draws.draws; ++r) {
      sx += draws.dx_m[draws.at(r, i)] * draws.dx_m[draws.at(r, i)];
      sy += draws.dy_m[draws.at(r, i)] * draws.dy_m[draws.at(r, i)];
      if (std::isfinite(draws.dspeed_kmh[draws.at(r, i)]))
        sv += draws.dspeed_kmh[draws.at(r, i)] * draws.dspeed_kmh[draws.at(r, i)], ++nv;
    }
    const double n = static_cast<double>(draws.draws);
    CAPTURE(i);
    // 1500 draws: the sd's relative standard error is 1.8 %
    CHECK(std::sqrt((sx + sy) / (2 * n)) == doctest::Approx(d.position_sigma_m[i]).epsilon(0.06));
    if (std::isfinite(d.speed_sigma_kmh[i])) {
      REQUIRE(nv == draws.draws);
      // the scale term of Speed_Sigma (0.01 x the speed) is the georeferencing's share of the draws
      CHECK(std::sqrt(sv / n) == doctest::Approx(d.speed_sigma_kmh[i]).epsilon(0.08));
      ++checked;
    }
  }
  CHECK(checked > 25);
}

TEST_CASE("error draws: the georeferencing is one draw per clip and the registration one per frame") {
  const traffic::smoothing::Gaussian smoother({.sigma = 14});
  const TrackTable tr = straight_tracks(120, 10.0, {800, 1400});
  const traffic::DatasetTable d = traffic::postprocess(tr, PlaneGeo{}, post_options(), {}, smoother);
  traffic::RegistrationSigma reg;
  reg.fallback_px = 0.5;
  reg.reference_frame = -1;
  const traffic::UncertaintyOptions uo{.fps = kFps};
  // georeferencing only: a pure translation (0.3 m) is the same shift for every row of a draw
  const auto g = traffic::draw_errors(d, tr, plane_model(0, 0.3, 0), reg, smoother, uo,
                                      {.draws = 50, .detector = false, .registration = false});
  for (std::size_t r = 0; r < g.draws; ++r)
    for (std::size_t i = 1; i < d.size(); ++i) {
      REQUIRE(g.dx_m[g.at(r, i)] == g.dx_m[g.at(r, 0)]);
      REQUIRE(g.dy_m[g.at(r, i)] == 0.0f);
    }
  CHECK(g.dx_m[g.at(0, 0)] != g.dx_m[g.at(1, 0)]);
  // registration only: both vehicles of a frame share the offset; consecutive frames are independent
  const auto k = traffic::draw_errors(d, tr, plane_model(0, 0, 0), reg, smoother, uo,
                                      {.draws = 400, .detector = false, .georeferencing = false});
  const std::size_t n = 120;  // rows of vehicle 1 are 0 .. n-1, of vehicle 2 n .. 2n-1 (postprocess keeps the order)
  REQUIRE(d.vehicle_id[0] == 1);
  REQUIRE(d.vehicle_id[n] == 2);
  double lag1 = 0, var = 0;
  for (std::size_t r = 0; r < k.draws; ++r)
    for (std::size_t f = 0; f < n; ++f) {
      REQUIRE(k.dx_m[k.at(r, f)] == k.dx_m[k.at(r, n + f)]);
      var += k.dx_m[k.at(r, f)] * k.dx_m[k.at(r, f)];
      if (f > 0) lag1 += k.dx_m[k.at(r, f)] * k.dx_m[k.at(r, f - 1)];
    }
  CHECK(std::sqrt(var / (400.0 * n)) == doctest::Approx(0.5 * kGsd).epsilon(0.03));
  CHECK(std::abs(lag1 / var) < 0.03);
  // detector only: AR(1) with exp(-1 / (tau fps)) per frame, independent between vehicles
  const auto e = traffic::draw_errors(d, tr, plane_model(0, 0, 0), reg, smoother, uo,
                                      {.draws = 400, .registration = false, .georeferencing = false});
  double l1 = 0, l30 = 0, v0 = 0, cross = 0;
  for (std::size_t r = 0; r < e.draws; ++r)
    for (std::size_t f = 30; f < n; ++f) {
      const double a = e.dx_m[e.at(r, f)];
      v0 += a * a, l1 += a * e.dx_m[e.at(r, f - 1)], l30 += a * e.dx_m[e.at(r, f - 30)];
      cross += a * e.dx_m[e.at(r, n + f)];
    }
  const double rho = std::exp(-1.0 / kFps);
  CHECK(l1 / v0 == doctest::Approx(rho).epsilon(0.01));
  CHECK(l30 / v0 == doctest::Approx(std::pow(rho, 30)).epsilon(0.08));
  CHECK(std::abs(cross / v0) < 0.06);
}

TEST_CASE("error draws: the same seed gives the same draws and options are checked") {
  const traffic::smoothing::Gaussian smoother({.sigma = 14});
  const TrackTable tr = straight_tracks(60, 10.0, {800});
  const traffic::DatasetTable d = traffic::postprocess(tr, PlaneGeo{}, post_options(), {}, smoother);
  const traffic::PositionModel geo = plane_model(0.01, 0.3, 0.1);
  const traffic::RegistrationSigma reg;
  const traffic::UncertaintyOptions uo{.fps = kFps};
  const auto a = traffic::draw_errors(d, tr, geo, reg, smoother, uo, {.draws = 5, .seed = 3});
  const auto b = traffic::draw_errors(d, tr, geo, reg, smoother, uo, {.draws = 5, .seed = 3});
  const auto c = traffic::draw_errors(d, tr, geo, reg, smoother, uo, {.draws = 5, .seed = 4});
  CHECK(a.dx_m == b.dx_m);
  const auto same = [](float x, float y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  CHECK(std::equal(a.dspeed_kmh.begin(), a.dspeed_kmh.end(), b.dspeed_kmh.begin(), same));
  CHECK(std::count_if(a.dspeed_kmh.begin(), a.dspeed_kmh.end(), [](float x) { return std::isfinite(x); }) > 50);
  CHECK(a.dx_m != c.dx_m);
  // draw r does not depend on how many draws were asked for
  const auto more = traffic::draw_errors(d, tr, geo, reg, smoother, uo, {.draws = 8, .seed = 3});
  CHECK(std::equal(a.dx_m.begin(), a.dx_m.end(), more.dx_m.begin()));
  CHECK_THROWS_WITH(traffic::draw_errors(d, tr, geo, reg, smoother, uo, {.draws = 0}),
                    doctest::Contains("field 'draws': must be in [1, 100000] (value '0')"));
  const traffic::DatasetTable empty;
  const auto none = traffic::draw_errors(empty, tr, geo, reg, smoother, uo, {.draws = 3});
  CHECK(none.rows == 0);
  CHECK(none.dx_m.empty());
}

TEST_CASE("error draws: a travel time propagated through the draws covers the truth at the nominal rate") {
  // Two cross-sections 25 m apart; a vehicle at 10 m/s takes 2.5 s. Each trial is one world: a
  // clip observed with errors drawn from the model (another seed), whose estimated travel time is
  // compared with the truth; its sd comes from 200 draws around the estimate. Treating the rows'
  // sds as independent gives sqrt(2) Position_Sigma / v, which counts the clip's shared error twice.
  const traffic::smoothing::Gaussian smoother({.sigma = 14});
  const std::size_t n = 200;
  const double line_a = 5.0 + 500 * kGsd, line_b = line_a + 25.0, truth = 2.5;
  const traffic::PositionModel geo = plane_model(0.005, 0.5, 0.3);
  traffic::RegistrationSigma reg;
  reg.fallback_px = 0.3;
  reg.reference_frame = -1;
  const traffic::UncertaintyOptions uo{.fps = kFps};
  const TrackTable clean = straight_tracks(n, 10.0, {900});
  const traffic::DatasetTable d0 = traffic::postprocess(clean, PlaneGeo{}, post_options(), {}, smoother);
  int in1 = 0, in2 = 0, naive1 = 0, trials = 0;
  std::vector<double> xs(n);
  for (std::uint32_t world = 0; world < 300; ++world) {
    // the world's errors: one draw of the model (seed 1000 + world) added to the true positions
    const auto w = traffic::draw_errors(d0, clean, geo, reg, smoother, uo, {.draws = 1, .seed = 1000 + world});
    traffic::DatasetTable d = d0;
    for (std::size_t i = 0; i < n; ++i) d.local_x[i] += w.dx_m[i], d.local_y[i] += w.dy_m[i];
    const double est = crossing_time(d.local_x, line_b) - crossing_time(d.local_x, line_a);
    REQUIRE(std::isfinite(est));
    (void)traffic::add_uncertainty(d, clean, geo, reg, smoother, uo);
    const auto dr = traffic::draw_errors(d, clean, geo, reg, smoother, uo, {.draws = 200, .seed = world});
    double s = 0, s2 = 0;
    for (std::size_t r = 0; r < dr.draws; ++r) {
      for (std::size_t i = 0; i < n; ++i) xs[i] = d.local_x[i] + dr.dx_m[dr.at(r, i)];
      const double t = crossing_time(xs, line_b) - crossing_time(xs, line_a);
      s += t, s2 += t * t;
    }
    const double sd = std::sqrt(std::max(0.0, s2 / dr.draws - (s / dr.draws) * (s / dr.draws)));
    const double naive = std::sqrt(2.0) * d.position_sigma_m[n / 2] / 10.0;
    const double err = std::abs(est - truth);
    in1 += err < sd, in2 += err < 2 * sd, naive1 += err < naive, ++trials;
  }
  const double c1 = static_cast<double>(in1) / trials, c2 = static_cast<double>(in2) / trials;
  CAPTURE(c1);
  CAPTURE(c2);
  // 300 worlds: the coverage's standard error is 2.7 points at 1 sigma, 1.2 at 2 sigma
  CHECK(c1 > 0.60);
  CHECK(c1 < 0.77);
  CHECK(c2 > 0.91);
  CHECK(c2 < 0.99);
  // the independent-rows interval is far too wide: it covers almost every world at 1 sigma
  CHECK(static_cast<double>(naive1) / trials > 0.9);
}
