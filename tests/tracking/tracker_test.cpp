// SPDX-License-Identifier: MIT
/// @file Tracker behaviour: defaults, validation, the cascade's rules (first frame, ID gaps,
/// one-frame removal quirk, empty frames in both modes), GMC policies and robustness cases.
#include <cmath>
#include <limits>
#include <set>

#include "geotrack/io/mot.hpp"
#include "geotrack/tracking.hpp"
#include "golden_support.hpp"
#include "test_support.hpp"
#include "tracker_rows.hpp"

using namespace geotrack;
using tracking::BotSort;
using tracking::ByteTrack;

using test::det;
using test::ids;

// Explicit instantiations: every member compiles. With geotrack::instances
// linked, the library holds these (src/instances/tracking.cpp) and a second definition would break
// the one-definition rule; the sanitizer build, header-only, compiles them here.
#ifndef GEOTRACK_INSTANCES
template class geotrack::tracking::BasicTracker<geotrack::tracking::KalmanXywh, geotrack::tracking::NoGmc>;
template class geotrack::tracking::BasicTracker<geotrack::tracking::KalmanXyah, geotrack::tracking::NoGmc>;
template class geotrack::tracking::BasicTracker<geotrack::tracking::KalmanXywh, geotrack::tracking::ExternalWarps>;
template class geotrack::tracking::BasicTracker<geotrack::tracking::KalmanXywh, geotrack::tracking::RegistrarGmc>;
#endif

TEST_CASE("tracker: defaults are the paper's and validation names the field") {
  const tracking::TrackerOptions o;
  CHECK(o.track_high_thresh == 0.5);
  CHECK(o.track_low_thresh == 0.1);
  CHECK(o.new_track_thresh == 0.6);
  CHECK(o.match_thresh == 0.8);
  CHECK(o.second_match_thresh == 0.5);
  CHECK(o.unconfirmed_match_thresh == 0.7);
  CHECK(o.duplicate_iou_distance == 0.15);
  CHECK(o.track_buffer == 30);
  CHECK(o.frame_rate == 30);
  CHECK(o.fuse_score);
  CHECK_FALSE(o.update_on_empty_frame);
  CHECK_THROWS_WITH_AS(BotSort<>({.match_thresh = 1.5}), doctest::Contains("match_thresh"), Error);
  CHECK_THROWS_AS(BotSort<>({.match_thresh = 0}), Error);
  CHECK_THROWS_AS(ByteTrack({.track_low_thresh = 0.7}), Error);
  CHECK_THROWS_AS(ByteTrack({.track_buffer = -1}), Error);
  CHECK_THROWS_AS(ByteTrack({.frame_rate = std::numeric_limits<double>::quiet_NaN()}), Error);
}

TEST_CASE("tracker: kalman XYWH update equals the textbook formula") {
  using K = tracking::KalmanXywh;
  K::State x;
  K::Covariance P;
  K::initiate(K::Measurement(100, 50, 40, 20), x, P);
  K::predict(x, P);
  const K::State x0 = x;
  const K::Covariance P0 = P;
  const K::Measurement z(103, 49, 41, 19);
  K::update(x, P, z);
  Eigen::Matrix<double, 4, 8> H = Eigen::Matrix<double, 4, 8>::Zero();
  H.leftCols<4>().setIdentity();
  const Eigen::Vector4d r(x0[2] / 20, x0[3] / 20, x0[2] / 20, x0[3] / 20);
  const Eigen::Matrix4d S = H * P0 * H.transpose() + Eigen::Matrix4d(r.cwiseAbs2().asDiagonal());
  const Eigen::Matrix<double, 8, 4> Kg = P0 * H.transpose() * S.inverse();
  CHECK((x - (x0 + Kg * (z - H * x0))).norm() < 1e-9);
  CHECK((P - (P0 - Kg * S * Kg.transpose())).norm() < 1e-9);
  // Initial covariance of the reference: 2 sp w, then 10 sv w.
  K::initiate(K::Measurement(0, 0, 40, 20), x, P);
  CHECK(P(0, 0) == doctest::Approx(std::pow(2.0 / 20 * 40, 2)));
  CHECK(P(5, 5) == doctest::Approx(std::pow(10.0 / 160 * 20, 2)));
  using A = tracking::KalmanXyah;
  A::State y;
  A::Covariance Q;
  A::initiate(A::measure({0, 0, 40, 20}), y, Q);
  CHECK(y[2] == doctest::Approx(2.0));
  CHECK(Q(2, 2) == doctest::Approx(1e-4));
  CHECK(A::box(y).w == doctest::Approx(40));
}

