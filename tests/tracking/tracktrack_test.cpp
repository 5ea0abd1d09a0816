// SPDX-License-Identifier: MIT
/// @file TrackTrack on constructed scenes: the defaults (geo-trax 1.1's tracktrack block), the
/// height-modulated IoU, the multi-cue cost with its penalties, low-score and NMS-suppressed
/// detections continuing tracks but never starting them, iterative mutual-best assignment,
/// track-aware initialisation, confirmation after min_track_len matches, and hand-computed cases:
/// the XYWH Kalman state over two frames, the cost gate on either side of match_thresh, the
/// tightening gate of the rounds (independent of the track order), track-aware initialisation on
/// either side of tai_thr and by score, and penalty q deciding against a suppressed detection.
#include <cmath>

#include "geotrack/tracking/tracktrack.hpp"
#include "test_support.hpp"
#include "tracker_rows.hpp"

using namespace geotrack;
using TT = tracking::TrackTrack<>;

using test::det;

namespace {
TrackId id_of(std::span<const tracking::TrackOutput> rows, std::size_t index) {
  for (const auto& r : rows)
    if (r.det_index == index) return r.id;
  return 0;
}
}  // namespace

TEST_CASE("tracktrack: defaults are geo-trax 1.1's tracktrack block") {
  const tracking::TrackTrackOptions o;
  CHECK(o.track_high_thresh == 0.6);
  CHECK(o.track_low_thresh == 0.25);
  CHECK(o.new_track_thresh == 0.7);
  CHECK(o.match_thresh == 0.7);
  CHECK(o.lost_match_thr == 0.0);
  CHECK(o.iou_weight == 0.5);
  CHECK(o.reid_weight == 0.5);
  CHECK(o.conf_weight == 0.1);
  CHECK(o.angle_weight == 0.05);
  CHECK(o.penalty_p == 0.2);
  CHECK(o.penalty_q == 0.4);
  CHECK(o.reduce_step == 0.05);
  CHECK(o.tai_thr == 0.55);
  CHECK(o.min_track_len == 3);
  CHECK_THROWS_WITH_AS(TT({.reduce_step = 0}), doctest::Contains("reduce_step"), Error);
}

TEST_CASE("tracktrack: height-modulated IoU and the cost's penalties") {
  // Same box: HMIoU 1. Shifted sideways: HMIoU = IoU (the vertical extents agree); shifted
  // down: IoU times the vertical overlap ratio.
  const Box a{100, 100, 40, 40};
  CHECK(tracking::detail::hm_iou(a, a) == doctest::Approx(1.0));
  const Box side{110, 100, 40, 40}, down{100, 110, 40, 40};
  CHECK(tracking::detail::hm_iou(a, side) == doctest::Approx(iou(a, side)));
  CHECK(tracking::detail::hm_iou(a, down) == doctest::Approx(iou(a, down) * 30.0 / 50.0));
  CHECK(tracking::detail::hm_iou(a, Box{300, 300, 10, 10}) == 0.0);
  // Cost = 0.5 (1 - HMIoU) + 0.5 (1 - HMIoU) [no ReID] + 0.1 |conf - score| + angle + penalty.
  TT t;
  const double c_high = t.pair_cost(a, side, 0.9, TT::Kind::high);
  CHECK(c_high == doctest::Approx(1.0 - tracking::detail::hm_iou(a, side)));
  CHECK(t.pair_cost(a, side, 0.9, TT::Kind::low) == doctest::Approx(c_high + 0.2));
  CHECK(t.pair_cost(a, side, 0.9, TT::Kind::suppressed) == doctest::Approx(c_high + 0.4));
}

TEST_CASE("tracktrack: low-score detections continue tracks but never start them") {
  TT t;
  for (int k = 0; k < 5; ++k) (void)t.update(Detections{det(200 + 2.0 * k, 200, 40, 80)});
  // Low score (0.4 in [0.25, 0.6)): the track continues; a lone low-score box starts nothing.
  for (int k = 5; k < 9; ++k) {
    const auto rows = t.update(Detections{det(200 + 2.0 * k, 200, 40, 80, 0.4), det(600, 600, 40, 80, 0.4)});
    CHECK(id_of(rows, 0) == 1);
    CHECK(id_of(rows, 1) == 0);
  }
  CHECK(t.num_tracks() == 1);
}

