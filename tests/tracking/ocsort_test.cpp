// SPDX-License-Identifier: MIT
/// @file OC-SORT and Deep OC-SORT on constructed scenes: the defaults, SORT's Kalman matrices,
/// observation-centric re-update (the virtual trajectory over a gap, replayed exactly against a
/// textbook filter written out here), momentum (a reversed match rejected), recovery (re-found
/// from the last observation when the prediction has drifted), output rules (min hits, max age,
/// boxes = detections), and Deep OC-SORT's camera-motion compensation, dynamic appearance and
/// appearance-driven association; hand-computed cases: the CMC of the SORT state (J x, J P J^T),
/// the IoU gate on either side of iou_threshold, BYTE before the recovery stage, and the adaptive
/// appearance weight deciding an assignment.
#include <cmath>
#include <map>
#include <set>

#include "geotrack/core/rng.hpp"

#include "geotrack/tracking/ocsort.hpp"
#include "test_support.hpp"
#include "tracker_rows.hpp"

using namespace geotrack;
using tracking::OcSort;

using test::det;

namespace {
/// The ID reported for detection `index` in this frame's output (0 when not reported).
TrackId id_of(std::span<const tracking::TrackOutput> rows, std::size_t index) {
  for (const auto& r : rows)
    if (r.det_index == index) return r.id;
  return 0;
}
}  // namespace

TEST_CASE("ocsort: defaults are the paper's and the release's") {
  const tracking::OcSortOptions o;
  CHECK(o.delta_t == 3);
  CHECK(o.inertia == 0.2);
  CHECK(o.iou_threshold == 0.3);
  CHECK(o.min_hits == 3);
  CHECK(o.max_age == 30);
  CHECK(o.det_thresh == 0.6);
  CHECK_FALSE(o.use_byte);
  CHECK(o.alpha_fixed_emb == 0.95);  // Deep OC-SORT
  CHECK_THROWS_AS(OcSort({.iou_threshold = 0}), Error);
  CHECK_THROWS_AS(OcSort({.delta_t = 0}), Error);
  CHECK_THROWS_WITH_AS(OcSort({.det_thresh = 0.05, .low_thresh = 0.1}), doctest::Contains("low_thresh"), Error);
}

