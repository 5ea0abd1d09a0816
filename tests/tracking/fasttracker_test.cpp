// SPDX-License-Identifier: MIT
/// @file FastTracker on constructed scenes: the defaults (geo-trax 1.1's fasttrack block), an
/// unmatched track covered by a matched one becomes occluded (rolled back, enlarged, dampened,
/// still active) and keeps its ID when it reappears, an uncovered one becomes lost, occluded
/// tracks stay re-findable for the longer window, new tracks are suppressed on active ones, and
/// hand-computed cases: the XYAH Kalman state, the gates of both associations, high before low
/// (lost tracks take no low detection) and the exact roll-back at occlusion onset.
#include <cmath>

#include "geotrack/tracking/fasttracker.hpp"
#include "test_support.hpp"
#include "tracker_rows.hpp"

using namespace geotrack;
using FT = tracking::FastTracker<>;

using test::det;

namespace {
TrackId id_of(std::span<const tracking::TrackOutput> rows, std::size_t index) {
  for (const auto& r : rows)
    if (r.det_index == index) return r.id;
  return 0;
}
const FT::TrackView& view(const FT& t, TrackId id) {
  static FT::TrackView none{};
  static std::vector<FT::TrackView> v;
  v = t.tracks();
  for (const auto& x : v)
    if (x.id == id) return x;
  return none;
}
}  // namespace

TEST_CASE("fasttracker: defaults are geo-trax 1.1's fasttrack block") {
  const tracking::FastTrackerOptions o;
  CHECK(o.track_high_thresh == 0.25);
  CHECK(o.track_low_thresh == 0.1);
  CHECK(o.new_track_thresh == 0.25);
  CHECK(o.track_buffer == 30);
  CHECK(o.match_thresh == 0.8);
  CHECK(o.reset_velocity_offset_occ == 5);
  CHECK(o.reset_pos_offset_occ == 3);
  CHECK(o.enlarge_bbox_occ == 1.1);
  CHECK(o.dampen_motion_occ == 0.5);
  CHECK(o.active_occ_to_lost_thresh == 10);
  CHECK(o.occ_cover_thresh == 0.7);
  CHECK(o.occ_reappear_window == 40);
  CHECK(o.init_iou_suppress == 0.7);
  CHECK_THROWS_WITH_AS(FT({.enlarge_bbox_occ = 0.9}), doctest::Contains("enlarge_bbox_occ"), Error);
  CHECK_THROWS_AS(FT({.occ_cover_thresh = 0}), Error);
}

TEST_CASE("fasttracker: a track covered by a matched one is occluded - not lost - and keeps its ID") {
  // A (small, static) is passed by B (a bus, moving right): while B covers A, A's detection is
  // missing. A is declared occluded (active), its height enlarged once by 1.1, and it is
  // re-found with its ID when B has passed.
  FT t;
  TrackId a_id = 0, b_id = 0;
  for (int k = 0; k < 6; ++k) {
    const auto rows = t.update(Detections{det(500, 300, 40, 30), det(200 + 10.0 * k, 300, 160, 60)});
    a_id = id_of(rows, 0), b_id = id_of(rows, 1);
  }
  REQUIRE(a_id != 0);
  REQUIRE(b_id != 0);
  const double h_before = view(t, a_id).box.h;
  bool seen_occluded = false;
  for (int k = 6; k < 60; ++k) {
    const double bx = 200 + 10.0 * k;
    const bool covered = std::abs(bx - 500) < 50;  // B's box covers all of A (9 frames)
    Detections d{det(bx, 300, 160, 60)};
    if (!covered) d.push_back(det(500, 300, 40, 30));
    const auto rows = t.update(d);
    CHECK(id_of(rows, 0) == b_id);
    if (covered) {
      const auto& v = view(t, a_id);
      REQUIRE(v.id == a_id);
      CHECK(v.state == FT::State::occluded);
      if (!seen_occluded) CHECK(v.box.h == doctest::Approx(h_before * 1.1).epsilon(0.02));
      seen_occluded = true;
    } else if (seen_occluded) {
      CHECK(id_of(rows, 1) == a_id);  // re-found
    }
  }
  CHECK(seen_occluded);
}

