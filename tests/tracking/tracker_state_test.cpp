// SPDX-License-Identifier: MIT
/// @file Tracker checkpoints (BasicTracker::save_state / load_state): a tracker saved after any
/// frame of the real tracker-golden-synth sequence and loaded into a fresh one continues with
/// exactly the rows of the uninterrupted run (every double bit-equal, IDs, lost tracks); for
/// BoT-SORT with the images' sparse optical flow too. Truncated or foreign states are refused.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>

#include "golden_support.hpp"
#include "geotrack/tracking/fasttracker.hpp"
#include "geotrack/tracking/ocsort.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracktrack.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
const std::filesystem::path kDir = "tracker-golden-synth";

bool same(const tracking::TrackOutput& a, const tracking::TrackOutput& b) {
  return a.id == b.id && a.box.cx == b.box.cx && a.box.cy == b.box.cy && a.box.w == b.box.w && a.box.h == b.box.h &&
         a.score == b.score && a.class_id == b.class_id && a.det_index == b.det_index;
}

/// Runs frames [from, to] of `frames` through `t`, appending (frame, row) to `out`. `input(k)` is
/// the GMC input of frame k, or `input(t, dets, k)` makes the whole update call.
template <class T, class InputFn>
void run(T& t, const std::map<FrameIndex, Detections>& frames, FrameIndex from, FrameIndex to, InputFn&& input,
         std::vector<test::RunRow>& out) {
  const Detections none;
  for (FrameIndex k = from; k <= to; ++k) {
    const auto it = frames.find(k);
    const Detections& d = it == frames.end() ? none : it->second;
    if constexpr (std::is_invocable_v<InputFn&, T&, const Detections&, FrameIndex>) {
      for (const auto& o : input(t, d, k)) out.push_back({k, o});
    } else {
      for (const auto& o : t.update(d, input(k))) out.push_back({k, o});
    }
  }
}

/// For every split frame: run to it, save, load into a fresh tracker, finish; compare with the
/// uninterrupted rows.
template <class T, class Make, class InputFn>
void check_resume_everywhere(Make make, const std::map<FrameIndex, Detections>& frames, FrameIndex last,
                             InputFn&& input) {
  std::vector<test::RunRow> whole;
  {
    T t = make();
    run(t, frames, 0, last, input, whole);
  }
  REQUIRE(whole.size() > 100);
  for (FrameIndex split = 0; split < last; split += 3) {
    CAPTURE(split);
    std::vector<test::RunRow> rows;
    ArchiveWriter w;
    {
      T first = make();
      run(first, frames, 0, split, input, rows);
      first.save_state(w);
    }
    T second = make();
    ArchiveReader r(w.bytes(), "state");
    second.load_state(r);
    CHECK(r.at_end());
    run(second, frames, split + 1, last, input, rows);
    REQUIRE(rows.size() == whole.size());
    std::size_t bad = 0;
    for (std::size_t i = 0; i < rows.size(); ++i)
      if (rows[i].frame != whole[i].frame || !same(rows[i].out, whole[i].out)) ++bad;
    CHECK(bad == 0);
  }
}
}  // namespace

TEST_CASE("tracker state: BoT-SORT and ByteTrack resumed after any frame continue exactly") {
  GEOTRACK_REQUIRE_DATA(kDir / "det.txt");
  const auto frames = io::detections_by_frame(io::read_mot(test::data_path(kDir / "det.txt")));
  const auto none = [](FrameIndex) { return nullptr; };
  // A short buffer, so that tracks are lost, removed and their IDs recorded within the sequence.
  const tracking::TrackerOptions o{.track_buffer = 5};
  check_resume_everywhere<tracking::BotSort<>>([&] { return tracking::BotSort<>(o); }, frames, 59, none);
  check_resume_everywhere<tracking::ByteTrack>([&] { return tracking::ByteTrack(o); }, frames, 59, none);
  // Camera motion from the reference's warps (ExternalWarps has no state of its own).
  const auto warps = io::read_warps(test::data_path(kDir / "true_warps.txt"));
  std::vector<FrameIndex> ks(60);
  for (FrameIndex k = 0; k < 60; ++k) ks[static_cast<std::size_t>(k)] = k;
  check_resume_everywhere<tracking::BotSort<tracking::ExternalWarps>>(
      [&] { return tracking::BotSort<tracking::ExternalWarps>(o, tracking::ExternalWarps(warps)); }, frames, 59,
      [&](FrameIndex k) { return &ks[static_cast<std::size_t>(k)]; });
}