TEST_CASE("ocsort: SortKalman holds SORT's box model with the release's noise") {
  // SORT's constant-velocity model of (cx, cy, s = w h, r = w / h, vcx, vcy, vs): r has no
  // velocity, the measurement is the first four; the noise of the OC-SORT release: P0 = 10 I with
  // the velocity variances 10 * 1000, R = diag(1, 1, 10, 10), Q = diag(1, 1, 1, 1, 0.01, 0.01, 1e-4).
  // Each matrix is read back through the filter's own steps and compared with written-out values.
  using KF = tracking::detail::SortKalman;
  const auto require_matrix = [](const KF::Covariance& got, const std::array<std::array<double, 7>, 7>& want,
                                 const char* what) {
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) {
        INFO(what << "(" << i << ", " << j << ")");
        CHECK(got(i, j) ==
              doctest::Approx(want[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)]).epsilon(1e-12));
      }
  };
  // z of a box and the box of a state: (10, 20)-(50, 40) is centre (30, 30), s 800, r 40 / 20.
  const KF::Measurement z = KF::measure({10, 20, 50, 40});
  CHECK(z[0] == 30);
  CHECK(z[1] == 30);
  CHECK(z[2] == 800);
  CHECK(z[3] == doctest::Approx(2.0).epsilon(1e-6));
  // P0 and the initial state: the measurement, zero velocity.
  KF::State x;
  KF::Covariance P;
  KF::initiate(KF::Measurement(1, 2, 3, 4), x, P);
  for (int i = 0; i < 7; ++i) CHECK(x[i] == std::array<double, 7>{1, 2, 3, 4, 0, 0, 0}[static_cast<std::size_t>(i)]);
  require_matrix(P,
                 {{{10, 0, 0, 0, 0, 0, 0},
                   {0, 10, 0, 0, 0, 0, 0},
                   {0, 0, 10, 0, 0, 0, 0},
                   {0, 0, 0, 10, 0, 0, 0},
                   {0, 0, 0, 0, 10000, 0, 0},
                   {0, 0, 0, 0, 0, 10000, 0},
                   {0, 0, 0, 0, 0, 0, 10000}}},
                 "P0");
  // F, column by column: predict a unit state with no covariance; Q: what the prediction adds.
  const std::array<std::array<double, 7>, 7> F{{{1, 0, 0, 0, 1, 0, 0},
                                                {0, 1, 0, 0, 0, 1, 0},
                                                {0, 0, 1, 0, 0, 0, 1},
                                                {0, 0, 0, 1, 0, 0, 0},
                                                {0, 0, 0, 0, 1, 0, 0},
                                                {0, 0, 0, 0, 0, 1, 0},
                                                {0, 0, 0, 0, 0, 0, 1}}};
  for (int k = 0; k < 7; ++k) {
    x = KF::State::Unit(k);
    P.setZero();
    KF::predict(x, P);
    for (int i = 0; i < 7; ++i) {
      INFO("F(" << i << ", " << k << ")");
      CHECK(x[i] == F[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)]);
    }
    require_matrix(P,
                   {{{1, 0, 0, 0, 0, 0, 0},
                     {0, 1, 0, 0, 0, 0, 0},
                     {0, 0, 1, 0, 0, 0, 0},
                     {0, 0, 0, 1, 0, 0, 0},
                     {0, 0, 0, 0, 0.01, 0, 0},
                     {0, 0, 0, 0, 0, 0.01, 0},
                     {0, 0, 0, 0, 0, 0, 1e-4}}},
                   "Q");
  }
  // F P F^T + Q with P = I: position variances 1 + 1 + 1, velocity 1 + q, position-velocity 1.
  x.setZero();
  P.setIdentity();
  KF::predict(x, P);
  require_matrix(P,
                 {{{3, 0, 0, 0, 1, 0, 0},
                   {0, 3, 0, 0, 0, 1, 0},
                   {0, 0, 3, 0, 0, 0, 1},
                   {0, 0, 0, 2, 0, 0, 0},
                   {1, 0, 0, 0, 1.01, 0, 0},
                   {0, 1, 0, 0, 0, 1.01, 0},
                   {0, 0, 1, 0, 0, 0, 1.0001}}},
                 "F F^T + Q");
  // H and R: from x = 0, P = I, a unit measurement of component m moves component m by
  // 1 / (1 + R_mm) and nothing else (H = [I 0]); the posterior variance is R_mm / (1 + R_mm).
  const std::array<double, 4> gain{0.5, 0.5, 1.0 / 11, 1.0 / 11}, post{0.5, 0.5, 10.0 / 11, 10.0 / 11};
  for (int m = 0; m < 4; ++m) {
    x.setZero();
    P.setIdentity();
    KF::update(x, P, KF::Measurement::Unit(m));
    for (int i = 0; i < 7; ++i) {
      INFO("update of z[" << m << "], state " << i);
      CHECK(x[i] == doctest::Approx(i == m ? gain[static_cast<std::size_t>(m)] : 0.0).epsilon(1e-12));
      CHECK(P(i, i) == doctest::Approx(i < 4 ? post[static_cast<std::size_t>(i)] : 1.0).epsilon(1e-12));
    }
  }
}

namespace {
/// A textbook Kalman filter written out here, independent of SortKalman: SORT's model with the
/// release's noise (the values of the test above), P = (I - K H) P.
struct TextbookKalman {
  Eigen::Matrix<double, 7, 1> x = Eigen::Matrix<double, 7, 1>::Zero();
  Eigen::Matrix<double, 7, 7> P = Eigen::Matrix<double, 7, 7>::Zero();
  static Eigen::Matrix<double, 7, 7> F() {
    Eigen::Matrix<double, 7, 7> f = Eigen::Matrix<double, 7, 7>::Identity();
    f(0, 4) = f(1, 5) = f(2, 6) = 1;
    return f;
  }
  static Eigen::Matrix<double, 4, 7> H() { return Eigen::Matrix<double, 4, 7>::Identity(); }
  void init(const Eigen::Vector4d& z) {
    x << z, 0, 0, 0;
    P = Eigen::Matrix<double, 7, 1>(10, 10, 10, 10, 1e4, 1e4, 1e4).asDiagonal();
  }
  void predict() {
    x = F() * x;
    P = F() * P * F().transpose();
    P.diagonal() += Eigen::Matrix<double, 7, 1>(1, 1, 1, 1, 0.01, 0.01, 1e-4);
  }
  void update(const Eigen::Vector4d& z) {
    const Eigen::Matrix4d S = H() * P * H().transpose() + Eigen::Vector4d(1, 1, 10, 10).asDiagonal().toDenseMatrix();
    const Eigen::Matrix<double, 7, 4> K = P * H().transpose() * S.inverse();
    x += K * (z - H() * x);
    P = (Eigen::Matrix<double, 7, 7>::Identity() - K * H()) * P;
  }
};
/// (cx, cy, w h, w / (h + 1e-6)) of a box given by its centre and size.
Eigen::Vector4d z_of(double cx, double cy, double w, double h) { return {cx, cy, w * h, w / (h + 1e-6)}; }
}  // namespace

