// SPDX-License-Identifier: MIT
/// @file The uncertainty propagation (traffic/uncertainty.hpp): the smoother's rows against brute
/// force, the AR(1) quadratic form, and the reported position, speed and dimension sds against
/// Monte Carlo runs of the real post-processing on noisy synthetic tracks.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geotrack/core/rng.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/uncertainty.hpp"
#include "plane_fixtures.hpp"

using namespace geotrack;

namespace {
using test::plane_model;
using test::PlaneGeo;
/// The next value of an AR(1) sequence of sd `sd` and coefficient `rho` (k = 0: its first).
double ar1_step(double e, std::size_t k, double sd, double rho, Rng& rng) {
  return k == 0 ? sd * rng.standard_normal() : rho * e + sd * std::sqrt(1 - rho * rho) * rng.standard_normal();
}
template <class S>
std::vector<std::vector<double>> brute_rows(const S& s, std::size_t n) {
  std::vector<std::vector<double>> rows(n, std::vector<double>(n));
  std::vector<double> x(n), y(n);
  for (std::size_t j = 0; j < n; ++j) {
    std::fill(x.begin(), x.end(), 0.0);
    x[j] = 1;
    s(std::span<const double>(x), std::span<double>(y));
    for (std::size_t k = 0; k < n; ++k) rows[k][j] = y[k];
  }
  return rows;
}
}  // namespace

TEST_CASE("uncertainty: the smoother's rows equal its impulse responses for every length") {
  const traffic::smoothing::Gaussian g({.sigma = 14});
  const traffic::smoothing::SavitzkyGolay sg({.window = 15, .order = 2});
  for (std::size_t n : {4u, 37u, 150u, 400u}) {
    const auto bg = brute_rows(g, n), bs = brute_rows(sg, n);
    traffic::detail::SmootherRows rg(g), rs(sg);
    for (std::size_t k = 0; k < n; k += std::max<std::size_t>(1, n / 23)) {
      for (auto* pair : {&rg, &rs}) {
        const auto& want = pair == &rg ? bg : bs;
        const auto [first, w] = pair->row(k, n);
        for (std::size_t j = 0; j < n; ++j) {
          const double got = j >= first && j - first < w.size() ? w[j - first] : 0.0;
          CAPTURE(n);
          CAPTURE(k);
          CAPTURE(j);
          CHECK(got == doctest::Approx(want[k][j]).epsilon(1e-9).scale(1));
        }
      }
    }
  }
}

TEST_CASE("uncertainty: the AR(1) quadratic form equals its double sum") {
  Rng rng(3);
  std::vector<double> c(57);
  for (auto& v : c) v = rng.standard_normal();
  for (double rho : {0.0, 0.5, 0.967}) {
    double want = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
      for (std::size_t j = 0; j < c.size(); ++j)
        want += c[i] * c[j] * std::pow(rho, std::abs(static_cast<double>(i) - static_cast<double>(j)));
    CHECK(traffic::detail::ar1_quadratic(c, rho) == doctest::Approx(want).epsilon(1e-12));
  }
}

TEST_CASE("uncertainty: the scaled Bessel functions are continuous where the series switch") {
  // e^-30 I0(30) = 0.07314594648223727, e^-30 I1(30) = 0.07191633059864756 (the power series
  // below 30, the asymptotic one from 30; the values' slope is ~e^-t I / (2t), 1.7e-2 relative)
  for (const double t : {30 - 1e-12, 30.0}) {
    const auto [i0, i1] = traffic::detail::scaled_bessel_i01(t);
    CHECK(i0 == doctest::Approx(0.07314594648223727).epsilon(1e-12));
    CHECK(i1 == doctest::Approx(0.07191633059864756).epsilon(1e-12));
  }
  const auto [z0, z1] = traffic::detail::scaled_bessel_i01(0);
  CHECK(z0 == 1.0);
  CHECK(z1 == 0.0);
  const auto [b0, b1] = traffic::detail::scaled_bessel_i01(1e12);  // no overflow: 1 / sqrt(2 pi t)
  CHECK(b0 == doctest::Approx(1 / std::sqrt(2 * std::numbers::pi * 1e12)).epsilon(1e-9));
  CHECK(b1 == doctest::Approx(b0).epsilon(1e-9));
}

