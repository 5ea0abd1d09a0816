// SPDX-License-Identifier: MIT
/// @file Oriented boxes (traffic/oriented_boxes.hpp) on constructed tracks: the heading follows a
/// turning trajectory and is held while standing still, the box takes the pixel dimensions,
/// projection to the original frame inverts the stabilisation, clipping keeps the visible part.
#include <cmath>

#include "geotrack/traffic/oriented_boxes.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
/// One track moving on a circle of radius 200 px at 4 px/frame (image axes), then standing.
TrackTable circle_track() {
  TrackTable t;
  for (int k = 0; k < 120; ++k) {
    const double a = k < 90 ? 4.0 * k / 200.0 : 4.0 * 89 / 200.0;  // angle along the circle
    const double x = 500 + 200 * std::cos(a), y = 500 + 200 * std::sin(a);
    TrackRow r{k, 7, Box{x, y, 40, 40}, Box{x, y, 40, 40}, 0, 0.9, 60, 24, false};
    t.push_back(r);
  }
  return t;
}
}  // namespace

TEST_CASE("oriented boxes: the heading follows the stabilised trajectory and is held at standstill") {
  const TrackTable t = circle_track();
  // Sigma 5 frames: frames 20..70 are more than 3 sigma from the start and from the stop at 90,
  // so their smoothing windows are symmetric and the averaged tangent is the true one.
  const auto ob = traffic::oriented_boxes(t, {.heading_smoothing = 5});
  REQUIRE(ob.status == Status::ok);
  CHECK(ob.vehicles == 1);
  double worst = 0;
  for (int k = 20; k < 70; ++k) {
    const double truth = 4.0 * k / 200.0 + M_PI / 2;  // tangent of the circle, travelling clockwise on screen
    worst = std::max(worst, std::abs(std::remainder(ob.heading_rad[static_cast<std::size_t>(k)] - truth, 2 * M_PI)));
  }
  INFO("worst heading error " << worst * 180 / M_PI << " deg");
  CHECK(worst < 2.0 * M_PI / 180);
  // Standing still from frame 90: the heading is held (finite), not noise.
  for (int k = 100; k < 120; ++k) CHECK(std::isfinite(ob.heading_rad[static_cast<std::size_t>(k)]));
  // The box: centre = stabilised centre, length/width = the track's pixel dimensions.
  const auto& b = ob.stabilized[40];
  CHECK(b.cx == t.cx_s[40]);
  CHECK(b.length == 60);
  CHECK(b.width == 24);
  const auto c = b.corners();
  CHECK((c[0] - c[1]).norm() == doctest::Approx(24));  // front edge = width
  CHECK((c[1] - c[2]).norm() == doctest::Approx(60));  // side = length
  // Front corners ahead of the centre along the heading.
  const Vec2 u(std::cos(b.heading_rad), std::sin(b.heading_rad));
  CHECK((0.5 * (c[0] + c[1]) - Vec2(b.cx, b.cy)).dot(u) == doctest::Approx(30));
}

TEST_CASE("oriented boxes: without a heading or dimensions the box is axis-aligned with the stabilised box's sides") {
  TrackTable t;
  for (int k = 0; k < 10; ++k)
    t.push_back({k, 1, Box{100, 100, 30, 50}, Box{100, 100, 30, 50}, 0, 0.9, NAN, NAN, false});
  const auto ob = traffic::oriented_boxes(t);
  CHECK(ob.never_moved == 1);
  CHECK(std::isnan(ob.heading_rad[0]));
  CHECK(ob.stabilized[0].length == 50);
  CHECK(ob.stabilized[0].width == 30);
  CHECK(ob.stabilized[0].heading_rad == doctest::Approx(M_PI / 2));
  CHECK(traffic::oriented_boxes(TrackTable{}).status == Status::empty_input);
  CHECK_THROWS_AS((void)traffic::oriented_boxes(t, {.heading_smoothing = 0}), Error);
}

TEST_CASE("oriented boxes: projection to the original frame inverts ref_from_cur") {
  const traffic::OrientedBox b{300, 200, 50, 20, 0.3};
  Homography ref_from_cur;
  ref_from_cur << 1.01, 0.02, -15, -0.02, 0.99, 8, 1e-6, -2e-6, 1;
  const auto q = traffic::to_original_frame(b, ref_from_cur);
  REQUIRE(q);
  const auto c = b.corners();
  for (int i = 0; i < 4; ++i) {
    const auto back = apply(ref_from_cur, q.corners[static_cast<std::size_t>(i)]);
    CHECK((back.point - c[static_cast<std::size_t>(i)]).norm() < 1e-9);
  }
  CHECK_FALSE(traffic::to_original_frame(b, Homography::Zero()));
}

TEST_CASE("oriented boxes: clipping keeps the visible part of a box leaving the frame") {
  // A box centred on the left edge: half of it is outside; its detection box is cut by the edge.
  const traffic::OrientedBox b{10, 100, 60, 20, 0.0};
  const auto c = b.corners();
  const std::array<Vec2, 4> quad{c[0], c[1], c[2], c[3]};
  const Box det = Box::from_xyxy({0, 90, 40, 110});
  const auto poly = traffic::visible_part(quad, det, 640, 480, 3);
  REQUIRE(poly.size() >= 3);
  double area = 0, xmin = 1e9;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % poly.size()];
    area += p.x() * q.y() - q.x() * p.y(), xmin = std::min(xmin, p.x());
  }
  CHECK(xmin >= 0);
  CHECK(std::abs(area) / 2 == doctest::Approx(40 * 20).epsilon(1e-6));  // x in [0, 40]: visible part of the 60 x 20 box
  // Inside the frame and away from the edges: unchanged.
  const traffic::OrientedBox in{300, 200, 60, 20, 0.7};
  const auto ic = in.corners();
  const auto p2 = traffic::visible_part({ic[0], ic[1], ic[2], ic[3]}, Box{300, 200, 60, 50}, 640, 480, 3);
  CHECK(p2.size() == 4);
  // Disjoint: empty.
  const std::array<Vec2, 4> far{Vec2(1000, 1000), Vec2(1010, 1000), Vec2(1010, 1010), Vec2(1000, 1010)};
  CHECK(traffic::clip_convex(far, quad).empty());
}