TEST_CASE("tracker: first frame reports new tracks and later frames only confirmed ones") {
  BotSort<> t;
  const Detections f0 = {det(100, 100, 40, 20, 0.9), det(300, 100, 40, 20, 0.55), det(500, 100, 40, 20, 0.7, 2)};
  const auto r0 = t.update(f0);
  CHECK(ids(r0) == std::set<TrackId>{1, 2});  // 0.55 is high but below new_track_thresh 0.6
  for (const auto& r : r0) CHECK(r.det_index == (r.id == 1 ? 0u : 2u));
  // Frame 2: a new object appears: it is unconfirmed (not reported) and takes ID 3.
  const Detections f1 = {det(101, 100, 40, 20, 0.9), det(501, 100, 40, 20, 0.7, 2), det(900, 400, 40, 20, 0.8)};
  CHECK(ids(t.update(f1)) == std::set<TrackId>{1, 2});
  CHECK(t.next_id() == 4);
  // Frame 3: the unconfirmed track is not seen: it is removed, leaving a gap in the IDs.
  const Detections f2 = {det(102, 100, 40, 20, 0.9), det(502, 100, 40, 20, 0.7, 2), det(900, 800, 40, 20, 0.8)};
  CHECK(ids(t.update(f2)) == std::set<TrackId>{1, 2});
  const Detections f3 = {det(103, 100, 40, 20, 0.9), det(503, 100, 40, 20, 0.7, 2), det(900, 800, 40, 20, 0.8)};
  const auto r3 = t.update(f3);
  CHECK(ids(r3) == std::set<TrackId>{1, 2, 4});  // ID 3 died unconfirmed; ID 4 is confirmed now
  for (const auto& r : r3)
    if (r.id == 2) CHECK(r.class_id == 2);
}

TEST_CASE("tracker: a track removed in this frame can be re-found under its old ID in the next") {
  // Track 1 is seen once, then lost; it is removed when frame_id - end_frame > 30, i.e. at the
  // 32nd frame, but stays in the pool one more frame (reference quirk).
  const Detection a = det(100, 100, 40, 20, 0.9), b = det(600, 300, 40, 20, 0.9);
  for (const int reappear : {33, 34}) {
    CAPTURE(reappear);
    ByteTrack t;
    CHECK(ids(t.update(Detections{a, b})) == std::set<TrackId>{1, 2});
    for (int f = 2; f < reappear; ++f) CHECK(ids(t.update(Detections{b})) == std::set<TrackId>{2});
    const auto r = t.update(Detections{a, b});
    if (reappear == 33)
      CHECK(ids(r) == std::set<TrackId>{1, 2});  // re-found: old ID
    else
      CHECK(ids(r) == std::set<TrackId>{2});  // gone: a new unconfirmed track
  }
}

TEST_CASE("tracker: empty frames are skipped in 8.0.x mode and processed in the later mode") {
  const Detection a = det(100, 100, 40, 20, 0.9);
  BotSort<> old_mode;
  BotSort<> new_mode({.update_on_empty_frame = true});
  for (auto* t : {&old_mode, &new_mode}) {
    CHECK(t->update(Detections{a}).size() == 1);
    CHECK(t->update(Detections{}).empty());
  }
  CHECK(old_mode.frames_processed() == 1);
  CHECK(old_mode.num_lost() == 0);
  CHECK(new_mode.frames_processed() == 2);
  CHECK(new_mode.num_lost() == 1);
  // 40 empty frames: the old mode keeps the track alive, the new mode ages it out.
  for (int i = 0; i < 40; ++i) (void)old_mode.update(Detections{}), (void)new_mode.update(Detections{});
  CHECK(ids(old_mode.update(Detections{a})) == std::set<TrackId>{1});
  CHECK(new_mode.update(Detections{a}).empty());  // a new, unconfirmed track
  CHECK(new_mode.next_id() == 3);
  // A frame whose detections are all below the low threshold is not empty: the update runs.
  BotSort<> t;
  (void)t.update(Detections{a});
  CHECK(t.update(Detections{det(100, 100, 40, 20, 0.05)}).empty());
  CHECK(t.frames_processed() == 2);
  CHECK(t.num_lost() == 1);
}