TEST_CASE("fasttracker: an unmatched track nobody covers is lost and occlusion lengthens the re-find window") {
  // Lost after an occlusion: re-findable for occ_reappear_window = 40 frames (> track_buffer 30).
  const auto refound_after = [](bool occluder, int gap) {
    FT t;
    for (int k = 0; k < 6; ++k) (void)t.update(Detections{det(500, 300, 40, 30), det(500, 300, 160, 60, 0.95)});
    // Occluder present: A's detection vanishes under the matched bus -> occluded, then lost
    // after 10 frames; no occluder: the bus leaves too (A simply lost).
    for (int k = 0; k < gap; ++k) {
      Detections d;
      if (occluder && k < 12)
        d.push_back(det(500, 300, 160, 60, 0.95));
      else
        d.push_back(det(1500, 900, 40, 30));  // something far away
      (void)t.update(d);
    }
    if (occluder && gap <= 40) {  // still kept: lost, flagged as occluded
      const auto v = t.tracks();
      bool lost_after_occlusion = false;
      for (const auto& x : v) lost_after_occlusion |= x.id == 1 && x.state == FT::State::lost && x.was_occluded;
      CHECK(lost_after_occlusion);
    }
    const auto rows = t.update(Detections{det(500, 300, 40, 30)});
    return id_of(rows, 0) == 1;
  };
  CHECK(refound_after(false, 20));
  CHECK_FALSE(refound_after(false, 36));  // beyond track_buffer
  CHECK(refound_after(true, 36));         // within the occlusion window
  CHECK_FALSE(refound_after(true, 46));
}

TEST_CASE("fasttracker: occlusion onset restores the earlier velocity and dampens it") {
  // A moves right at 6 px/frame; a bus (160 x 60) comes from the right at 12 px/frame. The last
  // two detections of A before the bus covers it are corrupted (the box creeps back 8 px each).
  // At the onset the velocity is restored from 5 updates back (~6 px/frame), the position from
  // 3 updates back extrapolated to now; each further occluded frame halves the velocity.
  FT t;
  const auto bus = [](int k) { return det(330 - 12.0 * k, 300, 160, 60, 0.95); };
  for (int k = 0; k < 12; ++k) (void)t.update(Detections{det(100 + 6.0 * k, 300, 40, 30), bus(k)});
  (void)t.update(Detections{det(164, 300, 40, 30), bus(12)});
  (void)t.update(Detections{det(156, 300, 40, 30), bus(13)});
  const double v_corrupted = view(t, 1).velocity[0];
  CHECK(v_corrupted < 4.0);
  (void)t.update(Detections{bus(14)});  // A hidden under the bus
  const auto onset = view(t, 1);
  REQUIRE(onset.id == 1);
  REQUIRE(onset.state == FT::State::occluded);
  CHECK(onset.velocity[0] > 5.0);
  CHECK(onset.velocity[0] < 6.5);
  CHECK(onset.box.cx == doctest::Approx(100 + 6.0 * 14).epsilon(0.03));  // the true position, not the creeping one
  (void)t.update(Detections{bus(15)});
  const auto next = view(t, 1);
  REQUIRE(next.state == FT::State::occluded);
  CHECK(next.velocity[0] == doctest::Approx(0.5 * onset.velocity[0]).epsilon(1e-9));
}

TEST_CASE("fasttracker: new tracks are suppressed where they overlap an active track") {
  const auto starts = [](double offset) {
    FT t;
    for (int k = 0; k < 4; ++k) (void)t.update(Detections{det(300, 300, 100, 100)});
    // A second detection near the first: same object detected twice (IoU ~0.82 at 10 px), or a
    // neighbour (IoU ~0.54 at 30 px).
    for (int k = 0; k < 3; ++k)
      (void)t.update(Detections{det(300, 300, 100, 100), det(300 + offset, 300, 100, 100, 0.8)});
    return t.tracks().size();
  };
  CHECK(starts(10) == 1);
  CHECK(starts(30) == 2);
}

namespace {
/// One axis of a constant-velocity filter written out by hand (position p, velocity v and their
/// 2 x 2 covariance, std-devs given): ByteTrack's XYAH state is four such independent axes (cx,
/// cy, a = w / h, h) while the covariance is diagonal per axis pair.
struct Axis {
  double p, v, pp, pv, vv;
  static Axis initiate(double z, double sp, double sv) { return {z, 0, sp * sp, 0, sv * sv}; }
  void predict(double qp, double qv) {  // F = [1 1; 0 1], Q = diag(qp^2, qv^2)
    p += v;
    pp += 2 * pv + vv + qp * qp;
    pv += vv;
    vv += qv * qv;
  }
  void update(double z, double r) {  // S = pp + r^2, K = (pp, pv) / S, P - K S K^T
    const double S = pp + r * r, kp = pp / S, kv = pv / S, inn = z - p;
    p += kp * inn, v += kv * inn;
    const double pp2 = pp - pp * pp / S, pv2 = pv - pp * pv / S, vv2 = vv - pv * pv / S;
    pp = pp2, pv = pv2, vv = vv2;
  }
};
}  // namespace