TEST_CASE("uncertainty: the Rice mean equals its closed forms and a Monte Carlo") {
  const double s = 0.7;
  // standstill: the Rayleigh mean; far from it: sqrt(v^2 + s^2) to O(s^4 / v^3)
  CHECK(traffic::detail::rice_mean(0, s) == doctest::Approx(s * std::sqrt(std::numbers::pi / 2)).epsilon(1e-14));
  for (const double v : {30 * s, 300 * s, 1e6 * s}) {
    CAPTURE(v);
    CHECK(traffic::detail::rice_mean(v, s) ==
          doctest::Approx(std::hypot(v, s)).epsilon(std::max(1e-14, s * s * s * s / (v * v * v * v))));
    CHECK(traffic::detail::rice_mean(v, s) > v);
  }
  CHECK(traffic::detail::rice_mean(2.5, 0) == 2.5);
  Rng rng(11);
  const int draws = 200000;
  for (const double v : {0.0, 0.4 * s, s, 2 * s, 4 * s}) {
    double sum = 0, sq = 0;
    for (int i = 0; i < draws; ++i) {
      const double r = std::hypot(v + s * rng.standard_normal(), s * rng.standard_normal());
      sum += r, sq += r * r;
    }
    const double mean = sum / draws, se = std::sqrt((sq / draws - mean * mean) / draws);
    CAPTURE(v);
    CHECK(std::abs(traffic::detail::rice_mean(v, s) - mean) < 4 * se);
  }
}

TEST_CASE("uncertainty: the Rice mean's inverse round-trips and is 0 below the standstill mean") {
  const double s = 1.3;
  for (const double v : {1e-3 * s, 0.1 * s, 0.5 * s, s, 2 * s, 5 * s, 29.9 * s, 100 * s, 1e5 * s}) {
    CAPTURE(v);
    const double m = traffic::detail::rice_mean(v, s);
    CHECK(traffic::detail::rice_inverse_mean(m, s) == doctest::Approx(v).epsilon(1e-9).scale(1e-9 * s));
  }
  const double m0 = s * std::sqrt(std::numbers::pi / 2);
  CHECK(traffic::detail::rice_inverse_mean(m0, s) == 0.0);
  CHECK(traffic::detail::rice_inverse_mean(0.5 * m0, s) == 0.0);
  CHECK(traffic::detail::rice_inverse_mean(0, s) == 0.0);
  CHECK(traffic::detail::rice_inverse_mean(3.0, 0) == 3.0);
  CHECK(std::isnan(traffic::detail::rice_inverse_mean(std::nan(""), s)));
  // the bias m(v_t) - v_t falls from the standstill mean towards s^2 / (2 v)
  double last = traffic::detail::rice_mean(0, s);
  for (const double m : {1.01 * m0, 1.5 * m0, 3 * m0, 10 * m0}) {
    const double vt = traffic::detail::rice_inverse_mean(m, s), b = m - vt;
    CHECK(b < last);
    last = b;
  }
  CHECK(last == doctest::Approx(s * s / (2 * 10 * m0)).epsilon(0.01));
}