TEST_CASE("tracktrack: track-aware initialisation suppresses new tracks on tracks and on each other") {
  TT t;
  (void)t.update(Detections{det(300, 300, 100, 100)});
  // Frame 2: the track's detection, a duplicate overlapping the track (IoU 0.67 > 0.55), and two
  // overlapping new objects (IoU 0.67): one track for the pair, none for the duplicate.
  (void)t.update(Detections{det(300, 300, 100, 100), det(320, 300, 100, 100, 0.8), det(800, 300, 100, 100, 0.9),
                            det(820, 300, 100, 100, 0.85)});
  CHECK(t.num_tracks() == 2);
  // A new object clear of everything (IoU 0.33 with its neighbour) does start a track.
  (void)t.update(Detections{det(300, 300, 100, 100), det(800, 300, 100, 100, 0.9), det(850, 300, 100, 100, 0.85)});
  CHECK(t.num_tracks() == 3);
}

TEST_CASE("tracktrack: a new track is reported from its min_track_len-th match") {
  TT t;
  (void)t.update(Detections{det(100, 100, 40, 80)});  // frame 1: confirmed at once
  std::vector<std::size_t> sizes;
  for (int k = 1; k < 6; ++k)
    sizes.push_back(t.update(Detections{det(100, 100, 40, 80), det(500, 100, 40, 80)}).size());
  // The second object starts in frame 2 (match 1), is matched in frames 3 (2) and 4 (3).
  CHECK(sizes == std::vector<std::size_t>{1, 1, 2, 2, 2});
}

TEST_CASE("tracktrack: mutual-best rounds match what each track and detection prefer") {
  // Tracks at x = 100 and 150 (boxes 80 wide), detections at 125 and 175. Track 1 prefers 125
  // (IoU 0.52 vs 0.03); track 2 is as close to 125 as to 175 (a tie): round 1 matches the
  // mutually best pair (1, 125), the next round, under a tighter gate, (2, 175).
  TT t;
  for (int k = 0; k < 4; ++k) (void)t.update(Detections{det(100, 100, 80, 80), det(150, 100, 80, 80)});
  const auto rows = t.update(Detections{det(125, 100, 80, 80), det(175, 100, 80, 80)});
  CHECK(id_of(rows, 0) == 1);
  CHECK(id_of(rows, 1) == 2);
  // A track that lost its own detection is lost (not matched to a neighbour's at a high cost).
  const auto rows2 = t.update(Detections{det(125, 100, 80, 80)});
  CHECK(rows2.size() == 1);
  CHECK(id_of(rows2, 0) == 1);
}

namespace {
/// One axis of a constant-velocity filter written out by hand (position p, velocity v and their
/// 2 x 2 covariance): the XYWH filter's state is four such independent axes (cx, cy, w, h) as long
/// as the covariance starts diagonal, its noise std-devs scale with the track's w (cx, w) or h (cy, h).
struct Axis {
  double p, v, pp, pv, vv;
  static Axis initiate(double z, double scale) {
    return {z, 0, (2 * 0.05 * scale) * (2 * 0.05 * scale), 0, (10 * scale / 160) * (10 * scale / 160)};
  }
  void predict(double scale) {  // F = [1 1; 0 1], Q = diag((0.05 s)^2, (s / 160)^2)
    p += v;
    pp += 2 * pv + vv + (0.05 * scale) * (0.05 * scale);
    pv += vv;
    vv += (scale / 160) * (scale / 160);
  }
  void update(double z, double scale) {  // R = (0.05 s)^2, K = P H^T / S, P - K S K^T
    const double S = pp + (0.05 * scale) * (0.05 * scale), kp = pp / S, kv = pv / S, inn = z - p;
    p += kp * inn, v += kv * inn;
    const double pp2 = pp - pp * pp / S, pv2 = pv - pp * pv / S, vv2 = vv - pv * pv / S;
    pp = pp2, pv = pv2, vv = vv2;
  }
};
Box box_of(std::span<const tracking::TrackOutput> rows, TrackId id) {
  for (const auto& r : rows)
    if (r.id == id) return r.box;
  return {};
}
}  // namespace