TEST_CASE("ocsort: the re-update replays the gap's virtual trajectory exactly") {
  // A box 40 x 20 moving right at 4 px/frame for 8 frames (0..7), unseen for 5 frames (8..12)
  // while it turns down and grows, re-found in frame 13 as 44 x 22. Expected filter, by the textbook filter above: the
  // prediction of frame 8 (saved when the track was first missed), then for each of the 6 steps
  // from the last observation (frame 7) to the new one the interpolated centre, width and height
  // (w = sqrt(s r), h = sqrt(s / r) of the two measurements), a prediction between steps, and the
  // new observation once more.
  OcSort t;
  for (int k = 0; k < 8; ++k) (void)t.update(Detections{det(100 + 4.0 * k, 200, 40, 20)});
  TextbookKalman kf;
  kf.init(z_of(100, 200, 40, 20));
  for (int k = 1; k < 8; ++k) kf.predict(), kf.update(z_of(100 + 4.0 * k, 200, 40, 20));
  const auto before = t.tracks();
  REQUIRE(before.size() == 1);
  for (int i = 0; i < 7; ++i)
    CHECK(before[0].state[static_cast<std::size_t>(i)] == doctest::Approx(kf.x[i]).epsilon(1e-9));
  kf.predict();                  // frame 8, the first missed frame: the state saved for the re-update
  TextbookKalman coasting = kf;  // the counterfactual without re-update: predictions only
  for (int k = 8; k < 13; ++k) (void)t.update(Detections{});
  (void)t.update(Detections{det(136, 204, 44, 22)});  // frame 13: matched, not reported (hit streak 1 < min_hits)
  REQUIRE(t.num_tracks() == 1);
  CHECK(t.tracks()[0].time_since_update == 0);  // re-found: the same track
  const Eigen::Vector4d z1 = z_of(128, 200, 40, 20), z2 = z_of(136, 204, 44, 22);
  const double w1 = std::sqrt(z1[2] * z1[3]), h1 = std::sqrt(z1[2] / z1[3]);
  const double w2 = std::sqrt(z2[2] * z2[3]), h2 = std::sqrt(z2[2] / z2[3]);
  const int gap = 13 - 7;
  for (int i = 1; i <= gap; ++i) {
    const double f = static_cast<double>(i) / gap;
    const double w = w1 + (w2 - w1) * f, h = h1 + (h2 - h1) * f;
    kf.update({z1[0] + (z2[0] - z1[0]) * f, z1[1] + (z2[1] - z1[1]) * f, w * h, w / h});
    if (i < gap) kf.predict();
  }
  kf.update(z2);
  for (int k = 9; k <= 13; ++k) coasting.predict();
  coasting.update(z2);
  const auto after = t.tracks();
  REQUIRE(after.size() == 1);
  for (int i = 0; i < 7; ++i)
    CHECK(after[0].state[static_cast<std::size_t>(i)] == doctest::Approx(kf.x[i]).epsilon(1e-9));
  // The check can tell: without the re-update (predictions over the gap, one update) the centre
  // ends 0.45 px away, ~1e6 times the tolerance above.
  CHECK(std::abs(coasting.x[0] - kf.x[0]) > 0.3);
  CHECK(std::abs(after[0].state[0] - coasting.x[0]) > 0.3);
  // Physically: the velocity moved from the old 4 px/frame right towards the virtual
  // trajectory's (8 / 6 right, 4 / 6 down).
  CHECK(after[0].state[4] < before[0].state[4] - 1.0);
  CHECK(after[0].state[5] > 0.2);
  // The observation-centric direction (dy, dx): from the last observation (none delta_t back).
  CHECK(after[0].velocity[0] == doctest::Approx(4 / std::hypot(4.0, 8.0)).epsilon(1e-4));
  CHECK(after[0].velocity[1] == doctest::Approx(8 / std::hypot(4.0, 8.0)).epsilon(1e-4));
}