TEST_CASE("tracker: robustness to NaN and negative boxes and to scores outside the unit range") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  BotSort<> t;
  const Detections f0 = {det(nan, 100, 40, 20, 0.9),  det(100, 100, -40, 20, 0.9),
                         det(200, 100, 40, 0, 0.9),   det(300, 100, 40, 20, nan),
                         det(400, 100, 40, 20, -0.3), det(500, 100, 40, 20, 1.7),
                         det(600, 100, 40, 20, 0.8),  det(700, 100, std::numeric_limits<double>::infinity(), 20, 0.9)};
  const auto r0 = t.update(f0);
  // Invalid boxes and NaN or negative scores are ignored; a score above 1 is used as given.
  REQUIRE(r0.size() == 2);
  std::set<std::size_t> idx;
  for (const auto& r : r0) idx.insert(r.det_index);
  CHECK(idx == std::set<std::size_t>{5, 6});
  for (const auto& r : r0)
    if (r.det_index == 5) CHECK(r.score == doctest::Approx(1.7));
  // Only invalid detections: the update runs (the frame is not empty) and both tracks are lost.
  CHECK(t.update(Detections{det(nan, nan, nan, nan, nan)}).empty());
  CHECK(t.num_lost() == 2);
  // The tracks come back.
  const auto r2 = t.update(f0);
  CHECK(r2.size() == 2);
  for (const auto& r : r2) {
    CHECK(r.box.is_finite());
    CHECK(r.box.w > 0);
  }
}

TEST_CASE("tracker: 10000 detections in one frame") {
  Detections d;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) d.push_back(det(20 + 40.0 * j, 20 + 30.0 * i, 30, 20, 0.8 + 0.001 * (j % 100)));
  ByteTrack t;
  const auto r0 = t.update(d);
  CHECK(r0.size() == 10000);
  for (auto& x : d) x.box.cx += 2;
  const auto r1 = t.update(d);
  REQUIRE(r1.size() == 10000);
  for (const auto& r : r1) CHECK(static_cast<std::size_t>(r.id) == r.det_index + 1);
  CHECK(t.next_id() == 10001);
}

TEST_CASE("tracker: frames out of order in the input file are grouped by frame") {
  test::TempDir dir;
  io::write_file_atomic(dir / "d.txt",
                        "3,-1,10,10,5,5,0.9,1\n1,-1,0,0,5,5,0.8,0\n3,-1,50,50,5,5,0.7,2\n2 -1 1 1 5 5 0.6 0\n");
  const auto frames = io::detections_by_frame(io::read_mot(dir / "d.txt"));
  REQUIRE(frames.size() == 3);
  CHECK(frames.begin()->first == 0);
  const Detections& f2 = frames.at(2);
  REQUIRE(f2.size() == 2);
  CHECK(f2[0].class_id == 1);  // file order within the frame
  CHECK(f2[1].box.cx == doctest::Approx(52.5));
  io::write_file_atomic(dir / "bad.txt", "0,-1,1,1,5,5,0.9\n");
  CHECK_THROWS_WITH_AS((void)io::read_mot(dir / "bad.txt"), doctest::Contains("bad.txt:1"), Error);
  io::write_file_atomic(dir / "bad2.txt", "1,-1,1,x,5,5,0.9\n");
  CHECK_THROWS_WITH_AS((void)io::read_mot(dir / "bad2.txt"), doctest::Contains("'y'"), Error);
}

TEST_CASE("tracker: RegistrarGmc derives the warps from ref_from_cur homographies") {
  tracking::RegistrarGmc g;
  auto translation = [](double x, double y) {
    Homography h = Homography::Identity();
    h(0, 2) = x, h(1, 2) = y;
    return h;
  };
  CHECK(g.estimate(translation(0, 0)) == tracking::identity_warp());
  // ref_from_cur moves by -t per frame: the camera pans, the scene moves by +t in the image.
  const tracking::Affine2 w = g.estimate(translation(-1.5, 0.75));
  CHECK(w(0, 2) == doctest::Approx(1.5));
  CHECK(w(1, 2) == doctest::Approx(-0.75));
  // An invalid homography gives the identity and keeps the previous one.
  Homography bad = Homography::Constant(std::numeric_limits<double>::quiet_NaN());
  CHECK(g.estimate(bad) == tracking::identity_warp());
  const tracking::Affine2 w2 = g.estimate(translation(-4.5, 2.25));
  CHECK(w2(0, 2) == doctest::Approx(3.0));
  // A rotation by theta: cur_from_prev = R(-theta)... compare with the explicit product.
  Homography r1 = Homography::Identity();
  const double th = 0.01;
  r1.topLeftCorner<2, 2>() << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  tracking::RegistrarGmc g2;
  (void)g2.estimate(Homography::Identity());
  const tracking::Affine2 w3 = g2.estimate(r1);
  const Homography want = r1.inverse();
  CHECK((w3 - want.topRows<2>()).norm() < 1e-12);
}