TEST_CASE("tracktrack: the XYWH Kalman state through two matched frames by hand") {
  // State (cx, cy, w, h, vcx, vcy, vw, vh); P0 = diag((0.1 w)^2, (0.1 h)^2, (0.1 w)^2, (0.1 h)^2,
  // (w / 16)^2, (h / 16)^2, (w / 16)^2, (h / 16)^2). Frame 2, by hand: cx and w have
  // P = [16 + 6.25 + 4, 6.25; 6.25, 6.3125] after the prediction and S = 26.25 + 4, cy and h
  // P = [64 + 25 + 16, 25; 25, 25.25] and S = 105 + 16; so cx = 100 + 10 x 26.25 / 30.25.
  TT t;
  (void)t.update(Detections{det(100, 100, 40, 80)});
  const auto r2 = t.update(Detections{det(110, 96, 44, 80)});
  REQUIRE(r2.size() == 1);
  const Box b2 = box_of(r2, 1);
  CHECK(b2.cx == doctest::Approx(100 + 10 * 26.25 / 30.25).epsilon(1e-12));
  CHECK(b2.cy == doctest::Approx(100 - 4 * 105.0 / 121).epsilon(1e-12));
  CHECK(b2.w == doctest::Approx(40 + 4 * 26.25 / 30.25).epsilon(1e-12));
  CHECK(b2.h == doctest::Approx(80).epsilon(1e-12));
  // Frame 3: the velocities of frame 2 (vcx = 10 x 6.25 / 30.25, ...) carry the prediction; the
  // noise now scales with the updated w. The four axes, filtered by hand:
  Axis cx = Axis::initiate(100, 40), cy = Axis::initiate(100, 80), w = Axis::initiate(40, 40),
       h = Axis::initiate(80, 80);
  const auto frame = [&](double zcx, double zcy, double zw, double zh) {
    const double sw = w.p, sh = h.p;  // the prediction's noise: the state before it
    cx.predict(sw), w.predict(sw), cy.predict(sh), h.predict(sh);
    const double uw = w.p, uh = h.p;  // the update's noise: the predicted state
    cx.update(zcx, uw), w.update(zw, uw), cy.update(zcy, uh), h.update(zh, uh);
  };
  frame(110, 96, 44, 80);
  CHECK(cx.p == doctest::Approx(b2.cx).epsilon(1e-12));
  CHECK(cx.v == doctest::Approx(10 * 6.25 / 30.25).epsilon(1e-12));
  frame(121, 97, 44, 82);
  const auto r3 = t.update(Detections{det(121, 97, 44, 82)});
  const Box b3 = box_of(r3, 1);
  CHECK(b3.cx == doctest::Approx(cx.p).epsilon(1e-12));
  CHECK(b3.cy == doctest::Approx(cy.p).epsilon(1e-12));
  CHECK(b3.w == doctest::Approx(w.p).epsilon(1e-12));
  CHECK(b3.h == doctest::Approx(h.p).epsilon(1e-12));
}

TEST_CASE("tracktrack: the cost gate - a pair just under match_thresh is matched and one just over is not") {
  // A track of frame 1 (score 0.9, not moving, one observation: no angle term) and a detection
  // dx px to the side in frame 2, same height: HMIoU = IoU = (100 - dx) / (100 + dx); the cost is
  // 0.5 (1 - IoU) + 0.5 (1 - IoU) + 0.1 |(2 x 0.9 - 0.9) - score| (+ 0.2 for a low score),
  // matched when < match_thresh = 0.7. Unmatched, the detection starts a tentative track (not
  // reported) and the old one is lost.
  const auto matched = [](double dx, double score) {
    TT t;
    (void)t.update(Detections{det(300, 300, 100, 100, 0.9)});
    const auto rows = t.update(Detections{det(300 + dx, 300, 100, 100, score)});
    return id_of(rows, 0) == 1;
  };
  const auto cost = [](double dx, double score, bool low) {
    return 1 - (100 - dx) / (100 + dx) + 0.1 * std::abs(0.9 - score) + (low ? 0.2 : 0.0);
  };
  // High score 0.8: cost 1 - 48 / 152 + 0.01 = 0.6942 at 52 px, 1 - 47 / 153 + 0.01 = 0.7028 at 53.
  CHECK(cost(52, 0.8, false) == doctest::Approx(0.694211).epsilon(1e-5));
  CHECK(cost(53, 0.8, false) == doctest::Approx(0.702810).epsilon(1e-5));
  CHECK(matched(52, 0.8));
  CHECK_FALSE(matched(53, 0.8));
  // Low score 0.5 (in [0.25, 0.6)): + penalty p; 1 - 71 / 129 + 0.04 + 0.2 = 0.6896 at 29 px,
  // 1 - 70 / 130 + 0.24 = 0.7015 at 30.
  CHECK(cost(29, 0.5, true) == doctest::Approx(0.689612).epsilon(1e-5));
  CHECK(cost(30, 0.5, true) == doctest::Approx(0.701538).epsilon(1e-5));
  CHECK(matched(29, 0.5));
  CHECK_FALSE(matched(30, 0.5));
}
TEST_CASE("tracktrack: the gate tightens per round and the rounds do not depend on the track order") {
  // Tracks A at x = 300 and B at 360 (100 x 100, score 0.9, still); detections D1 at 320 and D2
  // at 410. Costs 1 - IoU (equal scores, one observation each): A-D1 1 - 80 / 120 = 0.333,
  // B-D1 1 - 60 / 140 = 0.571, B-D2 1 - 50 / 150 = 0.667, A-D2 no overlap. Round 1 (gate 0.7):
  // A's best is D1 and D1's best is A: matched; B's best is D1 (taken by A): not mutual. Round 2
  // (gate 0.65): B-D2 is mutual but 0.667 >= 0.65: not matched, and the rounds end. A one-shot
  // assignment at 0.7 would match B-D2; so would a gate that does not tighten.
  const auto outcome = [](bool a_first) {
    TT t;
    const Detection a = det(300, 300, 100, 100), b = det(360, 300, 100, 100);
    (void)t.update(a_first ? Detections{a, b} : Detections{b, a});
    const TrackId id_a = a_first ? 1 : 2;
    const auto rows = t.update(Detections{det(320, 300, 100, 100), det(410, 300, 100, 100)});
    return std::pair{id_of(rows, 0) == id_a, id_of(rows, 1)};
  };
  CHECK(outcome(true).first);
  CHECK(outcome(true).second == 0);  // D2: a tentative new track, B lost
  CHECK(outcome(false).first);
  CHECK(outcome(false).second == 0);
}

