// SPDX-License-Identifier: MIT
/// @file FastTracker on constructed scenes: the defaults (geo-trax 1.1's fasttrack block), an
/// unmatched track covered by a matched one becomes occluded (rolled back, enlarged, dampened,
/// still active) and keeps its ID when it reappears, an uncovered one becomes lost, occluded
/// tracks stay re-findable for the longer window, and new tracks are suppressed on active ones.
#include <cmath>

#include "geotrack/tracking/fasttracker.hpp"
#include "test_support.hpp"

using namespace geotrack;
using FT = tracking::FastTracker<>;

namespace {
Detection det(double cx, double cy, double w, double h, double score = 0.9) { return {Box{cx, cy, w, h}, 0, score}; }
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
