// SPDX-License-Identifier: MIT
/// @file Unit tests of the traffic stages: class vote, short tracks, interpolation, visibility,
/// dimensions (contract suite over both estimators), kinematics, lanes, probe comparison, and the
/// postprocess chain with the optional inputs.
#include <doctest/doctest.h>

#include "geotrack/core/rng.hpp"
#include "geotrack/metrics/probe.hpp"
#include "geotrack/traffic.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::traffic;

namespace {
TrackTable straight_track(TrackId id, int rows, double vx, double vy, double w = 90, double h = 40) {
  TrackTable t;
  for (int k = 0; k < rows; ++k) {
    TrackRow r;
    r.frame = k, r.id = id;
    r.box = {500 + vx * k, 500 + vy * k, w, h};
    r.stabilized = r.box;
    r.score = 0.9;
    t.push_back(r);
  }
  return t;
}
/// Identity georeferencer: px -> metres 1:1.
struct PlaneGeo {
  [[nodiscard]] GeoPoint georeference(const Vec2& p) const { return {p, p.y(), p.x(), p, true}; }
};
static_assert(Georeferencer<PlaneGeo>);
/// A minimal smoother (the concept's documentation example).
struct Identity {
  void operator()(std::span<const double> x, std::span<double> y) const { std::copy(x.begin(), x.end(), y.begin()); }
};
static_assert(smoothing::Smoother<Identity>);
}  // namespace

TEST_CASE("Class vote sums confidences and breaks ties to the lowest id") {
  const std::vector<ClassId> c = {2, 0, 2, 1};
  CHECK(vote_class(c, std::vector<double>{0.4, 0.9, 0.4, 0.1}) == 0);
  CHECK(vote_class(c, std::vector<double>{0.5, 0.9, 0.5, 0.1}) == 2);
  CHECK(vote_class(std::vector<ClassId>{3, 1}, std::vector<double>{0.5, 0.5}) == 1);
  TrackTable t = straight_track(1, 3, 1, 0);
  t.class_id = {3, 3, 0};
  apply_class_vote(t);
  CHECK(t.class_id == std::vector<ClassId>{3, 3, 3});
}

TEST_CASE("Short-track filter boundary and interpolated rows") {
  TrackTable t = straight_track(1, 15, 1, 0);
  TrackTable u = straight_track(2, 14, 1, 0);
  for (std::size_t i = 0; i < u.size(); ++i) t.push_back(u.row(i));
  TrackTable a = t;
  drop_short_tracks(a, {.min_rows = 15});
  CHECK(a.size() == 15);
  TrackTable b = t;
  drop_short_tracks(b, {.min_rows = 15, .inclusive = true});
  CHECK(b.empty());
  TrackTable c = t;
  c.interpolated[0] = 1;
  drop_short_tracks(c, {.min_rows = 15, .count_interpolated = false});
  CHECK(c.empty());
}

TEST_CASE("Gap interpolation fills short gaps linearly and flags them") {
  TrackTable t = straight_track(1, 10, 2, 0);
  t.filter([](std::size_t i) { return i != 3 && i != 4 && i != 9; });
  TrackRow far = t.row(0);
  far.frame = 60;
  t.push_back(far);
  const std::size_t added = interpolate_gaps(t, {.max_gap_frames = 30});
  CHECK(added == 2);  // frames 3 and 4; the gap 8 -> 60 (51 frames) stays
  CHECK(t.has_interpolated_column);
  REQUIRE(t.size() == 10);
  CHECK(t.frame[3] == 3);
  CHECK(t.interpolated[3] == 1);
  CHECK(t.cx[4] == doctest::Approx(508));
  CHECK_THROWS_AS(interpolate_gaps(t, {.max_gap_frames = 0}), Error);
}

TEST_CASE("Visibility uses W - 1 - eps and H - 1 - eps") {
  const VisibilityOptions o{.frame_width_px = 100, .frame_height_px = 50, .margin_px = 4};
  CHECK(is_visible(50, 25, 10, 10, o));
  CHECK(!is_visible(9, 25, 10, 10, o));  // left edge 4: not > 4
  CHECK(is_visible(9.01, 25, 10, 10, o));
  CHECK(!is_visible(90, 25, 10, 10, o));  // right edge 95: not < 95
  CHECK(is_visible(89.99, 25, 10, 10, o));
  CHECK(!is_visible(std::nan(""), 25, 10, 10, o));
}