TEST_CASE("ocsort: momentum rejects a reversed match") {
  // A track moving right at 3 px/frame; in frame 10 two detections: one 15 px ahead of the
  // prediction, one 13 px behind it (slightly higher IoU, but against the motion: behind the
  // observation delta_t frames back). Without momentum the better IoU wins; with it, the
  // detection ahead does.
  const auto run = [](double inertia) {
    OcSort t({.inertia = inertia});
    for (int k = 0; k < 10; ++k) (void)t.update(Detections{det(200 + 3.0 * k, 100, 100, 50)});
    const double pred = 200 + 3.0 * 10;
    const Detections two{det(pred + 15, 100, 100, 50), det(pred - 13, 100, 100, 50)};
    const auto rows = t.update(two);
    return id_of(rows, 0) == 1 ? 0 : id_of(rows, 1) == 1 ? 1 : -1;
  };
  CHECK(run(0.0) == 1);  // IoU alone: the reversed one
  CHECK(run(0.2) == 0);  // the paper's inertia: the consistent one
}

TEST_CASE("ocsort: recovery re-finds a track from its last observation after its prediction drifted") {
  // Fast right motion (12 px/frame, boxes 40 px wide), then the vehicle stops and is missed for
  // three frames: the prediction runs ~48 px ahead (IoU < 0.3) but the last observation still
  // overlaps the detection, so the second association keeps the ID.
  OcSort t;
  for (int k = 0; k < 10; ++k) (void)t.update(Detections{det(100 + 12.0 * k, 300, 40, 40)});
  (void)t.update(Detections{}), (void)t.update(Detections{}), (void)t.update(Detections{});
  const auto tr = t.tracks();
  REQUIRE(tr.size() == 1);
  const Box stop{100 + 12.0 * 9 + 2, 300, 40, 40};
  CHECK(iou(tr[0].kalman_box, stop) < 0.3);
  auto rows = t.update(Detections{{stop, 0, 0.9}});
  // Not reported yet (hit streak restarts at 1 < min_hits), but matched: no second track.
  CHECK(t.num_tracks() == 1);
  (void)t.update(Detections{{stop, 0, 0.9}});
  rows = t.update(Detections{{stop, 0, 0.9}});
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].id == 1);
}

TEST_CASE("ocsort: output rules - min hits and boxes are the detections and max age") {
  OcSort t;
  // Frames 1..3 (frame count <= min_hits): every matched track is reported at once.
  auto rows = t.update(Detections{det(100, 100, 30, 30)});
  REQUIRE(rows.size() == 1);
  for (int k = 1; k < 6; ++k) rows = t.update(Detections{det(100 + k, 100, 30, 30), det(500, 500, 30, 30)});
  // The second object appeared in frame 2 (count <= 3): reported from its creation; the box
  // written is the detection itself, not the filter's.
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].box.cx == 105);
  // A new object in frame 7 needs min_hits = 3 consecutive matches (creation + 3 updates).
  std::map<int, std::size_t> reported;
  for (int k = 6; k < 11; ++k) {
    rows = t.update(Detections{det(100 + k, 100, 30, 30), det(500, 500, 30, 30), det(800, 100, 30, 30)});
    reported[k] = rows.size();
  }
  CHECK(reported[6] == 2);
  CHECK(reported[7] == 2);
  CHECK(reported[8] == 2);
  CHECK(reported[9] == 3);
  // Max age: an object gone for 25 frames is recovered with its ID, one gone 35 frames is not.
  const auto gone = [](int frames) {
    OcSort s;
    for (int k = 0; k < 5; ++k) (void)s.update(Detections{det(300, 300, 40, 40)});
    for (int k = 0; k < frames; ++k) (void)s.update(Detections{});
    for (int k = 0; k < 3; ++k) (void)s.update(Detections{det(300, 300, 40, 40)});
    const auto r = s.update(Detections{det(300, 300, 40, 40)});
    return r.empty() ? TrackId{0} : r[0].id;
  };
  CHECK(gone(25) == 1);
  CHECK(gone(35) == 2);
}