TEST_CASE("uncertainty: reported sds match Monte Carlo runs of the post-processing on noisy tracks") {
  // one vehicle at 36 km/h along x, 300 frames; AR(1) detector noise, white registration noise
  const double fps = 29.97, s = 0.05, v_px = 10.0 / fps / s;  // 10 m/s
  const double sd_det = 1.76, tau = 1.0, sd_reg = 0.4;
  const double rho = std::exp(-1.0 / (tau * fps));
  const std::size_t n = 300;
  const traffic::PostprocessOptions o = test::all_visible(fps);
  const traffic::smoothing::Gaussian smoother({.sigma = 14});
  Rng rng(42);
  std::vector<double> err_sum(n, 0), err_sq(n, 0), len_err;
  traffic::DatasetTable last;
  TrackTable last_tracks;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    TrackTable tr;
    double ex = 0, ey = 0;
    for (std::size_t k = 0; k < n; ++k) {
      ex = ar1_step(ex, k, sd_det, rho, rng), ey = ar1_step(ey, k, sd_det, rho, rng);
      const double x = 1000 + v_px * static_cast<double>(k) + ex + sd_reg * rng.standard_normal();
      const double y = 5000 + ey + sd_reg * rng.standard_normal();
      TrackRow r;
      r.frame = static_cast<FrameIndex>(k), r.id = 1;
      r.box = {x, y, 90 + 2 * rng.standard_normal(), 42 + rng.standard_normal()};
      r.stabilized = r.box;
      r.length_px = 90, r.width_px = 42;
      tr.push_back(r);
    }
    traffic::DatasetTable d = traffic::postprocess(tr, PlaneGeo{s}, o, {}, smoother);
    for (std::size_t k = 0; k < n; ++k) {
      if (!std::isfinite(d.speed_kmh[k])) continue;
      const double e = d.speed_kmh[k] - 36.0;
      err_sum[k] += e, err_sq[k] += e * e;
    }
    if (t == trials - 1) last = d, last_tracks = tr;
  }
  traffic::RegistrationSigma reg;
  reg.fallback_px = sd_reg;
  reg.reference_frame = -1;
  const auto rep = traffic::add_uncertainty(last, last_tracks, plane_model(s, 0.0), reg, smoother,
                                            {.detector_sigma_px = sd_det,
                                             .detector_correlation_s = tau,
                                             .fps = fps,
                                             .speed_bias_term = false,
                                             .smoother_bias_term = false});
  CHECK(rep.status == Status::ok);
  CHECK(last.has_uncertainty);
  CHECK(last.position_sigma_m[10] == doctest::Approx(s * std::hypot(sd_det, sd_reg)));
  for (std::size_t k : {5u, 60u, 150u, 250u, 295u}) {
    const double mean = err_sum[k] / trials, sd = std::sqrt(err_sq[k] / trials - mean * mean);
    CAPTURE(k);
    CAPTURE(mean);
    CHECK(last.speed_sigma_kmh[k] == doctest::Approx(sd).epsilon(0.15));
  }
  // a 2 % scale sd adds 2 % of the speed in quadrature
  const auto rep2 = traffic::add_uncertainty(last, last_tracks, plane_model(s, 0.02), reg, smoother,
                                             {.detector_sigma_px = 0,
                                              .detector_correlation_s = tau,
                                              .fps = fps,
                                              .speed_bias_term = false,
                                              .smoother_bias_term = false});
  CHECK(rep2.median_scale_sigma == doctest::Approx(0.02));
  const double noise_reg_only = last.speed_sigma_kmh[150];
  CHECK(noise_reg_only > 0.02 * last.speed_kmh[150]);
  CHECK(last.length_sigma_m[0] > 0.02 * last.length_m[0]);
  // empty input is a status
  traffic::DatasetTable empty;
  CHECK(traffic::add_uncertainty(empty, last_tracks, plane_model(s, 0), reg, smoother, {}).status ==
        Status::empty_input);
}