TEST_CASE_TEMPLATE_DEFINE("DimensionEstimator contract", E, dimension_contract) {
  const E est;
  SUBCASE("a vehicle moving along x gives its box sides") {
    const TrackTable t = straight_track(1, 40, 5, 0, 90, 40);
    for_each_track(t, [&](const TrackView& v, auto) {
      const Dimensions d = est.estimate(v);
      CHECK(d.length_px == doctest::Approx(90));
      CHECK(d.width_px == doctest::Approx(40));
    });
  }
  SUBCASE("no visible row gives NaN") {
    const TrackTable t = straight_track(1, 5, 0, 0, 2000, 40);
    for_each_track(t, [&](const TrackView& v, auto) { CHECK(!est.estimate(v).valid()); });
  }
}
TEST_CASE_TEMPLATE_INVOKE(dimension_contract, AzimuthFilterEstimator, NaiveDimensionEstimator);

TEST_CASE("Azimuth filter rejects diagonal motion and the ratio filter stationary square boxes") {
  const AzimuthFilterEstimator est;
  CHECK(est.r_px() == doctest::Approx(45.87).epsilon(1e-3));
  TrackTable diag = straight_track(1, 40, 5, 5, 90, 80);
  for_each_track(diag, [&](const TrackView& v, auto) { CHECK(!est.estimate(v).valid()); });
  TrackTable parked = straight_track(1, 20, 0, 0, 90, 60);  // ratio 1.5 < kappa_car 1.83
  for_each_track(parked, [&](const TrackView& v, auto) { CHECK(!est.estimate(v).valid()); });
  TrackTable bus = straight_track(1, 20, 0, 0, 300, 100);
  bus.class_id.assign(bus.size(), 1);  // ratio 3 >= 2.85
  for_each_track(bus, [&](const TrackView& v, auto) { CHECK(est.estimate(v).length_px == 300); });
  CHECK(est.kappa(-1) == 1.70);
  CHECK_THROWS_AS(AzimuthFilterEstimator({.theta_bar_deg = 91}), Error);
  const MetricDimensions m = metric_dimensions({90, 40}, 3840, 2160, [](const Vec2& p) {
    Vec2 q = 0.5 * p;
    return q;
  });
  CHECK(m.length_m == doctest::Approx(45));
  CHECK(m.width_m == doctest::Approx(20));
}

TEST_CASE("Kinematics: constant speed with missing frames filled and first rows empty") {
  const std::vector<FrameIndex> f = {0, 1, 2, 4, 5};
  const std::vector<double> x = {0, 1, 2, 4, 5}, y(5, 0.0);
  const KinematicsOptions o{.fps = 10};
  const auto k = track_kinematics(f, x, y, smoothing::Gaussian{}, o);
  CHECK(std::isnan(k.speed_mps[0]));
  CHECK(k.speed_mps[1] == doctest::Approx(10));
  CHECK(k.speed_mps[4] == doctest::Approx(10));
  CHECK(std::isnan(k.accel_mps2[1]));
  CHECK(k.accel_mps2[2] == doctest::Approx(0).epsilon(1e-9));
  const auto few = track_kinematics(std::span(f).first(2), std::span(x).first(2), std::span(y).first(2), Identity{}, o);
  CHECK(std::isnan(few.speed_mps[1]));
  CHECK_THROWS_AS(validate(KinematicsOptions{.fps = 0}), Error);
}

TEST_CASE("postprocess with segmentation and timestamps and interpolation and extraction") {
  TrackTable t = straight_track(1, 30, 3, 0);
  t.filter([](std::size_t i) { return i != 10; });
  RoadSegmentation seg;
  seg.lanes.push_back({"1_1", 2, {Vec2(0, 0), Vec2(0, 1000), Vec2(540, 1000), Vec2(540, 0)}});
  const std::vector<FrameIndex> lf = {0, 1, 2};
  const std::vector<std::string> ls = {"a", "b", "c"};
  const FrameTimestamps ts(lf, ls);
  PostprocessOptions o;
  o.run_extraction = true;
  o.interpolate = true;
  o.kinematics.fps = 1;
  const DatasetTable d = postprocess(t, PlaneGeo{}, o, {.timestamps = &ts, .segmentation = &seg});
  REQUIRE(d.size() == 30);
  CHECK(d.has_interpolated);
  CHECK(d.interpolated[10] == 1);
  CHECK(std::isnan(d.speed_kmh[10]));  // interpolated rows carry no kinematics
  CHECK(d.speed_kmh[11] == doctest::Approx(3 * 3.6));
  CHECK(d.timestamp[1] == "b");
  CHECK(d.timestamp[5] == kMissingTimestamp);
  CHECK(d.road_section[0] == "1_1");
  CHECK(d.lane[0] == 2);
  CHECK(d.lane[29] == kNoLane);  // x = 587 is outside
  CHECK(d.length_m[0] == doctest::Approx(90));
}