TEST_CASE("tracktrack: track-aware initialisation on either side of tai_thr and by score") {
  // A new detection dx px beside a matched track (100 x 100, its box = its detection): IoU =
  // (100 - dx) / (100 + dx); 29 px gives 71 / 129 = 0.5504 > tai_thr 0.55 (no new track), 30 px
  // 70 / 130 = 0.5385 (a new track).
  const auto tracks_after = [](double dx) {
    TT t;
    (void)t.update(Detections{det(300, 300, 100, 100)});
    (void)t.update(Detections{det(300, 300, 100, 100), det(300 + dx, 300, 100, 100, 0.8)});
    return t.num_tracks();
  };
  CHECK(71.0 / 129 > 0.55);
  CHECK(70.0 / 130 < 0.55);
  CHECK(tracks_after(29) == 1);
  CHECK(tracks_after(30) == 2);
  // Two new detections 29 px apart in frame 1: the higher score (0.9) starts its track whatever
  // the input order, the other (0.8) overlaps it above tai_thr and starts none.
  for (const bool high_first : {true, false}) {
    TT t;
    const Detection hi = det(300, 300, 100, 100, 0.9), lo = det(329, 300, 100, 100, 0.8);
    const auto rows = t.update(high_first ? Detections{hi, lo} : Detections{lo, hi});
    CHECK(rows.size() == 1);
    CHECK(id_of(rows, high_first ? 0 : 1) == 1);
  }
}

TEST_CASE("tracktrack: a low detection under a higher-scored one carries penalty q - not p - and loses") {
  // A still track (score 0.9) and in frame 2 H (score 0.9) 25 px to the side - IoU 75 / 125 =
  // 0.6, cost 1 - 0.6 = 0.4 - and L (score 0.4) on the track. H and L overlap by 0.6 > nms_iou
  // 0.55, so L (the lower score) counts as suppressed: cost 1 - 1 + 0.1 x 0.5 + 0.4 = 0.45 > 0.4
  // and the track takes H. As a mere low detection (penalty p) L would cost 0.25 and win.
  const double cost_h = 1 - 75.0 / 125, cost_l_q = 0.1 * (0.9 - 0.4) + 0.4, cost_l_p = 0.1 * (0.9 - 0.4) + 0.2;
  CHECK(cost_l_p < cost_h);
  CHECK(cost_h < cost_l_q);
  TT t;
  (void)t.update(Detections{det(300, 300, 100, 100)});
  const auto rows = t.update(Detections{det(325, 300, 100, 100, 0.9), det(300, 300, 100, 100, 0.4)});
  CHECK(id_of(rows, 0) == 1);
  CHECK(id_of(rows, 1) == 0);
}