TEST_CASE("ocsort: invalid detections are ignored and low scores need BYTE") {
  OcSort t;
  const Detections d{det(100, 100, 30, 30),
                     {Box{NAN, 1, 2, 3}, 0, 0.9},
                     {Box{50, 50, -1, 5}, 0, 0.9},
                     det(400, 400, 30, 30, NAN),
                     det(700, 700, 30, 30, 0.3),
                     det(1000, 100, 30, 30, INFINITY),
                     det(100, 1000, 30, 30, -INFINITY)};
  const auto rows = t.update(d);
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].det_index == 0);
  REQUIRE(t.tracks().size() == 1);  // the infinite scores started no track either
  // An infinite score next to a track would enter the whole-matrix association (score x direction).
  for (int k = 1; k < 5; ++k) {
    const auto next = t.update(Detections{det(100 + 2 * k, 100, 30, 30), det(102 + 2 * k, 100, 30, 30, INFINITY)});
    REQUIRE(next.size() == 1);
    CHECK(next[0].det_index == 0);
  }
  // BYTE: a track continued through low-score detections (0.1 < s < 0.6) when use_byte is on.
  const auto continued = [](bool byte) {
    OcSort s({.use_byte = byte});
    for (int k = 0; k < 5; ++k) (void)s.update(Detections{det(100 + k, 100, 30, 30)});
    for (int k = 5; k < 8; ++k) (void)s.update(Detections{det(100 + k, 100, 30, 30, 0.3)});
    return s.tracks().front().time_since_update;
  };
  CHECK(continued(true) == 0);
  CHECK(continued(false) == 3);
}

TEST_CASE("deepocsort: without embeddings and camera motion it is OC-SORT") {
  tracking::DeepOcSort<> d;
  OcSort o;
  Rng rng(3);
  std::vector<Eigen::Vector2d> pos(25);
  for (auto& p : pos) p = {rng.uniform(50, 1800), rng.uniform(50, 1000)};
  for (int k = 0; k < 80; ++k) {
    Detections dets;
    for (std::size_t i = 0; i < pos.size(); ++i) {
      pos[i] += Eigen::Vector2d(rng.uniform(-3, 3), rng.uniform(-3, 3));
      if (rng.uniform01() < 0.15) continue;
      dets.push_back(det(pos[i].x(), pos[i].y(), 30, 18, rng.uniform(0.3, 1.0)));
    }
    const auto a = d.update(dets);
    const auto b = o.update(dets);
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) CHECK((a[i].id == b[i].id && a[i].det_index == b[i].det_index));
  }
}

TEST_CASE("deepocsort: camera-motion compensation keeps IDs under a 20 px/frame pan") {
  // Static objects 30 px wide seen by a camera panning 20 px/frame: consecutive boxes overlap by
  // IoU 0.2 < 0.3, so OC-SORT starts new tracks every frame; with the warps the IDs persist.
  std::map<FrameIndex, tracking::Affine2> warps;
  for (int k = 1; k < 30; ++k) {
    warps[k] = tracking::identity_warp();
    warps[k](0, 2) = -20;
  }
  const auto tracks_started = [&](bool cmc) {
    tracking::DeepOcSort<tracking::ExternalWarps> t({}, tracking::ExternalWarps(warps));
    std::size_t reported = 0;
    for (FrameIndex k = 0; k < 30; ++k) {
      const Detections d{det(1500 - 20.0 * static_cast<double>(k), 300, 30, 30),
                         det(1200 - 20.0 * static_cast<double>(k), 600, 30, 30)};
      reported += t.update(d, cmc ? &k : nullptr).size();
    }
    CHECK(reported >= (cmc ? 60U : 0U));
    return t.next_id() - 1;
  };
  CHECK(tracks_started(true) == 2);
  CHECK(tracks_started(false) == 60);
}