TEST_CASE("uncertainty: the smoother-bias term is the speed error of a noise-free accelerating track") {
  // constant acceleration from 5 m/s: the interval speeds are exact, the smoothed speed of a row is
  // the true speed plus a x the weights' mean time offset (half a frame inside, more at the ends)
  const double fps = 29.97, s = 0.05, v0 = 5.0, a = 1.5;
  const std::size_t n = 200;
  TrackTable tr;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / fps;
    TrackRow r;
    r.frame = static_cast<FrameIndex>(k), r.id = 1;
    r.box = {1000 + (v0 * t + 0.5 * a * t * t) / s, 5000, 90, 42};
    r.stabilized = r.box;
    r.length_px = 90, r.width_px = 42;
    tr.push_back(r);
  }
  const traffic::PostprocessOptions o = test::all_visible(fps);
  for (const bool gaussian : {true, false}) {
    CAPTURE(gaussian);
    const traffic::smoothing::Gaussian g({.sigma = 14});
    const traffic::smoothing::SavitzkyGolay sg({.window = 15, .order = 2});
    traffic::RegistrationSigma reg;
    reg.fallback_px = 0;
    reg.reference_frame = -1;
    const traffic::UncertaintyOptions uo{.detector_sigma_px = 0, .fps = fps, .speed_bias_term = false};
    traffic::DatasetTable d;
    if (gaussian) {
      d = traffic::postprocess(tr, PlaneGeo{s}, o, {}, g);
      (void)traffic::add_uncertainty(d, tr, plane_model(s, 0.0), reg, g, uo);
    } else {
      d = traffic::postprocess(tr, PlaneGeo{s}, o, {}, sg);
      (void)traffic::add_uncertainty(d, tr, plane_model(s, 0.0), reg, sg, uo);
    }
    double worst = 0;
    std::size_t rows = 0;
    for (std::size_t k = 1; k < n; ++k) {
      if (!std::isfinite(d.speed_kmh[k])) continue;
      const double truth = 3.6 * (v0 + a * static_cast<double>(k) / fps);
      const double err = std::abs(d.speed_kmh[k] - truth);
      CAPTURE(k);
      CHECK(d.speed_sigma_kmh[k] == doctest::Approx(err).epsilon(1e-6).scale(1e-6));
      worst = std::max(worst, err), ++rows;
    }
    CHECK(rows == n - 1);
    CHECK(worst > 3.6 * a * 0.5 / fps);  // more than the interior's half frame somewhere
    // and nothing without the term
    traffic::UncertaintyOptions off = uo;
    off.smoother_bias_term = false;
    if (gaussian)
      (void)traffic::add_uncertainty(d, tr, plane_model(s, 0.0), reg, g, off);
    else
      (void)traffic::add_uncertainty(d, tr, plane_model(s, 0.0), reg, sg, off);
    CHECK(d.speed_sigma_kmh[n / 2] == doctest::Approx(0).scale(1e-9));
  }
}

