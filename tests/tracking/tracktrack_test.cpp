// SPDX-License-Identifier: MIT
/// @file TrackTrack on constructed scenes: the defaults (geo-trax 1.1's tracktrack block), the
/// height-modulated IoU, the multi-cue cost with its penalties, low-score and NMS-suppressed
/// detections continuing tracks but never starting them, iterative mutual-best assignment,
/// track-aware initialisation and confirmation after min_track_len matches.
#include <cmath>

#include "geotrack/tracking/tracktrack.hpp"
#include "test_support.hpp"

using namespace geotrack;
using TT = tracking::TrackTrack<>;

namespace {
Detection det(double cx, double cy, double w, double h, double score = 0.9) { return {Box{cx, cy, w, h}, 0, score}; }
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