TEST_CASE(
    "tracker state: OC-SORT and Deep OC-SORT and FastTracker and TrackTrack resumed after any frame continue exactly") {
  GEOTRACK_REQUIRE_DATA(kDir / "det.txt");
  const auto frames = io::detections_by_frame(io::read_mot(test::data_path(kDir / "det.txt")));
  const auto none = [](FrameIndex) { return nullptr; };
  // Short buffers, so that tracks are lost, re-found (OC-SORT's re-update over the gap, FastTracker's
  // occlusion rollback) and removed within the 60 frames.
  check_resume_everywhere<tracking::OcSort>([] { return tracking::OcSort({.max_age = 5, .min_hits = 2}); }, frames, 59,
                                            none);
  check_resume_everywhere<tracking::OcSort>([] { return tracking::OcSort({.max_age = 8, .use_byte = true}); }, frames,
                                            59, none);
  check_resume_everywhere<tracking::FastTracker<>>([] { return tracking::FastTracker<>({.track_buffer = 5}); }, frames,
                                                   59, none);
  check_resume_everywhere<tracking::TrackTrack<>>([] { return tracking::TrackTrack<>({.track_buffer = 5}); }, frames,
                                                  59, none);

  // With camera motion (the reference's warps) and appearance: one embedding per detection, a
  // function of the detection's place (so that it is stable along a vehicle's path) plus a
  // per-detection perturbation, so that the EMA of every track carries history.
  const auto warps = io::read_warps(test::data_path(kDir / "true_warps.txt"));
  std::map<FrameIndex, tracking::Embeddings> emb;
  for (const auto& [k, dets] : frames) {
    tracking::Embeddings& e = emb[k];
    e.dim = 8;
    for (std::size_t i = 0; i < dets.size(); ++i)
      for (std::size_t j = 0; j < e.dim; ++j)
        e.data.push_back(static_cast<float>(std::sin(std::floor(dets[i].box.cx / 40) * (j + 1)) +
                                            std::cos(std::floor(dets[i].box.cy / 40) * (j + 2)) +
                                            0.05 * std::sin(1.0 + k * 7 + i * 3 + j)));
  }
  const tracking::EmbeddingTable table(std::move(emb));
  const auto both = [](auto& t, const Detections& d, FrameIndex k) { return t.update(d, &k, &k); };
  using Deep = tracking::DeepOcSort<tracking::ExternalWarps, tracking::EmbeddingTable>;
  check_resume_everywhere<Deep>([&] { return Deep({.max_age = 5}, tracking::ExternalWarps(warps), table); }, frames, 59,
                                both);
  using TT = tracking::TrackTrack<tracking::ExternalWarps, tracking::EmbeddingTable>;
  check_resume_everywhere<TT>([&] { return TT({.track_buffer = 5}, tracking::ExternalWarps(warps), table); }, frames,
                              59, both);
  using FT = tracking::FastTracker<tracking::ExternalWarps>;
  check_resume_everywhere<FT>([&] { return FT({.track_buffer = 5}, tracking::ExternalWarps(warps)); }, frames, 59,
                              [](auto& t, const Detections& d, FrameIndex k) { return t.update(d, &k); });
}

TEST_CASE(
    "tracker state: OC-SORT with sparse optical flow (Deep OC-SORT's CMC) resumes with the previous frame's image") {
  GEOTRACK_REQUIRE_DATA(kDir / "img1/000060.jpg");
  const auto frames = io::detections_by_frame(io::read_mot(test::data_path(kDir / "det.txt")));
  std::vector<cv::Mat> images;
  for (int k = 1; k <= 60; k += 1) {
    char name[32];
    std::snprintf(name, sizeof name, "img1/%06d.jpg", k);
    images.push_back(cv::imread(test::data_path(kDir / name).string()));
    REQUIRE_FALSE(images.back().empty());
  }
  using T = tracking::DeepOcSort<tracking::SparseOptFlowGmc>;
  check_resume_everywhere<T>([] { return T({.max_age = 5}); }, frames, 59,
                             [&](FrameIndex k) { return &images[static_cast<std::size_t>(k)]; });
}