TEST_CASE("fasttracker: the XYAH Kalman state by hand - update then prediction alone then re-found") {
  // ByteTrack's filter of (cx, cy, a = w / h, h, velocities); noise std-devs scale with h:
  // P0 = diag(0.1 h, 0.1 h, 1e-2, 0.1 h, h / 16, h / 16, 1e-5, h / 16)^2, Q = diag(h / 20, h / 20,
  // 1e-2, h / 20, h / 160, h / 160, 1e-5, h / 160)^2, R = diag(h / 20, h / 20, 0.1, h / 20)^2.
  // Frame 2, by hand (h = 80): cx has P = [64 + 25 + 16, 25; 25, 25.25], S = 105 + 16, so
  // cx = 100 + 11 x 105 / 121 and vcx = 11 x 25 / 121. Frame 3 has no detection: the track is
  // lost and its box is the prediction. Frame 4 re-finds it (first association, lost included).
  FT t;
  (void)t.update(Detections{det(100, 100, 40, 80)});
  (void)t.update(Detections{det(111, 96, 50, 80)});
  const auto v2 = view(t, 1);
  CHECK(v2.box.cx == doctest::Approx(100 + 11 * 105.0 / 121).epsilon(1e-12));
  CHECK(v2.velocity[0] == doctest::Approx(11 * 25.0 / 121).epsilon(1e-12));
  CHECK(v2.box.cy == doctest::Approx(100 - 4 * 105.0 / 121).epsilon(1e-12));
  CHECK(v2.velocity[1] == doctest::Approx(-4 * 25.0 / 121).epsilon(1e-12));
  Axis cx = Axis::initiate(100, 8, 5), cy = Axis::initiate(100, 8, 5), a = Axis::initiate(0.5, 1e-2, 1e-5),
       h = Axis::initiate(80, 8, 5);
  const auto predict = [&] {
    const double s = h.p;
    cx.predict(s / 20, s / 160), cy.predict(s / 20, s / 160), a.predict(1e-2, 1e-5), h.predict(s / 20, s / 160);
  };
  const auto update = [&](double zcx, double zcy, double za, double zh) {
    const double s = h.p;
    cx.update(zcx, s / 20), cy.update(zcy, s / 20), a.update(za, 0.1), h.update(zh, s / 20);
  };
  predict(), update(111, 96, 0.625, 80);
  CHECK(v2.box.w == doctest::Approx(a.p * h.p).epsilon(1e-12));
  (void)t.update(Detections{});
  predict();
  const auto v3 = view(t, 1);
  CHECK(v3.state == FT::State::lost);
  CHECK(v3.box.cx == doctest::Approx(v2.box.cx + v2.velocity[0]).epsilon(1e-12));
  CHECK(v3.box.cx == doctest::Approx(cx.p).epsilon(1e-12));
  CHECK(v3.box.cy == doctest::Approx(cy.p).epsilon(1e-12));
  (void)t.update(Detections{det(125, 95, 60, 96)});
  predict(), update(125, 95, 0.625, 96);
  const auto v4 = view(t, 1);
  CHECK(v4.state == FT::State::tracked);
  CHECK(v4.box.cx == doctest::Approx(cx.p).epsilon(1e-12));
  CHECK(v4.box.cy == doctest::Approx(cy.p).epsilon(1e-12));
  CHECK(v4.box.h == doctest::Approx(h.p).epsilon(1e-12));
  CHECK(v4.box.w == doctest::Approx(a.p * h.p).epsilon(1e-12));
  CHECK(v4.velocity[0] == doctest::Approx(cx.v).epsilon(1e-12));
}

TEST_CASE("fasttracker: the gates of the two associations on either side of their limits") {
  // A still track of frame 1 (100 x 100) and in frame 2 a detection dx px to the side: IoU =
  // (100 - dx) / (100 + dx). High (score 0.5 > 0.25): cost 1 - IoU x score < match_thresh 0.8,
  // i.e. IoU > 0.4: 42 px (IoU 0.408, cost 0.796) is matched, 43 px (0.399, 0.801) is not. Low
  // (score 0.2 in (0.1, 0.25]): cost 1 - IoU < second_match_thresh 0.5: 33 px (IoU 0.504) is
  // matched, 34 px (0.493) is not. Unmatched, the track is lost (nothing is output).
  const auto matched = [](double dx, double score) {
    FT t;
    (void)t.update(Detections{det(300, 300, 100, 100, 0.9)});
    const auto rows = t.update(Detections{det(300 + dx, 300, 100, 100, score)});
    return id_of(rows, 0) == 1;
  };
  const auto iou = [](double dx) { return (100 - dx) / (100 + dx); };
  CHECK(1 - iou(42) * 0.5 < 0.8);
  CHECK(1 - iou(43) * 0.5 > 0.8);
  CHECK(matched(42, 0.5));
  CHECK_FALSE(matched(43, 0.5));
  CHECK(1 - iou(33) < 0.5);
  CHECK(1 - iou(34) > 0.5);
  CHECK(matched(33, 0.2));
  CHECK_FALSE(matched(34, 0.2));
}

