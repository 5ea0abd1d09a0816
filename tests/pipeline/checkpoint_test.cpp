// SPDX-License-Identifier: MIT
/// @file Checkpointed extraction in the library: a Pipeline (real ORB/BF/MAGSAC++ registration,
/// BoT-SORT with sparse optical flow) on frames of a real Songdo scene, saved after a frame and
/// restored into a fresh pipeline - with another registration thread count too - continues with
/// bit-identical rows and homographies, across a registration failure; the checkpoint hook fires at
/// consistent points; the checkpoint folder survives a kill between journal append and commit and
/// refuses another version, input or configuration, and damaged files.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>

#include "geotrack/detection.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/pipeline.hpp"
#include "geotrack/pipeline/checkpoint.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::pipeline;

namespace {

struct Clip {
  std::vector<cv::Mat> frames;
  std::map<FrameIndex, Detections> dets;
};

/// `n` frames of a real Songdo scene at 1/4 size, drifting and turning; frame `blank` is grey
/// (no features: the failure policy's last good homography).
Clip songdo_clip(int n, int blank) {
  const auto jpg = test::data_path("songdo-scenes/00972.jpg");
  cv::Mat scene = cv::imread(jpg.string());
  REQUIRE_FALSE(scene.empty());
  const Detections boxes = io::read_yolo_labels(test::data_path("songdo-scenes/00972.txt"), scene.cols, scene.rows);
  const double s = 0.25;
  cv::resize(scene, scene, cv::Size(), s, s, cv::INTER_AREA);
  Clip c;
  for (int k = 0; k < n; ++k) {
    cv::Mat R = cv::getRotationMatrix2D(cv::Point2f(scene.cols / 2.f, scene.rows / 2.f), 0.15 * k, 1.0);
    R.at<double>(0, 2) += 1.5 * k, R.at<double>(1, 2) -= 0.8 * k;
    cv::Mat f;
    cv::warpAffine(scene, f, R, scene.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    if (k == blank) f.setTo(cv::Scalar(100, 100, 100));
    c.frames.push_back(f);
    Detections d;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const Box& b = boxes[i].box;
      const double x = b.cx * s, y = b.cy * s;
      const double cx = R.at<double>(0, 0) * x + R.at<double>(0, 1) * y + R.at<double>(0, 2);
      const double cy = R.at<double>(1, 0) * x + R.at<double>(1, 1) * y + R.at<double>(1, 2);
      if (cx < 0 || cy < 0 || cx >= scene.cols || cy >= scene.rows) continue;
      if ((i + static_cast<std::size_t>(k)) % 11 == 0) continue;  // missed now and then: lost tracks
      d.push_back({{cx, cy, b.w * s, b.h * s}, boxes[i].class_id, 0.7 + 0.02 * static_cast<double>(i % 10)});
    }
    c.dets[k] = d;
  }
  return c;
}

using P =
    Pipeline<detection::ReplayDetector, tracking::BotSort<tracking::SparseOptFlowGmc>, registration::PaperRegistrar>;

P make_pipeline(const Clip& c, int threads) {
  P p(detection::ReplayDetector::from_table(c.dets), tracking::BotSort<tracking::SparseOptFlowGmc>(),
      registration::PaperRegistrar());
  p.set_registration_workers(threads, [] { return registration::PaperRegistrar(); });
  return p;
}

std::vector<cv::Mat> slice(const std::vector<cv::Mat>& v, std::size_t from, std::size_t to) {
  return {v.begin() + static_cast<std::ptrdiff_t>(from), v.begin() + static_cast<std::ptrdiff_t>(to)};
}

bool same_tables(const TableSink& a, const TableSink& b) {
  const TrackTable &x = a.tracks, &y = b.tracks;
  if (x.size() != y.size() || a.ref_from_cur.size() != b.ref_from_cur.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x.frame[i] != y.frame[i] || x.id[i] != y.id[i] || x.cx[i] != y.cx[i] || x.cy[i] != y.cy[i] ||
        x.w[i] != y.w[i] || x.h[i] != y.h[i] || x.cx_s[i] != y.cx_s[i] || x.cy_s[i] != y.cy_s[i] ||
        x.w_s[i] != y.w_s[i] || x.h_s[i] != y.h_s[i] || x.class_id[i] != y.class_id[i] || x.score[i] != y.score[i])
      return false;
  for (const auto& [k, H] : a.ref_from_cur) {
    const auto it = b.ref_from_cur.find(k);
    if (it == b.ref_from_cur.end() || it->second != H) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("checkpoint: a pipeline restored from its state continues bit-identically for any thread count") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  const Clip clip = songdo_clip(18, 7);
  TableSink whole;
  {
    P p = make_pipeline(clip, 1);
    MatSequenceSource src(clip.frames);
    const RunReport rep = p.run(src, whole);
    REQUIRE(rep.registration_failures == 1);  // the grey frame
  }
  REQUIRE(whole.tracks.size() > 200);
  for (const int split : {0, 6, 7, 8, 12}) {
    for (const std::pair<int, int>& threads : {std::pair{1, 1}, std::pair{2, 1}, std::pair{1, 3}}) {
      const int t1 = threads.first, t2 = threads.second;
      CAPTURE(split);
      CAPTURE(t1);
      CAPTURE(t2);
      TableSink sink;
      ArchiveWriter w;
      {
        P first = make_pipeline(clip, t1);
        MatSequenceSource src(slice(clip.frames, 0, static_cast<std::size_t>(split) + 1));
        (void)first.run(src, sink);
        first.save_state(w);
      }
      P second = make_pipeline(clip, t2);
      ArchiveReader r(w.bytes(), "pipeline.state");
      second.load_state(r);
      CHECK(r.at_end());
      CHECK(second.reference_frame() == 0);
      MatSequenceSource rest(slice(clip.frames, static_cast<std::size_t>(split) + 1, clip.frames.size()), 30,
                             split + 1);
      (void)second.run(rest, sink);
      CHECK(same_tables(sink, whole));
    }
  }
}

TEST_CASE("checkpoint: the hook fires after consistent frames and its state resumes the run") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  const Clip clip = songdo_clip(14, 5);
  TableSink whole;
  {
    P p = make_pipeline(clip, 1);
    MatSequenceSource src(clip.frames);
    (void)p.run(src, whole);
  }
  for (const int threads : {1, 2}) {
    CAPTURE(threads);
    P p = make_pipeline(clip, threads);
    std::vector<FrameIndex> at;
    std::vector<std::string> states;
    std::vector<std::size_t> rows;
    TableSink sink;
    p.set_checkpoint_hook(5, [&](const FrameResult& last) {
      at.push_back(last.frame);
      ArchiveWriter w;
      p.save_state(w);
      states.push_back(w.take());
      rows.push_back(sink.tracks.size());
    });
    MatSequenceSource src(clip.frames);
    (void)p.run(src, sink);
    // Serial: after every 5th frame; with 2 workers after the batch (4 frames) that reaches 5 frames.
    CHECK(at == (threads == 1 ? std::vector<FrameIndex>{4, 9} : std::vector<FrameIndex>{7, 13}));
    CHECK(same_tables(sink, whole));
    // Resume from the first checkpoint with the rows up to it.
    TableSink resumed;
    for (std::size_t i = 0; i < rows[0]; ++i) resumed.tracks.push_back(whole.tracks.row(i));
    for (const auto& [k, H] : whole.ref_from_cur)
      if (k <= at[0]) resumed.ref_from_cur[k] = H;
    P q = make_pipeline(clip, 3 - threads);
    ArchiveReader r(states[0], "hook.state");
    q.load_state(r);
    MatSequenceSource rest(slice(clip.frames, static_cast<std::size_t>(at[0]) + 1, clip.frames.size()), 30, at[0] + 1);
    (void)q.run(rest, resumed);
    CHECK(same_tables(resumed, whole));
  }
}

TEST_CASE("checkpoint: a pipeline state of other options is refused") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  const Clip clip = songdo_clip(4, -1);
  P p = make_pipeline(clip, 1);
  TableSink sink;
  MatSequenceSource src(clip.frames);
  (void)p.run(src, sink);
  ArchiveWriter w;
  p.save_state(w);
  P no_stab(detection::ReplayDetector::from_table(clip.dets), tracking::BotSort<tracking::SparseOptFlowGmc>(),
            registration::PaperRegistrar(), {.stabilize = false});
  ArchiveReader r(w.bytes(), "x.state");
  CHECK_THROWS_WITH_AS(no_stab.load_state(r), doctest::Contains("stabilisation"), Error);
  P other(detection::ReplayDetector::from_table(clip.dets),
          tracking::BotSort<tracking::SparseOptFlowGmc>(tracking::TrackerOptions{.new_track_thresh = 0.7}),
          registration::PaperRegistrar());
  ArchiveReader r2(w.bytes(), "y.state");
  CHECK_THROWS_WITH_AS(other.load_state(r2), doctest::Contains("new_track_thresh"), Error);
}