TEST_CASE("golden synth: BoT-SORT with RegistrarGmc equals ExternalWarps fed the derived warps") {
  GEOTRACK_REQUIRE_DATA("tracker-golden-synth/det.txt");
  const auto frames = io::detections_by_frame(io::read_mot(test::data_path("tracker-golden-synth/det.txt")));
  const auto truth = io::read_mot(test::data_path("tracker-golden-synth/trk_botsort_truewarp.txt"));
  // ref_from_cur of frame k (0-based): the scene moves by t = (1.5, -0.75) px per frame.
  std::vector<Homography> h(60);
  for (int k = 0; k < 60; ++k) {
    h[static_cast<std::size_t>(k)] = Homography::Identity();
    h[static_cast<std::size_t>(k)](0, 2) = -1.5 * k, h[static_cast<std::size_t>(k)](1, 2) = 0.75 * k;
  }
  BotSort<tracking::RegistrarGmc> reg;
  const auto rows = test::run_frames(reg, frames, 59, [&](FrameIndex k) { return &h[static_cast<std::size_t>(k)]; });
  // Warps as RegistrarGmc sees them: across the skipped frame 45 (index 44) it warps by 2t.
  std::map<FrameIndex, tracking::Affine2> warps;
  for (FrameIndex k = 1; k < 60; ++k) {
    tracking::Affine2 a = tracking::identity_warp();
    const double n = k == 45 ? 2 : 1;
    a(0, 2) = 1.5 * n, a(1, 2) = -0.75 * n;
    warps[k] = a;
  }
  BotSort<tracking::ExternalWarps> ext({}, tracking::ExternalWarps(warps));
  std::vector<FrameIndex> ks(60);
  for (FrameIndex k = 0; k < 60; ++k) ks[static_cast<std::size_t>(k)] = k;
  const auto rows2 = test::run_frames(ext, frames, 59, [&](FrameIndex k) { return &ks[static_cast<std::size_t>(k)]; });
  REQUIRE(rows.size() == rows2.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    CHECK(rows[i].frame == rows2[i].frame);
    CHECK(rows[i].out.id == rows2[i].out.id);
    CHECK((std::abs(rows[i].out.box.cx - rows2[i].out.box.cx) < 1e-9));
  }
  // Before the skipped frame it equals the reference run with the true warps.
  io::MotTable head;
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (truth.frame[i] < 44)
      head.push_back(truth.frame[i], truth.id[i], {truth.x[i], truth.y[i], truth.w[i], truth.h[i]}, truth.score[i],
                     truth.class_id[i]);
  std::vector<test::RunRow> early;
  for (const auto& r : rows)
    if (r.frame < 44) early.push_back(r);
  test::check_parity(test::compare_rows(head, early));
}

TEST_CASE("tracker: an external warp per frame bypasses the policy and reset restarts IDs") {
  BotSort<> t;
  const Detection a = det(100, 100, 40, 20, 0.9);
  (void)t.update(Detections{a});
  tracking::Affine2 w = tracking::identity_warp();
  w(0, 2) = 10;
  const auto r = t.update(Detections{det(110, 100, 40, 20, 0.9)}, w);
  REQUIRE(r.size() == 1);
  CHECK(r[0].id == 1);
  CHECK(r[0].box.cx == doctest::Approx(110).epsilon(1e-3));
  t.reset();
  CHECK(t.next_id() == 1);
  CHECK(t.update(Detections{a})[0].id == 1);
}

namespace {
tracking::Affine2 rotation_warp(double deg, double cx, double cy) {
  const double a = deg * 3.14159265358979323846 / 180;
  tracking::Affine2 w;
  w << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0;
  w.col(2) = Eigen::Vector2d(cx, cy) - w.leftCols<2>() * Eigen::Vector2d(cx, cy);  // about (cx, cy)
  return w;
}
}  // namespace

