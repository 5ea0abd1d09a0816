// SPDX-License-Identifier: MIT
// Coasting (the pipeline's detect-every-N mode) of every tracker: frames without detections
// carry the tracks on their predictions (BoT-SORT's lost buffer: tracker_test.cpp).
#include <doctest/doctest.h>

#include <set>
#include <vector>

#include "geotrack/tracking.hpp"
#include "tracker_rows.hpp"

using namespace geotrack;

using test::det;
using test::ids;

namespace {
template <class T>
std::size_t track_count(const T& t) {
  if constexpr (requires { t.num_tracks(); })
    return t.num_tracks();
  else if constexpr (requires { t.num_tracked(); })
    return t.num_tracked() + t.num_lost();
  else
    return t.tracks().size();
}
/// Options with a lost-track window of `frames` frames.
template <class T>
typename T::Options window_options(int frames) {
  typename T::Options o;
  if constexpr (requires { o.max_age; })
    o.max_age = frames;
  else
    o.track_buffer = frames;
  return o;
}
}  // namespace

TEST_CASE_TEMPLATE("coast: the tracks are carried through frames without detections", T, tracking::BotSort<>,
                   tracking::ByteTrack, tracking::OcSort, tracking::FastTracker<>, tracking::TrackTrack<>) {
  // Two vehicles at constant velocity, detected on every third frame only.
  const auto truth = [](int frame, int v) {
    return det(100.0 + 3.0 * frame + 300.0 * v, 200.0 + 1.0 * frame, 40, 20, 0.9, static_cast<ClassId>(v));
  };
  T every, sparse;
  for (int frame = 0; frame < 40; ++frame) {
    const std::vector<Detection> d = {truth(frame, 0), truth(frame, 1)};
    const auto full = every.update(d);
    const std::vector<tracking::TrackOutput> full_rows(full.begin(), full.end());
    CAPTURE(frame);
    if (frame % 3 == 0) {
      const auto rows = sparse.update(d);
      if (frame >= 9) CHECK(ids(rows) == ids(full_rows));  // once both are confirmed
      for (const auto& r : rows) CHECK(r.det_index != tracking::kNoDetection);
    } else {
      const std::size_t tracks = track_count(sparse);
      std::size_t lost = 0;
      if constexpr (requires { sparse.num_lost(); }) lost = sparse.num_lost();
      const auto rows = sparse.coast();
      CHECK(track_count(sparse) == tracks);                                             // nothing created or removed
      if constexpr (requires { sparse.num_lost(); }) CHECK(sparse.num_lost() == lost);  // nor lost
      if (frame < 9) continue;
      REQUIRE(rows.size() == 2);
      CHECK(ids(rows) == std::set<TrackId>{1, 2});
      for (const auto& r : rows) {
        CHECK(r.det_index == tracking::kNoDetection);
        CHECK(r.score == doctest::Approx(0.9));
        const Detection t = truth(frame, static_cast<int>(r.id) - 1);
        // Once the velocity has settled the prediction follows the truth closely.
        if (frame > 15) CHECK(std::abs(r.box.cx - t.box.cx) < 1.0);
        if (frame > 15) CHECK(std::abs(r.box.cy - t.box.cy) < 1.0);
        if (frame > 15) CHECK(std::abs(r.box.w - t.box.w) < 1.0);
      }
    }
    CHECK(sparse.frames_processed() == frame + 1);
  }
  CHECK(track_count(sparse) == 2);
}

TEST_CASE_TEMPLATE("coast: coasted frames count towards the lost-track window", T, tracking::OcSort,
                   tracking::FastTracker<>, tracking::TrackTrack<>) {
  T coasting(window_options<T>(6)), control(window_options<T>(6));
  const std::vector<Detection> none = {det(900, 900, 40, 20, 0.05)};  // far away, below every threshold
  for (T* t : {&coasting, &control}) {
    for (int frame = 0; frame < 6; ++frame)
      (void)t->update(std::vector<Detection>{det(100 + 5.0 * frame, 100, 40, 20, 0.9)});
    (void)t->update(none);  // the vehicle leaves: unmatched
    REQUIRE(track_count(*t) == 1);
  }
  for (int frame = 0; frame < 6; ++frame) {
    const auto rows = coasting.coast();
    CHECK(rows.empty());  // an unmatched track is not reported while coasting
  }
  CHECK(track_count(coasting) == 1);  // removal happens on detected frames
  for (T* t : {&coasting, &control}) (void)t->update(none);
  CHECK(track_count(coasting) == 0);  // 8 frames since its last match > 6
  CHECK(track_count(control) == 1);   // 2 frames
}

TEST_CASE("coast: OC-SORT's filter treats a coasted frame as a missed one (re-update over the gap)") {
  // A vehicle that turns while it is not observed: the observation-centric re-update replays a
  // virtual trajectory over the gap, the same whether the frames were missed or coasted.
  const auto at = [](int frame) {
    const double x = 100.0 + 3.0 * std::min(frame, 10), y = 200.0 + 3.0 * std::max(0, frame - 10);
    return std::vector<Detection>{det(x, y, 60, 40, 0.9)};
  };
  const std::vector<Detection> none = {det(900, 900, 40, 20, 0.05)};
  tracking::OcSort missed, coasted;
  for (int frame = 0; frame < 10; ++frame) (void)missed.update(at(frame)), (void)coasted.update(at(frame));
  for (int frame = 10; frame < 13; ++frame) (void)missed.update(none), (void)coasted.coast();
  const auto missed_rows = missed.update(at(13));
  const auto coasted_rows = coasted.update(at(13));
  const auto a = missed.tracks(), b = coasted.tracks();
  REQUIRE(a.size() == 1);
  REQUIRE(b.size() == 1);
  CHECK(a[0].state == b[0].state);  // bit for bit
  CHECK(a[0].velocity == b[0].velocity);
  // A missed frame breaks the hit streak (no row until min_hits matches again); a coasted one does not.
  CHECK(missed_rows.empty());
  REQUIRE(coasted_rows.size() == 1);
  CHECK(coasted_rows[0].det_index == 0);
}