TEST_CASE("postprocess with zero_standing reads 0 where the vehicle stands and equals zero_standing_speeds") {
  // 60 frames standing with a 0.05 m jitter, then 60 frames at 1 m/frame (30 m/s at 30 frames/s)
  TrackTable t;
  for (int k = 0; k < 120; ++k) {
    TrackRow r;
    r.frame = k, r.id = 4, r.score = 0.9;
    const double x = k < 60 ? 500 + (k % 2 ? 0.05 : -0.05) : 500 + (k - 59);
    r.box = {x, 500, 90, 40};
    r.stabilized = r.box;
    t.push_back(r);
  }
  PostprocessOptions o;
  o.kinematics.fps = 30;
  const DatasetTable ref = postprocess(t, PlaneGeo{}, o);
  o.zero_standing = true;
  const DatasetTable z = postprocess(t, PlaneGeo{}, o);
  CHECK(ref.speed_kmh[30] > 1);  // the reference: the smoothed magnitude of the jitter
  CHECK(z.speed_kmh[30] == 0);
  CHECK(z.accel_mps2[30] == 0);
  CHECK(z.speed_kmh[110] == ref.speed_kmh[110]);  // moving: unchanged
  DatasetTable again = ref;
  CHECK(zero_standing_speeds(again, 30) > 40);
  for (std::size_t i = 1; i < z.size(); ++i) {
    CAPTURE(i);
    CHECK(again.speed_kmh[i] == z.speed_kmh[i]);
    if (std::isfinite(z.accel_mps2[i])) CHECK(again.accel_mps2[i] == z.accel_mps2[i]);
  }
}

TEST_CASE("Probe comparison: d_P is the distance to the line through the two nearest points") {
  const std::vector<Vec2> traj = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const std::vector<double> v = {10, 10, 20, 20};
  const std::vector<Vec2> ref = {{1.25, 0.5}, {3.5, -2}};
  const std::vector<double> rv = {12, 0.5};
  const auto s = metrics::compare_probe(traj, v, ref, rv);
  REQUIRE(s.samples.size() == 2);
  CHECK(s.samples[0].d_p_m == doctest::Approx(0.5));
  CHECK(s.samples[0].nearest == 1);
  CHECK(s.samples[0].second == 2);
  const double d1 = std::hypot(0.25, 0.5), d2 = std::hypot(0.75, 0.5);
  CHECK(s.samples[0].dv == doctest::Approx(12 - (d2 / (d1 + d2) * 10 + d1 / (d1 + d2) * 20)));
  CHECK(s.samples[1].d_p_m == doctest::Approx(2));
  CHECK(s.speed_samples == 1);  // v_ref 0.5 <= 1 is left out
  CHECK(metrics::compare_probe(std::span(traj).first(1), std::span(v).first(1), ref, rv).status == Status::empty_input);
}

TEST_CASE("id_frame_order equals a full sort for dense and sparse ids") {
  Rng rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const std::size_t n = 1 + static_cast<std::size_t>(rng.randint(0, 300));
    std::vector<TrackId> id(n);
    std::vector<FrameIndex> fr(n);
    const std::int64_t span = trial % 2 ? 20 : 1000000000;
    for (std::size_t i = 0; i < n; ++i) id[i] = rng.randint(0, span), fr[i] = rng.randint(0, 30);
    std::vector<std::size_t> want(n);
    std::iota(want.begin(), want.end(), std::size_t{0});
    std::sort(want.begin(), want.end(), [&](auto a, auto b) {
      return id[a] != id[b] ? id[a] < id[b] : (fr[a] != fr[b] ? fr[a] < fr[b] : a < b);
    });
    CHECK(traffic::detail::id_frame_order(id, fr) == want);
  }
}