TEST_CASE("tracker state: BoT-SORT with sparse optical flow resumes with the previous frame's image and corners") {
  GEOTRACK_REQUIRE_DATA(kDir / "img1/000060.jpg");
  const auto frames = io::detections_by_frame(io::read_mot(test::data_path(kDir / "det.txt")));
  std::vector<cv::Mat> images;
  for (int k = 1; k <= 60; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "img1/%06d.jpg", k);
    images.push_back(cv::imread(test::data_path(kDir / name).string()));
    REQUIRE_FALSE(images.back().empty());
  }
  using T = tracking::BotSort<tracking::SparseOptFlowGmc>;
  check_resume_everywhere<T>([] { return T(tracking::TrackerOptions{.track_buffer = 5}); }, frames, 59,
                             [&](FrameIndex k) { return &images[static_cast<std::size_t>(k)]; });
}

TEST_CASE("tracker state: a truncated or foreign or differently configured state is refused and resets the tracker") {
  GEOTRACK_REQUIRE_DATA(kDir / "det.txt");
  const auto frames = io::detections_by_frame(io::read_mot(test::data_path(kDir / "det.txt")));
  tracking::BotSort<> t;
  std::vector<test::RunRow> rows;
  run(
      t, frames, 0, 20, [](FrameIndex) { return nullptr; }, rows);
  ArchiveWriter w;
  t.save_state(w);
  const std::string& bytes = w.bytes();

  // Cut anywhere: an Error naming the archive, never a crash; the tracker is left reset.
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, bytes.size() / 3, bytes.size() - 1}) {
    CAPTURE(cut);
    tracking::BotSort<> u;
    ArchiveReader r(std::string_view(bytes).substr(0, cut), "cut.state");
    CHECK_THROWS_WITH_AS(u.load_state(r), doctest::Contains("cut.state"), Error);
    CHECK(u.num_tracked() == 0);
    CHECK(u.next_id() == 1);
  }
  // Other options.
  tracking::BotSort<> other(tracking::TrackerOptions{.track_buffer = 60});
  ArchiveReader r(bytes, "other.state");
  CHECK_THROWS_WITH_AS(other.load_state(r), doctest::Contains("track_buffer"), Error);
  // A ByteTrack state is not a BoT-SORT one with sparse optical flow (its GMC section is missing).
  tracking::ByteTrack b;
  run(
      b, frames, 0, 20, [](FrameIndex) { return nullptr; }, rows);
  ArchiveWriter wb;
  b.save_state(wb);
  tracking::BotSort<tracking::SparseOptFlowGmc> s;
  ArchiveReader rb(wb.bytes(), "bytetrack.state");
  CHECK_THROWS_AS(s.load_state(rb), Error);

  // The visited-state trackers: cut anywhere, another tracker's state, other options.
  tracking::OcSort oc({.max_age = 5});
  run(
      oc, frames, 0, 20, [](FrameIndex) { return nullptr; }, rows);
  ArchiveWriter wo;
  oc.save_state(wo);
  const std::string& ob = wo.bytes();
  for (std::size_t cut : {std::size_t{0}, std::size_t{9}, ob.size() / 2, ob.size() - 1}) {
    CAPTURE(cut);
    tracking::OcSort u({.max_age = 5});
    ArchiveReader r(std::string_view(ob).substr(0, cut), "cut.state");
    CHECK_THROWS_WITH_AS(u.load_state(r), doctest::Contains("cut.state"), Error);
    CHECK(u.num_tracks() == 0);
    CHECK(u.next_id() == 1);
  }
  tracking::OcSort inert({.max_age = 5, .inertia = 0.5});
  ArchiveReader ri(ob, "ocsort.state");
  CHECK_THROWS_WITH_AS(inert.load_state(ri), doctest::Contains("inertia"), Error);
  tracking::FastTracker<> ft;
  ArchiveReader rf(ob, "ocsort.state");
  CHECK_THROWS_WITH_AS(ft.load_state(rf), doctest::Contains("fasttracker"), Error);
  tracking::TrackTrack<> tt;
  ArchiveReader rt(bytes, "botsort.state");
  CHECK_THROWS_WITH_AS(tt.load_state(rt), doctest::Contains("tracktrack"), Error);
}
