// SPDX-License-Identifier: MIT
/// @file Tests of homography application, box mapping, composition and inversion.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "geotrack/core/homography.hpp"

using namespace geotrack;

TEST_CASE("Applying a homography divides by z") {
  Homography h = Homography::Identity();
  h(2, 2) = 2.0;
  const auto m = apply(h, Vec2(4, 6));
  REQUIRE(m);
  CHECK(m.point.x() == 2.0);
  CHECK(m.point.y() == 3.0);
}

TEST_CASE("A point sent to infinity is a degenerate status and not a crash") {
  Homography h = Homography::Identity();
  h(2, 0) = -1.0;  // z = 1 - x: x = 1 maps to infinity
  CHECK(apply(h, Vec2(1, 0)).status == Status::degenerate);
  const auto mb = map_box(h, Box{1, 0, 2, 2});  // TL corner x=0 fine, TR x=2 fine; centre-line x=1 not a corner
  CHECK(mb.status == Status::ok);
  CHECK(map_box(h, Box{0, 0, 2, 2}).status == Status::degenerate);  // corners at x = -1 and x = 1
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(apply(Homography::Identity(), Vec2(nan, 0)).status == Status::degenerate);
}

TEST_CASE("The stabilised box is the axis-aligned box of the mapped corners") {
  // Rotation by 90 degrees about the origin: (x, y) -> (-y, x).
  Homography r;
  r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const auto mb = map_box(r, Box{10, 0, 4, 2});
  REQUIRE(mb);
  CHECK(mb.box.cx == doctest::Approx(0));
  CHECK(mb.box.cy == doctest::Approx(10));
  CHECK(mb.box.w == doctest::Approx(2));
  CHECK(mb.box.h == doctest::Approx(4));
  // 45 degrees inflates the box: a 2x2 square becomes 2*sqrt(2) wide.
  const double c = std::cos(M_PI / 4), s = std::sin(M_PI / 4);
  Homography r45;
  r45 << c, -s, 0, s, c, 0, 0, 0, 1;
  const auto m45 = map_box(r45, Box{0, 0, 2, 2});
  CHECK(m45.box.w == doctest::Approx(2 * std::sqrt(2.0)));
}

TEST_CASE("Composition and inversion follow the dst_from_src naming") {
  Homography ref_from_a = Homography::Identity();
  ref_from_a(0, 2) = 5;
  Homography a_from_b = Homography::Identity();
  a_from_b(1, 2) = -3;
  const Homography ref_from_b = compose(ref_from_a, a_from_b);
  const auto p = apply(ref_from_b, Vec2(0, 0));
  CHECK(p.point.x() == 5);
  CHECK(p.point.y() == -3);
  const auto inv = invert(ref_from_b);
  REQUIRE(inv);
  const auto back = apply(inv.matrix, p.point);
  CHECK(back.point.norm() == doctest::Approx(0).epsilon(1e-12));
  CHECK(invert(Homography::Zero()).status == Status::degenerate);
  Homography singular = Homography::Identity();
  singular.row(2) = singular.row(1);
  CHECK(invert(singular).status == Status::degenerate);
  Homography withnan = Homography::Identity();
  withnan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK(invert(withnan).status == Status::degenerate);
}