TEST_CASE("deepocsort: dynamic appearance - the EMA factor depends on the detection score") {
  // Track embedding e, detection embedding n (orthogonal unit vectors): after an update with
  // score s the track's embedding is alpha e + (1 - alpha) n, normalised, with
  // alpha = 0.95 + 0.05 (1 - (s - 0.6) / 0.4).
  const auto after = [](double score) {
    tracking::DeepOcSort<> t;
    tracking::Embeddings e{2, {1.0f, 0.0f}}, n{2, {0.0f, 1.0f}};
    (void)t.update(Detections{det(100, 100, 40, 40, 0.9)}, tracking::identity_warp(), e);
    (void)t.update(Detections{det(101, 100, 40, 40, score)}, tracking::identity_warp(), n);
    const auto v = t.tracks().front().embedding;
    return std::atan2(static_cast<double>(v[1]), static_cast<double>(v[0]));  // angle from e towards n
  };
  const auto expect = [](double score) {
    const double alpha = 0.95 + 0.05 * (1 - (score - 0.6) / 0.4);
    return std::atan2(1 - alpha, alpha);
  };
  CHECK(after(1.0) == doctest::Approx(expect(1.0)).epsilon(1e-5));    // alpha 0.95
  CHECK(after(0.8) == doctest::Approx(expect(0.8)).epsilon(1e-5));    // alpha 0.975
  CHECK(after(0.61) == doctest::Approx(expect(0.61)).epsilon(1e-4));  // ~1: barely moves
  tracking::DeepOcSort<> t;
  CHECK_THROWS_WITH_AS(
      (void)t.update(Detections{det(1, 1, 2, 2)}, tracking::identity_warp(), tracking::Embeddings{2, {1, 0, 0, 1}}),
      doctest::Contains("one embedding per detection"), Error);
}

TEST_CASE("deepocsort: appearance decides between equally good motion matches") {
  // Two standing objects 20 px apart (tracks 1 and 2, embeddings e1 and e2); then two identical
  // detections half-way between them: every pair has the same IoU and no momentum. With the
  // embeddings each track takes the detection that looks like it, whatever the detection order;
  // without them the assignment follows the order alone.
  const auto id_of_e1 = [](bool with_embeddings, bool e1_first) {
    tracking::DeepOcSort<> t;
    const tracking::Embeddings e12{2, {1.0f, 0.0f, 0.0f, 1.0f}}, e21{2, {0.0f, 1.0f, 1.0f, 0.0f}};
    for (int k = 0; k < 6; ++k)
      (void)t.update(Detections{det(300, 300, 80, 60), det(320, 300, 80, 60)}, tracking::identity_warp(), e12);
    const Detections same{det(310, 300, 80, 60), det(310, 300, 80, 60)};
    const auto rows = with_embeddings ? t.update(same, tracking::identity_warp(), e1_first ? e12 : e21)
                                      : t.update(same, tracking::identity_warp());
    return id_of(rows, e1_first ? 0 : 1);
  };
  CHECK(id_of_e1(true, true) == 1);
  CHECK(id_of_e1(true, false) == 1);
  CHECK(id_of_e1(false, true) != id_of_e1(false, false));
}