TEST_CASE("tracker: each Kalman filter warps its own state under a pure rotation") {
  // Regression: the tracker rotated every 2-vector of the mean, which is BoT-SORT's
  // (x, y, w, h) rule but turned ByteTrack's (aspect, height) pair as if it were a point.
  const tracking::Affine2 w = rotation_warp(30, 0, 0);
  const Eigen::Matrix2d R = w.leftCols<2>();
  {
    using A = tracking::KalmanXyah;
    A::State x;
    A::Covariance P;
    A::initiate(A::measure({80, 90, 40, 20}), x, P);
    x.tail<4>() << 1.5, -0.5, 0.01, 0.2;
    const A::State x0 = x;
    const A::Covariance P0 = P;
    A::apply_warp(x, P, w);
    CHECK((x.head<2>() - R * x0.head<2>()).norm() < 1e-12);          // centre: a point
    CHECK((x.segment<2>(4) - R * x0.segment<2>(4)).norm() < 1e-12);  // its velocity: a vector
    CHECK(x[2] == x0[2]);                                            // aspect kept
    CHECK(x[3] == doctest::Approx(x0[3]).epsilon(1e-12));            // height kept (no scale)
    CHECK(x[6] == x0[6]);
    CHECK(x[7] == doctest::Approx(x0[7]).epsilon(1e-12));
    CHECK(P(2, 2) == doctest::Approx(P0(2, 2)).epsilon(1e-12));
    CHECK(P(3, 3) == doctest::Approx(P0(3, 3)).epsilon(1e-12));
    CHECK((P - P.transpose()).norm() < 1e-12);
    CHECK(P.llt().info() == Eigen::Success);  // still positive definite
    // A similarity with scale 2 doubles the height and keeps the aspect.
    tracking::Affine2 s = w;
    s.leftCols<2>() *= 2;
    A::initiate(A::measure({80, 90, 40, 20}), x, P);
    A::apply_warp(x, P, s);
    CHECK(x[2] == doctest::Approx(2.0));
    CHECK(x[3] == doctest::Approx(40.0));
  }
  {
    using K = tracking::KalmanXywh;  // the reference's rule: R8 = kron(I4, R)
    K::State x;
    K::Covariance P;
    K::initiate(K::Measurement(80, 90, 40, 20), x, P);
    const K::State x0 = x;
    K::apply_warp(x, P, w);
    for (int b = 0; b < 4; ++b) CHECK((x.segment<2>(2 * b) - R * x0.segment<2>(2 * b)).norm() < 1e-12);
  }
}

TEST_CASE("tracker: ByteTrack with camera-motion compensation follows a rotating camera") {
  // A vehicle standing still on the ground while the camera turns 2 degrees per frame about the
  // image centre: with the warps, every frame's detection is where the warped track predicts it.
  ByteTrack t;
  const double cx = 960, cy = 540;
  Eigen::Vector2d p(1300, 700);
  TrackId id = 0;
  for (int k = 0; k < 30; ++k) {
    const tracking::Affine2 w = rotation_warp(2, cx, cy);
    if (k > 0) p = w.leftCols<2>() * p + w.col(2);
    const Detections d{det(p.x(), p.y(), 30, 30, 0.9)};  // a square box keeps its size under rotation
    const auto rows = k == 0 ? t.update(d) : t.update(d, w);
    REQUIRE(rows.size() == 1);
    if (k == 0) id = rows[0].id;
    CHECK(rows[0].id == id);
    CHECK(rows[0].box.h == doctest::Approx(30).epsilon(0.02));
    CHECK(rows[0].box.w == doctest::Approx(30).epsilon(0.02));
  }
  CHECK(t.next_id() == 2);  // one track over the whole rotation
}

TEST_CASE("tracker: coasted frames count towards the lost-track buffer") {
  tracking::TrackerOptions o;
  o.track_buffer = 6;  // frames a lost track survives
  BotSort<> coasting(o), control(o);
  const std::vector<Detection> one = {det(100, 100, 40, 20, 0.9)};
  const std::vector<Detection> none = {det(900, 900, 40, 20, 0.2)};  // a low-score box far away: not empty
  for (BotSort<>* t : {&coasting, &control}) {
    for (int frame = 0; frame < 3; ++frame) (void)t->update(one);
    (void)t->update(none);  // the vehicle leaves: lost
    CHECK(t->num_lost() == 1);
  }
  for (int frame = 0; frame < 6; ++frame) (void)coasting.coast();
  CHECK(coasting.num_lost() == 1);  // ageing happens on detected frames
  for (BotSort<>* t : {&coasting, &control}) (void)t->update(none), (void)t->update(none);
  CHECK(coasting.num_lost() == 0);  // 9 frames since its last match > 6 (removed, then dropped a frame later)
  CHECK(control.num_lost() == 1);   // 3 frames
}
