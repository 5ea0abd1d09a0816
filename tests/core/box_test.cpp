// SPDX-License-Identifier: MIT
/// @file Tests of Box conversions, IoU, clipping and enlargement.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "geotrack/core/box.hpp"

using geotrack::Box;

TEST_CASE("Box converts between centre and corner and top-left and YOLO forms") {
  const Box b{100, 50, 20, 10};
  const auto c = b.xyxy();
  CHECK(c.x1 == 90);
  CHECK(c.y1 == 45);
  CHECK(c.x2 == 110);
  CHECK(c.y2 == 55);
  CHECK(Box::from_xyxy(c) == b);
  const auto t = b.tlwh();
  CHECK(t.x == 90);
  CHECK(t.y == 45);
  CHECK(Box::from_tlwh(t) == b);
  const auto y = b.yolo(200, 100);
  CHECK(y.xc == doctest::Approx(0.5));
  CHECK(y.h == doctest::Approx(0.1));
  CHECK(Box::from_yolo(y, 200, 100) == b);
}

TEST_CASE("IoU of identical and disjoint and nested and partially overlapping boxes") {
  const Box a{10, 10, 10, 10};
  CHECK(geotrack::iou(a, a) == 1.0);
  CHECK(geotrack::iou(a, Box{100, 100, 10, 10}) == 0.0);
  CHECK(geotrack::iou(a, Box{10, 10, 5, 5}) == doctest::Approx(0.25));
  // Shifted by half a width: intersection 50, union 150.
  CHECK(geotrack::iou(a, Box{15, 10, 10, 10}) == doctest::Approx(1.0 / 3.0));
}

TEST_CASE("IoU and area of zero-size and negative and non-finite boxes are zero") {
  const Box zero{5, 5, 0, 0};
  CHECK(zero.area() == 0.0);
  CHECK(geotrack::iou(zero, zero) == 0.0);
  CHECK(Box{5, 5, -3, 4}.area() == 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_FALSE(Box{nan, 0, 1, 1}.is_finite());
  CHECK_FALSE(Box{0, 0, inf, 1}.is_valid());
  CHECK(geotrack::iou(Box{nan, 0, 1, 1}, Box{0, 0, 1, 1}) == 0.0);
  CHECK(geotrack::iou(Box{0, 0, inf, 1}, Box{0, 0, 1, 1}) == 0.0);
}

TEST_CASE("Clipping to the image and enlargement about the centre") {
  const Box b{5, 5, 20, 20};  // corners (-5,-5)-(15,15)
  const Box c = b.clipped(10, 10);
  CHECK(c == Box{5, 5, 10, 10});
  const Box outside = Box{-50, -50, 10, 10}.clipped(10, 10);
  CHECK(outside.area() == 0.0);
  const Box e = Box{10, 20, 10, 4}.enlarged(0.15);
  CHECK(e.cx == 10);
  CHECK(e.w == doctest::Approx(11.5));
  CHECK(e.h == doctest::Approx(4.6));
}

TEST_CASE("Corners are in the order TL TR BR BL") {
  const auto cs = geotrack::corners(Box{0, 0, 2, 4});
  CHECK(cs[0] == std::array<double, 2>{-1, -2});
  CHECK(cs[1] == std::array<double, 2>{1, -2});
  CHECK(cs[2] == std::array<double, 2>{1, 2});
  CHECK(cs[3] == std::array<double, 2>{-1, 2});
}