TEST_CASE("deepocsort: camera-motion compensation of the SORT state by hand") {
  // Deep OC-SORT's CMC of (cx, cy, s, r, vcx, vcy, vs) by the warp [R | t]: x <- J x + (t, 0...),
  // P <- J P J^T, J = diag(R, |det R|, 1, R, |det R|) - the centre maps as a point, its velocity
  // as a vector, the area s and its velocity scale by |det R|, the aspect r is kept.
  // R = [1.2 -0.5; 0.5 1.2] (|det R| = 1.69), t = (7, -4), written out:
  using KF = tracking::detail::SortKalman;
  KF::State x;
  x << 100, 50, 800, 2, 3, -1, 10;
  KF::Covariance P = KF::State(1, 2, 3, 4, 5, 6, 7).asDiagonal();
  tracking::Affine2 w;
  w << 1.2, -0.5, 7, 0.5, 1.2, -4;
  KF::apply_warp(x, P, w);
  const std::array<double, 7> want_x{1.2 * 100 - 0.5 * 50 + 7, 0.5 * 100 + 1.2 * 50 - 4, 1.69 * 800, 2,
                                     1.2 * 3 - 0.5 * -1,       0.5 * 3 + 1.2 * -1,       1.69 * 10};
  for (int i = 0; i < 7; ++i) {
    INFO("x[" << i << "]");
    CHECK(x[i] == doctest::Approx(want_x[static_cast<std::size_t>(i)]).epsilon(1e-12));
  }
  // R diag(p, q) R^T = [1.44 p + 0.25 q, 0.6 p - 0.6 q; ., 0.25 p + 1.44 q] for (p, q) = (1, 2)
  // and (5, 6); the area variances times 1.69^2; nothing couples the blocks.
  KF::Covariance want_P = KF::Covariance::Zero();
  want_P(0, 0) = 1.44 + 0.5, want_P(0, 1) = want_P(1, 0) = 0.6 - 1.2, want_P(1, 1) = 0.25 + 2.88;
  want_P(2, 2) = 1.69 * 1.69 * 3, want_P(3, 3) = 4;
  want_P(4, 4) = 7.2 + 1.5, want_P(4, 5) = want_P(5, 4) = 3 - 3.6, want_P(5, 5) = 1.25 + 8.64;
  want_P(6, 6) = 1.69 * 1.69 * 7;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) {
      INFO("P(" << i << ", " << j << ")");
      CHECK(P(i, j) == doctest::Approx(want_P(i, j)).epsilon(1e-12));
    }
  // Through the tracker: a still track (observed twice), then a frame without detections under a zoom by 1.5 and
  // a shift (10, -5): state and last observation move to the same box, (160, 70), 60 x 30.
  tracking::DeepOcSort<> t;
  for (int k = 0; k < 2; ++k) (void)t.update(Detections{det(100, 50, 40, 20)}, tracking::identity_warp());
  tracking::Affine2 zoom;
  zoom << 1.5, 0, 10, 0, 1.5, -5;
  (void)t.update(Detections{}, zoom);
  const auto v = t.tracks().front();
  CHECK(v.state[0] == doctest::Approx(160).epsilon(1e-12));
  CHECK(v.state[1] == doctest::Approx(70).epsilon(1e-12));
  CHECK(v.state[2] == doctest::Approx(800 * 2.25).epsilon(1e-12));
  CHECK(v.state[3] == doctest::Approx(2).epsilon(1e-6));
  CHECK(v.last_observation.cx == doctest::Approx(160).epsilon(1e-12));
  CHECK(v.last_observation.cy == doctest::Approx(70).epsilon(1e-12));
  CHECK(v.last_observation.w == doctest::Approx(60).epsilon(1e-12));
  CHECK(v.last_observation.h == doctest::Approx(30).epsilon(1e-12));
}

TEST_CASE("ocsort: the IoU gate of the first association on either side of iou_threshold") {
  // A still track (100 x 100) and a detection dx px to the side: IoU = (100 - dx) / (100 + dx);
  // 53 px gives 47 / 153 = 0.307 >= 0.3 (matched: ID 1), 54 px 46 / 154 = 0.299 (a new track).
  const auto id_at = [](double dx) {
    OcSort t;
    (void)t.update(Detections{det(300, 300, 100, 100)});
    return id_of(t.update(Detections{det(300 + dx, 300, 100, 100)}), 0);
  };
  CHECK(47.0 / 153 >= 0.3);
  CHECK(46.0 / 154 < 0.3);
  CHECK(id_at(53) == 1);
  CHECK(id_at(54) == 2);
  // Moving at 20 px/frame the gate is against the prediction, not the last observation (which
  // the recovery stage would use): detections 52 and 56 px ahead of the predicted centre have
  // IoU 0.316 and 0.282 with the prediction and < 0.3 with the last observation.
  const auto moving = [](double ahead, double& iou_pred, double& iou_last) {
    OcSort t;
    for (int k = 0; k < 8; ++k) (void)t.update(Detections{det(300 + 20.0 * k, 300, 100, 100)});
    const auto s = t.tracks().front().state;  // predicted: centre + velocity, area + its velocity
    const double cx = s[0] + s[4], area = s[2] + s[6], w = std::sqrt(area * s[3]), h = area / w;
    const Box pred{cx, s[1] + s[5], w, h}, d{cx + ahead, 300, 100, 100};
    iou_pred = iou(pred, d), iou_last = iou(Box{440, 300, 100, 100}, d);
    return id_of(t.update(Detections{Detection{d, 0, 0.9}}), 0) == 1;  // else a new track (not reported yet)
  };
  double ip = 0, il = 0;
  CHECK(moving(52, ip, il));
  CHECK(ip >= 0.3);
  CHECK(il < 0.3);
  CHECK_FALSE(moving(56, ip, il));
  CHECK(ip < 0.3);
  CHECK(il < 0.3);
}

