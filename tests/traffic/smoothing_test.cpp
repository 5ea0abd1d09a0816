// SPDX-License-Identifier: MIT
/// @file The smoothers against SciPy fixtures (tests/traffic/fixtures/make_smoother_fixtures.py).
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include "geotrack/traffic/smoothing.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::traffic::smoothing;

namespace {
std::vector<double> signal(std::uint64_t n) {
  std::vector<double> x(n);
  for (std::uint64_t i = 0; i < n; ++i)
    x[i] = static_cast<double>((i * 2654435761ULL + n * 40503ULL + 12345ULL) % 4294967296ULL) / 4294967296.0 * 100.0 -
           50.0;
  return x;
}
}  // namespace

TEST_CASE("Smoothers equal SciPy gaussian_filter1d and savgol_filter for every boundary mode") {
  std::ifstream in(test::source_dir() / "tests/traffic/fixtures/smoother_fixtures.txt");
  REQUIRE(in.good());
  std::string header, values;
  std::getline(in, header);
  int blocks = 0;
  double worst = 0;
  while (std::getline(in, header) && std::getline(in, values)) {
    std::istringstream h(header);
    std::string kind, mode;
    std::uint64_t n = 0;
    std::vector<double> y;
    const std::vector<double> x = [&] {
      if (h >> kind; kind == "gauss") {
        double sigma = 0, truncate = 0;
        h >> sigma >> truncate >> mode >> n;
        auto xs = signal(n);
        y.resize(n);
        Gaussian g({.sigma = sigma, .truncate = truncate, .boundary = parse_boundary(mode), .cval = 0.5});
        g(xs, y);
        return xs;
      }
      int window = 0, order = 0;
      h >> window >> order >> mode >> n;
      auto xs = signal(n);
      y.resize(n);
      SavitzkyGolay s({.window = window, .order = order, .boundary = parse_boundary(mode), .cval = 0.5});
      s(xs, y);
      return xs;
    }();
    std::istringstream v(values);
    for (std::uint64_t i = 0; i < n; ++i) {
      double e = 0;
      v >> e;
      const double err = std::abs(y[i] - e);
      worst = std::max(worst, err);
      if (err > 1e-12) {
        INFO(header << " index " << i << " got " << y[i] << " want " << e);
        CHECK(err <= 1e-12);
        break;
      }
    }
    ++blocks;
  }
  MESSAGE("fixture blocks: " << blocks << ", worst abs error " << worst);
  CHECK(blocks > 500);
}

TEST_CASE("Smoother defaults and option validation") {
  const Gaussian g;
  CHECK(g.options().sigma == 14.0);
  CHECK(g.options().truncate == 3.0);
  CHECK(g.options().boundary == Boundary::reflect);
  CHECK(g.radius() == 42);
  const SavitzkyGolay s;
  CHECK(s.options().order == 2);
  CHECK(s.options().boundary == Boundary::nearest);
  CHECK_THROWS_AS(Gaussian({.sigma = 0}), Error);
  CHECK_THROWS_AS(Gaussian({.boundary = Boundary::interp}), Error);
  CHECK_THROWS_AS(SavitzkyGolay({.window = 4}), Error);
  CHECK_THROWS_AS(SavitzkyGolay({.window = 5, .order = 5}), Error);
  CHECK_THROWS_AS((void)parse_boundary("wrap"), Error);
  // A constant signal stays constant in every index-mapping mode, even far shorter than the radius.
  for (Boundary b : {Boundary::reflect, Boundary::mirror, Boundary::nearest}) {
    std::vector<double> x(3, 2.5), y(3);
    Gaussian({.boundary = b})(x, y);
    for (double v : y) CHECK(v == doctest::Approx(2.5).epsilon(1e-14));
  }
}
