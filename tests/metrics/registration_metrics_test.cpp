// SPDX-License-Identifier: MIT
/// @file Tests of the registration metrics on hand-computed cases (paper §3.4.3, eqs. 6-7).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "geotrack/metrics/registration.hpp"

using namespace geotrack;
using namespace geotrack::metrics;

namespace {
Homography translation(double tx, double ty) {
  Homography h = Homography::Identity();
  h(0, 2) = tx;
  h(1, 2) = ty;
  return h;
}
Homography rotation_about(double deg, double cx, double cy) {
  const double a = deg * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
  Homography r = Homography::Identity();
  r(0, 0) = c, r(0, 1) = -s, r(1, 0) = s, r(1, 1) = c;
  return translation(cx, cy) * r * translation(-cx, -cy);
}
}  // namespace

TEST_CASE("mean corner error is zero for the exact inverse and the residual shift otherwise") {
  const Homography h = translation(5, -3) * rotation_about(10, 50, 40);
  CHECK(mean_corner_error(h, h.inverse(), 100, 80) == doctest::Approx(0).epsilon(1e-12));
  // truth moves by +5 px in x, the estimate moves back by only 4 px: 1 px at every corner.
  CHECK(mean_corner_error(translation(5, 0), translation(-4, 0), 100, 80) == doctest::Approx(1.0));
  // a 3-4-5 residual at each corner
  CHECK(mean_corner_error(translation(3, 4), Homography::Identity(), 100, 80) == doctest::Approx(5.0));
  // an estimate that sends a corner to infinity is +inf
  Homography bad = Homography::Identity();
  bad(2, 0) = -0.01;  // z = 0 at x = 100
  CHECK(std::isinf(mean_corner_error(Homography::Identity(), bad, 100, 80)));
}

TEST_CASE("HEA counts errors strictly below epsilon") {
  const std::vector<double> e = {0.5, 1.0, 1.5, 0.99, kInf};
  CHECK(hea(e, 1.0) == doctest::Approx(0.4));
  CHECK(hea(e, 1.5) == doctest::Approx(0.6));
  CHECK(hea(e, 2.0) == doctest::Approx(0.8));
  CHECK(std::isnan(hea(std::vector<double>{}, 1.0)));
}

TEST_CASE("homography error norm is the unnormalised Frobenius norm of inv(H) - H_est") {
  Homography h = Homography::Identity();
  h(0, 0) = 2, h(1, 1) = 2;
  CHECK(homography_error_norm(h, Homography::Identity()) == doctest::Approx(std::sqrt(0.5)));
  CHECK(homography_error_norm(h, h.inverse()) == doctest::Approx(0).epsilon(1e-15));
  CHECK(std::isinf(homography_error_norm(Homography::Zero(), Homography::Identity())));
}

TEST_CASE("MIoU rotation bias: the exact inverse gives miou_aabb below 1 and miou_polygon equal to 1") {
  const std::vector<Box> original = {{50, 50, 10, 10}};
  const Homography h = rotation_about(45, 50, 50);
  // distorted box: axis-aligned box of the rotated square, side 10 sqrt(2)
  const MappedBox d = map_box(h, original[0]);
  REQUIRE(d);
  CHECK(d.box.w == doctest::Approx(10 * std::sqrt(2.0)));
  const std::vector<Box> distorted = {d.box};
  // round trip by the exact inverse: a 20 x 20 box about the same centre -> IoU 100 / 400
  CHECK(miou_aabb(original, distorted, h.inverse()) == doctest::Approx(0.25));
  CHECK(miou_polygon(original, h, h.inverse()) == doctest::Approx(1.0));
  // without rotation both agree: a 1 px shift of a 2 x 2 box along both axes -> 1 / 7
  const std::vector<Box> small = {{1, 1, 2, 2}};
  const std::vector<Box> same = {{1, 1, 2, 2}};
  CHECK(miou_aabb(small, same, translation(1, 1)) == doctest::Approx(1.0 / 7));
  CHECK(miou_polygon(small, Homography::Identity(), translation(1, 1)) == doctest::Approx(1.0 / 7));
  CHECK(std::isnan(miou_aabb({}, {}, Homography::Identity())));
}

TEST_CASE("polygon clipping gives exact areas for convex and concave subjects") {
  using geotrack::metrics::detail::Polygon;
  const Polygon sq = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const Polygon tri = {{1, -1}, {3, 1}, {1, 3}};  // clockwise or not, clip handles both
  CHECK(metrics::detail::area(sq) == doctest::Approx(4));
  // the triangle's part inside the square: x in [1, 2], |y - 1| <= x - 1 + ... -> area 1.5 - 0 ...
  // computed by hand: the triangle covers x in [1, 3]; inside x <= 2 the slice is a trapezoid with
  // heights 4 (x = 1) and 2 (x = 2), clipped to y in [0, 2]: heights 2 and 2 -> area 2.
  CHECK(metrics::detail::area(metrics::detail::clip_by_convex(tri, sq)) == doctest::Approx(2.0));
  const Polygon reversed = {{0, 2}, {2, 2}, {2, 0}, {0, 0}};
  CHECK(metrics::detail::area(metrics::detail::clip_by_convex(tri, reversed)) == doctest::Approx(2.0));
  // a concave L-shaped subject clipped by the unit square [0, 1]^2 keeps its inner corner
  const Polygon l = {{0, 0}, {2, 0}, {2, 0.5}, {0.5, 0.5}, {0.5, 2}, {0, 2}};
  const Polygon unit = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  CHECK(metrics::detail::area(metrics::detail::clip_by_convex(l, unit)) == doctest::Approx(0.75));
  // disjoint
  const Polygon far = {{5, 5}, {6, 5}, {6, 6}};
  CHECK(metrics::detail::clip_by_convex(far, sq).empty());
}

TEST_CASE("median and timing statistics follow NumPy") {
  CHECK(median({3, 1, 2}) == 2);
  CHECK(median({4, 1, 3, 2}) == 2.5);
  CHECK(std::isnan(median({})));
  const std::vector<double> t = {0.03, 0.01, 0.02, 0.04};
  const TimingStats s = timing_stats(t);
  CHECK(s.count == 4);
  CHECK(s.mean_s == doctest::Approx(0.025));
  CHECK(s.median_s == doctest::Approx(0.025));
  CHECK(s.min_s == 0.01);
  CHECK(s.max_s == 0.04);
}