TEST_CASE("ocsort: BYTE runs before the recovery stage and a track it matched is not recovered") {
  // A track moving right at 20 px/frame (last observation at 440, predicted near 460), BYTE on.
  // Frame 9: H (score 0.9) at 400 - IoU with the prediction < 0.3, with the last observation
  // 60 / 140 = 0.43 - and L (score 0.3) at 460 on the prediction. First association: no pair
  // reaches 0.3. BYTE (second): the track takes L. Recovery (third, last observations vs the
  // tracks still unmatched): the track is no longer there, so H starts a new track (ID 2).
  tracking::OcSortOptions o;
  o.use_byte = true;
  OcSort t(o);
  for (int k = 0; k < 8; ++k) (void)t.update(Detections{det(300 + 20.0 * k, 300, 100, 100)});
  const auto s = t.tracks().front().state;
  const Box pred{s[0] + s[4], s[1] + s[5], 100, 100}, h{400, 300, 100, 100};
  REQUIRE(iou(pred, h) < 0.3);
  REQUIRE(iou(Box{440, 300, 100, 100}, h) == doctest::Approx(60.0 / 140));
  const auto rows = t.update(Detections{det(400, 300, 100, 100, 0.9), det(460, 300, 100, 100, 0.3)});
  CHECK(id_of(rows, 1) == 1);
  CHECK(id_of(rows, 0) == 0);  // a new track, not reported before min_hits
  CHECK(t.next_id() == 3);
}

TEST_CASE("deepocsort: adaptive appearance weighting - the weight alpha + (z_trk + z_det) / 2 decides") {
  // Tracks T1 (x 300, embedding t1) and T2 (x 330, t2), still, 100 x 100; then D1 at 330 with
  // d1 = t1 and D2 at 300 with d2. Cosine similarities S11 = 1, S12 = 0, S21 = S22 = 0.6; IoU
  // T1-D2 = T2-D1 = 1, T1-D1 = T2-D2 = 70 / 130. Gain of a pair: IoU + w S (no momentum: still
  // tracks), w = 0.75 + (z_trk + z_det) / 2 with z = min(top-1 minus top-2 similarity, eps) of
  // the row / column (eps = 0: w = 0.75). Written out below; T1 takes D1 (appearance) when the
  // straight assignment's gain is the larger, D2 (position) otherwise.
  const double S[2][2] = {{1, 0}, {0.6, 0.6}}, I[2][2] = {{70.0 / 130, 1}, {1, 70.0 / 130}};
  const auto straight_wins = [&](double eps) {
    const double zt[2] = {std::min(std::abs(S[0][0] - S[0][1]), eps), std::min(std::abs(S[1][0] - S[1][1]), eps)};
    const double zd[2] = {std::min(std::abs(S[0][0] - S[1][0]), eps), std::min(std::abs(S[0][1] - S[1][1]), eps)};
    const auto g = [&](int i, int j) { return I[i][j] + (0.75 + (zt[i] + zd[j]) / 2) * S[i][j]; };
    return g(0, 0) + g(1, 1) > g(0, 1) + g(1, 0);
  };
  // By hand: eps 0: 1.077 + 0.75 + 0.45 = 2.277 < 2 + 0.45; eps 0.15: 2.472 < 2.495;
  // eps 0.2: 2.537 > 2.51; eps 0.5: 1.077 + 1.2 + 0.6 = 2.877 > 2 + 0.57.
  CHECK_FALSE(straight_wins(0));
  CHECK_FALSE(straight_wins(0.15));
  CHECK(straight_wins(0.2));
  CHECK(straight_wins(0.5));
  const auto t1_takes_d1 = [](double eps) {
    tracking::OcSortOptions o;
    o.aw_epsilon = eps;
    tracking::DeepOcSort<> t(o);
    const float b = static_cast<float>(std::sqrt(0.4375));
    const tracking::Embeddings e{3, {1, 0, 0, 0.6f, 0.8f, 0}}, ed{3, {1, 0, 0, 0, 0.75f, b}};
    for (int k = 0; k < 6; ++k)
      (void)t.update(Detections{det(300, 300, 100, 100), det(330, 300, 100, 100)}, tracking::identity_warp(), e);
    const auto rows =
        t.update(Detections{det(330, 300, 100, 100), det(300, 300, 100, 100)}, tracking::identity_warp(), ed);
    REQUIRE(rows.size() == 2);
    return id_of(rows, 0) == 1;
  };
  CHECK_FALSE(t1_takes_d1(0));
  CHECK_FALSE(t1_takes_d1(0.15));
  CHECK(t1_takes_d1(0.2));
  CHECK(t1_takes_d1(0.5));
}