TEST_CASE("fasttracker: high detections are associated before low ones and lost tracks take no low one") {
  // A still track (100 x 100 at 300) and two detections: H 60 px to the side (score 0.9, IoU
  // 40 / 160 = 0.25, cost 1 - 0.25 x 0.9 = 0.775) and L on the track (score 0.24, IoU 1, cost
  // 1 - 0.24 = 0.76 fused, 0 unfused). One assignment over both would take L (0.76 < 0.775);
  // ByteTrack's order takes H in the first association (0.775 < 0.8) and L is left over.
  {
    FT t;
    for (int k = 0; k < 2; ++k) (void)t.update(Detections{det(300, 300, 100, 100)});
    CHECK(1 - 0.25 * 0.9 == doctest::Approx(0.775));
    const auto rows = t.update(Detections{det(360, 300, 100, 100, 0.9), det(300, 300, 100, 100, 0.24)});
    CHECK(id_of(rows, 0) == 1);
    CHECK(id_of(rows, 1) == 0);
  }
  // The second association is for active tracks only: a lost track (missed in frame 3, nothing
  // covers it) is not continued by a low detection on it (IoU 1), but is re-found by a high one.
  FT t;
  for (int k = 0; k < 2; ++k) (void)t.update(Detections{det(300, 300, 100, 100)});
  (void)t.update(Detections{});
  REQUIRE(view(t, 1).state == FT::State::lost);
  CHECK(t.update(Detections{det(300, 300, 100, 100, 0.2)}).empty());
  CHECK(view(t, 1).state == FT::State::lost);
  const auto rows = t.update(Detections{det(300, 300, 100, 100, 0.9)});
  CHECK(id_of(rows, 0) == 1);
}

TEST_CASE("fasttracker: occlusion onset rolls the state back exactly - position 3 updates back and velocity 5 back") {
  // A (40 x 30) moves right irregularly under a still bus (160 x 60 at 170), detected in frames
  // 1-10; in frame 11 only the bus is detected and covers A's prediction entirely: onset. By
  // the definition, with the posterior states s_1 ... s_10 of frames 1-10 (newest s_10) and one
  // frame since the last update: velocity = v(s_5) (5 updates back), centre = c(s_7) (3 updates
  // back) + (1 + 3) v(s_5), height = the predicted height (30: constant) x 1.1. The next occluded
  // frame halves the velocity, then predicts: centre + 0.5 v.
  FT t;
  const double xs[10] = {100, 106, 113, 118, 126, 131, 137, 144, 149, 156};
  std::vector<FT::TrackView> s;
  for (const double x : xs) {
    (void)t.update(Detections{det(x, 300, 40, 30), det(170, 300, 160, 60, 0.95)});
    s.push_back(view(t, 1));
    REQUIRE(s.back().state == FT::State::tracked);
  }
  (void)t.update(Detections{det(170, 300, 160, 60, 0.95)});
  const auto onset = view(t, 1);
  REQUIRE(onset.state == FT::State::occluded);
  const auto& s5 = s[4];
  const auto& s7 = s[6];
  CHECK(s5.velocity[0] != doctest::Approx(s7.velocity[0]));  // the offsets are distinguishable
  CHECK(onset.velocity[0] == doctest::Approx(s5.velocity[0]).epsilon(1e-12));
  CHECK(onset.box.cx == doctest::Approx(s7.box.cx + 4 * s5.velocity[0]).epsilon(1e-12));
  CHECK(onset.box.cy == doctest::Approx(300).epsilon(1e-12));
  CHECK(onset.box.h == doctest::Approx(30 * 1.1).epsilon(1e-9));
  CHECK(onset.box.w == doctest::Approx(40 * 1.1).epsilon(1e-6));
  (void)t.update(Detections{det(170, 300, 160, 60, 0.95)});
  const auto next = view(t, 1);
  REQUIRE(next.state == FT::State::occluded);
  CHECK(next.velocity[0] == doctest::Approx(0.5 * onset.velocity[0]).epsilon(1e-12));
  CHECK(next.box.cx == doctest::Approx(onset.box.cx + 0.5 * onset.velocity[0]).epsilon(1e-12));
  CHECK(next.occluded_for == 2);
}