TEST_CASE("uncertainty: a standing vehicle's speed sd covers its speed error") {
  // true speed 0: the extracted speed is the smoothed |diff| of the noise alone (about the Rice
  // mean of the per-interval noise), so the sd must include that bias itself, not the bias left
  // at the extracted speed (sqrt(v^2 + s^2) - v at the extracted v: 0 % / 0.1 % within 1 / 2 sd
  // here, the sd 1.4 km/h against an error of 4.9 km/h)
  const double fps = 29.97, s = 0.05, sd_det = 1.76, tau = 1.0, sd_reg = 0.4;
  const double rho = std::exp(-1.0 / (tau * fps));
  const std::size_t n = 300;
  const traffic::PostprocessOptions o = test::all_visible(fps);
  const traffic::smoothing::Gaussian smoother({.sigma = 14});
  traffic::RegistrationSigma reg;
  reg.fallback_px = sd_reg;
  reg.reference_frame = -1;
  Rng rng(7);
  std::size_t rows = 0, in1 = 0, in2 = 0;
  double err_sum = 0, sigma_sum = 0;
  for (int t = 0; t < 40; ++t) {
    TrackTable tr;
    double ex = 0, ey = 0;
    for (std::size_t k = 0; k < n; ++k) {
      ex = ar1_step(ex, k, sd_det, rho, rng), ey = ar1_step(ey, k, sd_det, rho, rng);
      TrackRow r;
      r.frame = static_cast<FrameIndex>(k), r.id = 1;
      r.box = {1000 + ex + sd_reg * rng.standard_normal(), 5000 + ey + sd_reg * rng.standard_normal(), 90, 42};
      r.stabilized = r.box;
      r.length_px = 90, r.width_px = 42;
      tr.push_back(r);
    }
    traffic::DatasetTable d = traffic::postprocess(tr, PlaneGeo{s}, o, {}, smoother);
    (void)traffic::add_uncertainty(d, tr, plane_model(s, 0.0), reg, smoother,
                                   {.detector_sigma_px = sd_det, .detector_correlation_s = tau, .fps = fps});
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (!std::isfinite(d.speed_kmh[k]) || !std::isfinite(d.speed_sigma_kmh[k])) continue;
      const double e = std::abs(d.speed_kmh[k]);
      ++rows, in1 += e < d.speed_sigma_kmh[k], in2 += e < 2 * d.speed_sigma_kmh[k];
      err_sum += e, sigma_sum += d.speed_sigma_kmh[k];
    }
  }
  REQUIRE(rows > 1000);
  const double c1 = static_cast<double>(in1) / static_cast<double>(rows),
               c2 = static_cast<double>(in2) / static_cast<double>(rows);
  MESSAGE("standing: mean |error| " << err_sum / static_cast<double>(rows) << " km/h, mean sd "
                                    << sigma_sum / static_cast<double>(rows) << ", within 1 / 2 sd " << c1 << " / "
                                    << c2);
  CHECK(c1 > 0.4);
  CHECK(c2 > 0.9);
  CHECK(sigma_sum < 1.5 * err_sum);  // not covered by an sd far larger than the error either
}

TEST_CASE("uncertainty: a box cut by the frame's edge adds half its hidden part to the position sd") {
  // a vehicle 90 x 42 px when fully visible; in frames 20-29 it stands at the left border, which
  // hides 30 px of its width (the box is 60 px wide, its centre 15 px inward of the vehicle's):
  // those rows are not fully visible and their sd gets (30 / 2) px along x in quadrature
  const double fps = 29.97, s = 0.05;
  TrackTable tr;
  for (int k = 0; k < 60; ++k) {
    TrackRow r;
    r.frame = k, r.id = 1;
    const bool cut = k >= 20 && k < 30;
    r.box = {cut ? 25.0 : 100.0, 500, cut ? 60.0 : 90.0, 42};
    r.stabilized = r.box;
    r.length_px = 90, r.width_px = 42;
    tr.push_back(r);
  }
  traffic::PostprocessOptions o = test::all_visible(fps);
  o.visibility = {3840, 2160, 4};  // the cut rows touch the left edge (x - w / 2 = -5)
  const traffic::smoothing::Gaussian smoother({.sigma = 14});
  traffic::DatasetTable d = traffic::postprocess(tr, PlaneGeo{s}, o, {}, smoother);
  REQUIRE(d.visibility[25] == 0);
  REQUIRE(d.visibility[10] == 1);
  traffic::RegistrationSigma reg;
  reg.fallback_px = 0.3;
  reg.reference_frame = -1;
  const traffic::UncertaintyOptions uo{.fps = fps};
  (void)traffic::add_uncertainty(d, tr, plane_model(s, 0.0), reg, smoother, uo);
  const double base = s * std::sqrt(1.76 * 1.76 + 0.3 * 0.3);
  CHECK(d.position_sigma_m[10] == doctest::Approx(base));
  CHECK(d.position_sigma_m[25] == doctest::Approx(std::sqrt(base * base + s * s * 15 * 15 / 2)));
  traffic::UncertaintyOptions off = uo;
  off.truncation_term = false;
  (void)traffic::add_uncertainty(d, tr, plane_model(s, 0.0), reg, smoother, off);
  CHECK(d.position_sigma_m[25] == doctest::Approx(base));
}