namespace {
TrackTable some_rows(FrameIndex from, FrameIndex to) {
  TrackTable t;
  for (FrameIndex k = from; k <= to; ++k)
    for (int i = 0; i < 3; ++i) {
      TrackRow r;
      r.frame = k, r.id = i + 1, r.box = {10.0 * i + 0.1 * static_cast<double>(k), 5, 4, 2}, r.stabilized = r.box;
      r.class_id = i, r.score = 0.5 + 0.01 * i;
      t.push_back(r);
    }
  return t;
}
io::FrameHomographies some_homographies(FrameIndex from, FrameIndex to) {
  io::FrameHomographies h;
  for (FrameIndex k = std::max<FrameIndex>(from, 1); k <= to; ++k) {
    Homography H = Homography::Identity();
    H(0, 2) = 0.25 * static_cast<double>(k);
    h[k] = H;
  }
  return h;
}
}  // namespace

TEST_CASE("checkpoint store: round trip and a kill between append and commit and refusals that say why") {
  test::TempDir dir;
  const CheckpointKey key{GEOTRACK_VERSION_STRING, "video A", "config 1"};
  CheckpointStore store(dir / "v.checkpoint");
  CHECK_FALSE(store.exists());
  store.start_fresh();
  TrackTable rows = some_rows(0, 9);
  io::FrameHomographies hs = some_homographies(0, 9);
  const std::vector<FrameIssue> issues{{4, "decoded with errors (concealed)"}};
  store.save(key, {9, 9009, "md5-of-9"}, {.frames = 10, .detections = 30}, issues, "state after 9", rows, hs);
  // A second checkpoint appends only what is new.
  const TrackTable more = some_rows(10, 19);
  for (std::size_t i = 0; i < more.size(); ++i) rows.push_back(more.row(i));
  for (const auto& [k, H] : some_homographies(10, 19)) hs[k] = H;
  store.save(key, {19, 19019, "md5-of-19"}, {.frames = 20, .detections = 60}, issues, "state after 19", rows, hs);
  const auto journal = dir / "v.checkpoint/rows.bin";
  CHECK(std::filesystem::file_size(journal) == rows.size() * (8 + 8 + 64 + 4 + 8));

  // A kill after appending the next rows but before committing the state: the extra bytes go.
  std::ofstream(journal, std::ios::app | std::ios::binary) << std::string(500, 'x');
  std::ofstream(dir / "v.checkpoint/homographies.bin", std::ios::app | std::ios::binary) << "partial";
  {
    CheckpointStore again(dir / "v.checkpoint");
    REQUIRE(again.exists());
    const Checkpoint c = again.load(key);
    CHECK(c.position.last_frame == 19);
    CHECK(c.position.last_pts == 19019);
    CHECK(c.position.last_md5 == "md5-of-19");
    CHECK(c.counters.frames == 20);
    CHECK(c.pipeline_state == "state after 19");
    REQUIRE(c.issues.size() == 1);
    CHECK(c.issues[0].frame == 4);
    REQUIRE(c.rows.size() == rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      CHECK(c.rows.frame[i] == rows.frame[i]);
      CHECK(c.rows.cx[i] == rows.cx[i]);
      CHECK(c.rows.score[i] == rows.score[i]);
    }
    CHECK(c.homographies == hs);
    CHECK(std::filesystem::file_size(journal) == rows.size() * (8 + 8 + 64 + 4 + 8));  // cut back
    // Appending after a resume continues the journals.
    CheckpointStore resumed(dir / "v.checkpoint");
    const Checkpoint c2 = resumed.load(key);
    TrackTable r3 = c2.rows;
    const TrackTable extra = some_rows(20, 21);
    for (std::size_t i = 0; i < extra.size(); ++i) r3.push_back(extra.row(i));
    resumed.save(key, {21, 21021, ""}, {.frames = 22}, {}, "state after 21", r3, c2.homographies);
    CHECK(CheckpointStore(dir / "v.checkpoint").load(key).rows.size() == r3.size());
  }
  // Refusals name what differs.
  CheckpointStore s(dir / "v.checkpoint");
  CHECK_THROWS_WITH_AS((void)s.load({"0.0.1", "video A", "config 1"}), doctest::Contains("written by geotrack"), Error);
  CHECK_THROWS_WITH_AS((void)s.load({GEOTRACK_VERSION_STRING, "video B", "config 1"}),
                       doctest::Contains("another input"), Error);
  CHECK_THROWS_WITH_AS((void)s.load({GEOTRACK_VERSION_STRING, "video A", "config 2"}),
                       doctest::Contains("another configuration"), Error);
  // A damaged state or a shortened journal.
  {
    std::fstream f(dir / "v.checkpoint/state", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(30);
    f.put('#');
  }
  CHECK_THROWS_WITH_AS((void)s.load(key), doctest::Contains("checksum"), Error);
  store.start_fresh();
  CHECK_FALSE(store.exists());
  store.save(key, {9, 9009, ""}, {}, {}, "s", some_rows(0, 9), {});
  std::filesystem::resize_file(dir / "v.checkpoint/rows.bin", 100);
  CHECK_THROWS_WITH_AS((void)CheckpointStore(dir / "v.checkpoint").load(key), doctest::Contains("shorter"), Error);
}

TEST_CASE("checkpoint store: background commits give the same files as synchronous ones") {
  test::TempDir dir;
  const CheckpointKey key{GEOTRACK_VERSION_STRING, "video A", "config 1"};
  for (const bool background : {false, true}) {
    CheckpointStore store(dir / (background ? "bg.checkpoint" : "sync.checkpoint"), background);
    store.start_fresh();
    TrackTable rows;
    io::FrameHomographies hs;
    for (int c = 0; c < 5; ++c) {  // five checkpoints; each background save waits for the previous commit
      const TrackTable more = some_rows(10 * c, 10 * c + 9);
      for (std::size_t i = 0; i < more.size(); ++i) rows.push_back(more.row(i));
      for (const auto& [k, H] : some_homographies(10 * c, 10 * c + 9)) hs[k] = H;
      store.save(key, {10 * c + 9, 0, ""}, {.frames = 10 * c + 10}, {}, "state " + std::to_string(c), rows, hs);
    }
    store.wait();
  }
  for (const char* f : {"state", "rows.bin", "homographies.bin"}) {
    CAPTURE(f);
    CHECK(io::read_file(dir / "bg.checkpoint" / f) == io::read_file(dir / "sync.checkpoint" / f));
  }
  const Checkpoint c = CheckpointStore(dir / "bg.checkpoint").load(key);
  CHECK(c.pipeline_state == "state 4");
  CHECK(c.rows.size() == 50 * (some_rows(0, 0).size()));
  // A commit that cannot be written (the folder's place is a file) fails the next save and wait().
  std::ofstream(dir / "blocked") << "x";
  CheckpointStore blocked(dir / "blocked" / "v.checkpoint", true);
  blocked.start_fresh();
  blocked.save(key, {0, 0, ""}, {}, {}, "s", some_rows(0, 1), {});
  CHECK_THROWS_AS(blocked.wait(), std::exception);
  CHECK_THROWS_AS(blocked.save(key, {1, 0, ""}, {}, {}, "s", some_rows(0, 2), {}), std::exception);
}

TEST_CASE("checkpoint: input fingerprints change with the content and cover folders") {
  test::TempDir dir;
  std::ofstream(dir / "a.bin", std::ios::binary) << std::string(3 << 20, 'a');
  const std::string fa = input_fingerprint(dir / "a.bin");
  {
    std::fstream f(dir / "a.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp((3 << 20) - 10);
    f.put('b');
  }
  CHECK(input_fingerprint(dir / "a.bin") != fa);  // the tail is covered
  std::filesystem::create_directories(dir / "labels");
  std::ofstream(dir / "labels/x_1.txt") << "0 0.5 0.5 0.1 0.1\n";
  const std::string fd = input_fingerprint(dir / "labels");
  std::ofstream(dir / "labels/x_2.txt") << "0 0.5 0.5 0.1 0.1\n";
  CHECK(input_fingerprint(dir / "labels") != fd);
  CHECK_THROWS_AS((void)input_fingerprint(dir / "missing"), Error);
}
