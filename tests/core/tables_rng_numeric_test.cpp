// SPDX-License-Identifier: MIT
/// @file Tests of the track/detection tables, the NumPy-compatible RNG and numeric conventions.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/core/tables.hpp"

using namespace geotrack;

TEST_CASE("TrackTable sorts frame-major and by id then frame stably and indexes ids") {
  TrackTable t;
  auto add = [&](FrameIndex f, TrackId id) {
    TrackRow r;
    r.frame = f;
    r.id = id;
    r.box = {static_cast<double>(f), static_cast<double>(id), 1, 1};
    t.push_back(r);
  };
  add(1, 7), add(0, 3), add(0, 7), add(1, 3), add(2, 7);
  t.sort_frame_major();
  CHECK(t.frame == std::vector<FrameIndex>{0, 0, 1, 1, 2});
  CHECK(t.id == std::vector<TrackId>{3, 7, 7, 3, 7});  // input order kept within a frame
  t.sort_id_frame();
  CHECK(t.id == std::vector<TrackId>{3, 3, 7, 7, 7});
  CHECK(t.frame == std::vector<FrameIndex>{0, 1, 0, 1, 2});
  CHECK(t.cx[4] == 2.0);  // all columns moved together
  const auto idx = t.index_by_id();
  CHECK(idx.at(7) == std::vector<std::size_t>{2, 3, 4});
  t.filter([&](std::size_t i) { return t.frame[i] != 1; });
  CHECK(t.size() == 3);
  CHECK(t.row(2).frame == 2);
}

TEST_CASE("DetectionTable groups by frame in input order") {
  DetectionTable d;
  d.push_back(2, {Box{1, 1, 1, 1}, 0, 0.9});
  d.push_back(1, {Box{2, 2, 1, 1}, 1, 0.8});
  d.push_back(2, {Box{3, 3, 1, 1}, 2, 0.7});
  const auto byf = d.by_frame();
  CHECK(byf.size() == 2);
  CHECK(byf.at(2).size() == 2);
  CHECK(byf.at(2)[1].class_id == 2);
  CHECK(d.of_frame(1).front().score == 0.8);
}

TEST_CASE("Rng reproduces NumPy's legacy stream (reference/stabilisation.md section 4)") {
  // np.random.seed(0); np.random.uniform(-384, 384), uniform(-216, 216), uniform(-15, 15), ...
  Rng rng(0);
  CHECK(rng.uniform(-3840 / 10.0, 3840 / 10.0) == doctest::Approx(37.48877101618541).epsilon(1e-15));
  CHECK(rng.uniform(-216, 216) == doctest::Approx(92.961806272885212).epsilon(1e-15));
  CHECK(rng.uniform(-15, 15) == doctest::Approx(3.0829012821493151).epsilon(1e-15));
  CHECK(rng.uniform(0.95, 1.05) == doctest::Approx(1.0044883182996898).epsilon(1e-15));
  CHECK(rng.uniform(-5e-5, 5e-5) == doctest::Approx(-7.6345200661095299e-06).epsilon(1e-12));
  CHECK(rng.uniform(-5e-5, 5e-5) == doctest::Approx(1.4589411306665619e-05).epsilon(1e-12));
  CHECK(rng.uniform(0.75, 1.25) == doctest::Approx(0.9687936056313462).epsilon(1e-15));
  CHECK(rng.uniform(0.95, 1.05) == doctest::Approx(1.0391773000782081).epsilon(1e-15));
  CHECK(rng.randint(0, 5) == 0);
  CHECK(rng.uniform(0, 0.1) == doctest::Approx(0.027265629458011323).epsilon(1e-14));
  Rng a(42), b(42);
  for (int i = 0; i < 100; ++i) CHECK(a.standard_normal() == b.standard_normal());
}

TEST_CASE("NumPy rounding is half to even and Python repr is shortest round-trip") {
  CHECK(round_half_even(0.5) == 0.0);
  CHECK(round_half_even(1.5) == 2.0);
  CHECK(round_half_even(2.675, 2) == 2.68);  // numpy: 2.675 * 100 == 267.5 exactly, then half to even
  CHECK(round_half_even(0.125, 2) == 0.12);
  CHECK(std::signbit(round_half_even(-0.004, 2)));
  CHECK(python_repr(5.0) == "5.0");
  CHECK(python_repr(-0.0) == "-0.0");
  CHECK(python_repr(0.1) == "0.1");
  CHECK(python_repr(1e-05) == "1e-05");
  CHECK(python_repr(0.0001) == "0.0001");
  CHECK(python_repr(1234.5) == "1234.5");
  CHECK(python_repr(1e16) == "1e+16");
  CHECK(python_repr(123456789012345.6) == "123456789012345.6");
  CHECK(python_repr(37.4133123) == "37.4133123");
  CHECK(python_repr(std::numeric_limits<double>::quiet_NaN()) == "nan");
  CHECK(format_g_float32(1234.56789) == "1234.57");
  CHECK(format_g_float32(0.1) == "0.1");
  CHECK(format_g(1.0 / 3.0, 16) == "0.3333333333333333");
}

TEST_CASE("percentile_linear equals numpy.percentile") {
  const std::vector<double> v{4, 1, 3, 2};
  CHECK(percentile_linear(v, 25) == doctest::Approx(1.75));
  CHECK(percentile_linear(v, 0) == 1.0);
  CHECK(percentile_linear(v, 100) == 4.0);
  CHECK(std::isnan(percentile_linear(std::vector<double>{}, 25)));
}

TEST_CASE("Errors name the file and line and field and value and asserts reach a replaceable handler") {
  const Error e = make_error({"tracks.txt", 12, "xc"}, "not a number", "abc");
  CHECK(std::string(e.what()) == "tracks.txt:12: field 'xc': not a number (value 'abc')");
  CHECK(to_string(Status::no_consensus) == "no_consensus");
  static int calls = 0;
  const auto old = set_assert_handler([](const char*, const char*, const char*, int) { ++calls; });
  CHECK_THROWS_AS(detail::assert_failed("x", "y", "f", 1), std::logic_error);
  CHECK(calls == 1);
  set_assert_handler(old);
}
