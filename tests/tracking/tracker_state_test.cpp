// SPDX-License-Identifier: MIT
/// @file Tracker checkpoints (BasicTracker::save_state / load_state): a tracker saved after any
/// frame of the real tracker-golden-synth sequence and loaded into a fresh one continues with
/// exactly the rows of the uninterrupted run (every double bit-equal, IDs, lost tracks); for
/// BoT-SORT with the images' sparse optical flow too. Truncated or foreign states are refused.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>

#include "golden_support.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
const std::filesystem::path kDir = "tracker-golden-synth";

bool same(const tracking::TrackOutput& a, const tracking::TrackOutput& b) {
  return a.id == b.id && a.box.cx == b.box.cx && a.box.cy == b.box.cy && a.box.w == b.box.w && a.box.h == b.box.h &&
         a.score == b.score && a.class_id == b.class_id && a.det_index == b.det_index;
}

/// Runs frames [from, to] of `frames` through `t`, appending (frame, row) to `out`.
template <class T, class InputFn>
void run(T& t, const std::map<FrameIndex, Detections>& frames, FrameIndex from, FrameIndex to, InputFn&& input,
         std::vector<test::RunRow>& out) {
  const Detections none;
  for (FrameIndex k = from; k <= to; ++k) {
    const auto it = frames.find(k);
    for (const auto& o : t.update(it == frames.end() ? none : it->second, input(k))) out.push_back({k, o});
  }
}

/// For every split frame: run to it, save, load into a fresh tracker, finish; compare with the
/// uninterrupted rows.
template <class T, class Make, class InputFn>
void check_resume_everywhere(Make make, const std::map<FrameIndex, Detections>& frames, FrameIndex last, InputFn&& input) {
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
  run(t, frames, 0, 20, [](FrameIndex) { return nullptr; }, rows);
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
  run(b, frames, 0, 20, [](FrameIndex) { return nullptr; }, rows);
  ArchiveWriter wb;
  b.save_state(wb);
  tracking::BotSort<tracking::SparseOptFlowGmc> s;
  ArchiveReader rb(wb.bytes(), "bytetrack.state");
  CHECK_THROWS_AS(s.load_state(rb), Error);
}
