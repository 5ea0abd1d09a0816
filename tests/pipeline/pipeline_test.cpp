// SPDX-License-Identifier: MIT
/// @file Tests of the Pipeline facade with test doubles for the tracker and registrar (the real
/// policies are tested in tests/pipeline/paper_pipeline_test.cpp), the video sources and sinks.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <map>
#include <set>
#include <tuple>

#include "geotrack/detection.hpp"
#include "geotrack/pipeline.hpp"
#include "geotrack/tracking.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::pipeline;

namespace {

struct EchoOptions {
  int unused = 0;
};
/// Test double: every detection becomes a track whose id is its index + 1.
template <class TInput>
struct EchoTrackerT {
  using Input = TInput;
  using Options = EchoOptions;
  explicit EchoTrackerT(Options = {}) {}
  std::vector<tracking::TrackOutput> rows;
  std::vector<bool> had_input;
  std::span<const tracking::TrackOutput> update(std::span<const Detection> d, const Input* in) {
    had_input.push_back(in != nullptr);
    rows.clear();
    for (std::size_t i = 0; i < d.size(); ++i)
      rows.push_back({static_cast<TrackId>(i + 1), d[i].box, d[i].score, d[i].class_id, i});
    return rows;
  }
  std::span<const tracking::TrackOutput> update(std::span<const Detection> d, const tracking::Affine2&) {
    return update(d, nullptr);
  }
  void reset() {}
};
using EchoTracker = EchoTrackerT<tracking::NoGmc::Input>;
/// Records the homographies it is fed (RegistrarGmc's input).
struct ObservingTracker : EchoTrackerT<Homography> {
  ObservingTracker() : EchoTrackerT<Homography>(EchoOptions{}) {}
  std::vector<double> tx;
  std::span<const tracking::TrackOutput> update(std::span<const Detection> d, const Homography* h) {
    tx.push_back((*h)(0, 2));
    return EchoTrackerT<Homography>::update(d, h);
  }
  using EchoTrackerT<Homography>::update;
};
using Report = registration::RegistrationReport;
/// Test double: frame k is the reference shifted by (k - ref, 0): ref_from_cur translates by -that.
struct ShiftOptions {
  double px_per_frame = 1;
};
struct ShiftRegistrar {
  using Options = ShiftOptions;
  explicit ShiftRegistrar(Options o = {}) : o_(o) {}
  int references = 0;
  std::vector<std::size_t> mask_sizes;
  FrameIndex k_ = 0;
  Report set_reference(const cv::Mat&, std::span<const Box> b) {
    ++references, mask_sizes.push_back(b.size());
    Report r;
    r.status = reference_status;
    return r;
  }
  Status reference_status = Status::ok;
  Report register_frame(const cv::Mat&, std::span<const Box> b) {
    mask_sizes.push_back(b.size());
    ++k_;
    Report r;
    r.status = Status::ok;
    r.ref_from_cur(0, 2) = -o_.px_per_frame * static_cast<double>(k_);
    if (k_ == 3) r.status = Status::too_few_matches;
    return r;
  }
  Options o_;
};

std::vector<cv::Mat> frames(int n, int w = 64, int h = 48) {
  std::vector<cv::Mat> out;
  for (int i = 0; i < n; ++i) out.emplace_back(h, w, CV_8UC3, cv::Scalar(i * 10, 0, 0));
  return out;
}

}  // namespace

static_assert(TrackerPolicy<EchoTracker>);
static_assert(RegistrarPolicy<ShiftRegistrar>);
static_assert(GmcFromRegistration<ObservingTracker>);
static_assert(GmcNone<EchoTracker>);
// Explicit instantiation: every member compiles.
template class geotrack::pipeline::Pipeline<detection::ReplayDetector, EchoTracker, ShiftRegistrar>;

TEST_CASE("pipeline: detect register track stabilise per frame into a table sink") {
  std::map<FrameIndex, Detections> dets;
  for (FrameIndex k = 5; k < 10; ++k)
    dets[k] = {{{10.0 + static_cast<double>(k), 20, 4, 2}, 1, 0.9}, {{30, 30, 6, 6}, 0, 0.6}};
  dets[7].clear();  // a frame without detections
  using P = Pipeline<detection::ReplayDetector, EchoTracker, ShiftRegistrar>;
  P p(detection::ReplayDetector::from_table(dets), P::Options{.registrar = {.px_per_frame = 2}});
  MatSequenceSource src(frames(5), 25, 5);
  TableSink sink;
  const RunReport rep = p.run(src, sink);
  CHECK(rep.frames == 5);
  CHECK(rep.first_frame == 5);
  CHECK(rep.detections == 8);
  CHECK(rep.track_rows == 8);
  CHECK(rep.tracks == 2);
  CHECK(rep.registration_failures == 1);
  CHECK(p.reference_frame() == 5);
  CHECK(p.registrar().references == 1);
  CHECK(p.registrar().mask_sizes == std::vector<std::size_t>{2, 2, 0, 2, 2});  // detections are the masks
  CHECK(sink.info.fps == 25);
  REQUIRE(sink.tracks.size() == 8);
  CHECK(sink.tracks.frame[0] == 5);
  CHECK(sink.tracks.cx_s[0] == sink.tracks.cx[0]);  // the reference keeps its boxes
  CHECK(sink.tracks.frame[2] == 6);
  CHECK(sink.tracks.cx[2] == 16);
  CHECK(sink.tracks.cx_s[2] == doctest::Approx(16 - 2));
  CHECK(sink.tracks.cx_s[6] == doctest::Approx(19 - 8));  // frame 9: 4 frames after the reference
  CHECK(sink.tracks.w_s[6] == doctest::Approx(4));
  REQUIRE(sink.ref_from_cur.size() == 4);  // frames 6..9, not the reference
  CHECK(sink.ref_from_cur.begin()->first == 6);
  CHECK(sink.ref_from_cur.at(9)(0, 2) == doctest::Approx(-8));
}

TEST_CASE("pipeline: stabilisation off and the registration hook") {
  std::map<FrameIndex, Detections> dets{{0, {{{1, 1, 1, 1}, 0, 1}}}, {1, {{{2, 2, 1, 1}, 0, 1}}}};
  using P = Pipeline<detection::ReplayDetector, ObservingTracker, ShiftRegistrar>;
  P p(detection::ReplayDetector::from_table(dets), ObservingTracker(), ShiftRegistrar(), {.stabilize = false});
  MatSequenceSource src(frames(2));
  std::vector<double> cxs;
  CallbackSink sink{[&](const FrameResult& r) {
    for (const auto& t : r.tracks) cxs.push_back(t.stabilized.cx);
  }};
  (void)p.run(src, sink);
  CHECK(cxs == std::vector<double>{1, 2});
  CHECK(p.registrar().references == 0);
  CHECK(p.tracker().tx == std::vector<double>{0, 0});  // identity fed when stabilisation is off
}

TEST_CASE("video: a written video is read back with size fps and frame range") {
  test::TempDir dir;
  const auto path = dir / "clip.avi";
  {
    cv::VideoWriter w(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 29.97, cv::Size(96, 64));
    REQUIRE(w.isOpened());
    for (int i = 0; i < 12; ++i) {
      cv::Mat f(64, 96, CV_8UC3, cv::Scalar::all(0));
      cv::putText(f, std::to_string(i), {10, 50}, cv::FONT_HERSHEY_SIMPLEX, 1.5, cv::Scalar::all(255), 3);
      f.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 0, 0);
      cv::rectangle(f, {0, 0, 8, 8}, cv::Scalar::all(i * 20), cv::FILLED);
      w.write(f);
    }
  }
  VideoFileSource all(path);
  CHECK(all.info().width == 96);
  CHECK(all.info().height == 64);
  CHECK(all.info().fps == doctest::Approx(29.97).epsilon(1e-3));
  CHECK(all.info().frame_count == 12);
  VideoFileSource cut(path, {.cut_frame_left = 3, .cut_frame_right = 7});
  CHECK(cut.info().frame_count == 5);
  CHECK(cut.info().first_frame == 3);
  std::vector<FrameIndex> got;
  std::vector<int> levels;
  VideoFrame f;
  while (cut.next(f)) got.push_back(f.index), levels.push_back(f.image.at<cv::Vec3b>(4, 4)[0]);
  CHECK(got == std::vector<FrameIndex>{3, 4, 5, 6, 7});
  for (std::size_t i = 0; i < levels.size(); ++i) CHECK(std::abs(levels[i] - 20 * static_cast<int>(got[i])) <= 6);
  // Prefetching on a second thread yields the same frames in the same order.
  PrefetchSource pre(VideoFileSource(path, {.cut_frame_left = 3, .cut_frame_right = 7}), 2);
  std::vector<FrameIndex> got2;
  while (pre.next(f)) got2.push_back(f.index);
  CHECK(got2 == got);
  CHECK(pre.info().frame_count == 5);
  // Early destruction of a prefetching source stops its thread.
  { PrefetchSource early(VideoFileSource(path), 1); }
  CHECK_THROWS_AS(VideoFileSource(dir / "none.mp4"), Error);
  CHECK_THROWS_AS(VideoFileSource(path, {.cut_frame_left = 5, .cut_frame_right = 2}), Error);
}

namespace {
struct ThrowingSource {
  int n = 0;
  bool next(VideoFrame& f) {
    if (++n == 3) throw Error("decoder failed");
    f.index = n - 1;
    f.image = cv::Mat(4, 4, CV_8UC3);
    return true;
  }
  VideoInfo info() const { return {}; }
};
}  // namespace

TEST_CASE("video: an exception in the decoder thread reaches the caller after the good frames") {
  PrefetchSource pre(ThrowingSource{}, 4);
  VideoFrame f;
  CHECK(pre.next(f));
  CHECK(pre.next(f));
  CHECK_THROWS_AS((void)pre.next(f), Error);
  CHECK_FALSE(pre.next(f));
}

TEST_CASE("pipeline: registration workers give the serial run's output with the failure policy") {
  // A textured scene shifted by 2 px per frame; frame 3 is blank (no features -> last good).
  cv::Mat scene(240, 320, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(scene, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(scene, scene, {5, 5}, 1.5);
  std::vector<cv::Mat> images;
  std::map<FrameIndex, Detections> dets;
  for (int k = 0; k < 9; ++k) {
    cv::Mat f;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 2.0 * k, 0, 1, 0);
    cv::warpAffine(scene, f, m, scene.size());
    if (k == 3) f.setTo(cv::Scalar(90, 90, 90));
    images.push_back(f);
    dets[k] = {{{60.0 + 2 * k, 50, 20, 10}, 2, 0.9}};
  }
  using P = Pipeline<detection::ReplayDetector, ObservingTracker, registration::PaperRegistrar>;
  const auto run = [&](int threads) {
    P p(detection::ReplayDetector::from_table(dets), ObservingTracker(), registration::PaperRegistrar());
    p.set_registration_workers(threads, [] { return registration::PaperRegistrar(); });
    MatSequenceSource src(images);
    std::vector<Homography> h;
    std::vector<Status> st;
    std::vector<double> cx_s;
    std::vector<std::size_t> inliers, matches;
    std::vector<registration::Fallback> fallbacks;
    CallbackSink sink{[&](const FrameResult& r) {
      h.push_back(r.ref_from_cur);
      st.push_back(r.registration_status);
      inliers.push_back(r.inliers), matches.push_back(r.good_matches), fallbacks.push_back(r.fallback);
      for (const auto& t : r.tracks) cx_s.push_back(t.stabilized.cx);
    }};
    const RunReport rep = p.run(src, sink);
    CHECK(rep.frames == 9);
    return std::make_tuple(h, st, cx_s, p.tracker().tx, rep.registration_failures, inliers, matches, fallbacks);
  };
  const auto serial = run(1);
  const auto [h, st, cx_s, tx, failures, inliers, matches, fallbacks] = serial;
  REQUIRE(h.size() == 9);
  CHECK(failures == 1);
  CHECK(st[3] == Status::too_few_features);
  CHECK(h[3] == h[2]);  // the last good homography
  // the registration counts reach the sink (the report's registration-quality view)
  CHECK(inliers[0] == 0);  // the reference frame
  CHECK(fallbacks[3] == registration::Fallback::last_good);
  CHECK(inliers[3] == 0);
  for (const std::size_t k : {1, 2, 4, 8}) {
    CHECK(fallbacks[k] == registration::Fallback::none);
    CHECK(inliers[k] >= 4);
    CHECK(matches[k] >= inliers[k]);
  }
  CHECK(h[8](0, 2) == doctest::Approx(-16).epsilon(0.01));
  for (const int threads : {2, 3}) {
    CAPTURE(threads);
    CHECK(run(threads) == serial);  // bit-identical, batches of 4 and 6 frames across the failure
  }
}

TEST_CASE("pipeline: a featureless reference frame stops the run with its status") {
  // Regression: the reference's own registration status was dropped, so a blank
  // first frame was reported ok and every later frame failed against it as "unchanged".
  std::vector<cv::Mat> images(4, cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90)));
  cv::RNG rng(3);
  for (std::size_t k = 1; k < images.size(); ++k) {
    images[k] = cv::Mat(240, 320, CV_8UC3);
    rng.fill(images[k], cv::RNG::UNIFORM, 0, 256);
  }
  std::map<FrameIndex, Detections> dets;
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    using P = Pipeline<detection::ReplayDetector, ObservingTracker, registration::PaperRegistrar>;
    P p(detection::ReplayDetector::from_table(dets), ObservingTracker(), registration::PaperRegistrar());
    p.set_registration_workers(threads, [] { return registration::PaperRegistrar(); });
    MatSequenceSource src(images);
    TableSink sink;
    CHECK_THROWS_WITH_AS((void)p.run(src, sink),
                         doctest::Contains("frame 0 cannot be the registration reference (too_few_features"), Error);
    CHECK(sink.tracks.size() == 0);  // nothing delivered before the reference
  }
  // The status is reported on the reference frame when it is fine.
  using Q = Pipeline<detection::ReplayDetector, EchoTracker, ShiftRegistrar>;
  Q q(detection::ReplayDetector::from_table(dets), Q::Options{});
  q.registrar().reference_status = Status::empty_input;
  CHECK_THROWS_WITH_AS((void)q.process(images[0], 7), doctest::Contains("frame 7"), Error);
  Q ok(detection::ReplayDetector::from_table(dets), Q::Options{});
  const FrameResult r = ok.process(images[0], 7);
  CHECK(r.is_reference);
  CHECK(r.registration_status == Status::ok);
}

namespace {
/// A user's camera-motion policy whose Input is neither an image, a frame index nor a homography:
/// the frame's index and the x shift its registration says. The pipeline makes it through the
/// GmcInputFrom customisation point (here a constructor from GmcFrame).
struct PanGmc {
  struct Input {
    explicit Input(const GmcFrame& f) : frame(f.frame), shift_px(-f.ref_from_cur(0, 2)) {}
    FrameIndex frame;
    double shift_px;
  };
  std::vector<FrameIndex> seen;
  double last_shift = 0;
  tracking::Affine2 estimate(const Input& in) {
    seen.push_back(in.frame);
    tracking::Affine2 a = tracking::identity_warp();
    a(0, 2) = in.shift_px - last_shift;  // previous frame -> this frame
    last_shift = in.shift_px;
    return a;
  }
  void reset() { seen.clear(), last_shift = 0; }
};
/// The same input for a type the user cannot change: a specialisation of the trait.
struct OpaqueInput {
  FrameIndex frame;
};
struct OpaqueGmc {
  using Input = OpaqueInput;
  std::vector<FrameIndex> seen;
  tracking::Affine2 estimate(const Input& in) {
    seen.push_back(in.frame);
    return tracking::identity_warp();
  }
  void reset() {}
};
}  // namespace

template <>
struct geotrack::pipeline::GmcInputFrom<OpaqueInput> {
  static OpaqueInput make(const GmcFrame& f) { return {f.frame}; }
};

static_assert(FeedableTracker<tracking::BotSort<PanGmc>>);
static_assert(FeedableTracker<tracking::BotSort<OpaqueGmc>>);

TEST_CASE("pipeline: a user's camera-motion policy is fed through GmcInputFrom") {
  // Regression: only four Input types were accepted. A vehicle moving 2 px per
  // frame in a camera that pans 2 px per frame: the pan GMC cancels the apparent motion.
  std::map<FrameIndex, Detections> dets;
  for (FrameIndex k = 0; k < 6; ++k) dets[k] = {{{100.0 + 2.0 * static_cast<double>(k), 50, 20, 10}, 0, 0.9}};
  using P = Pipeline<detection::ReplayDetector, tracking::BotSort<PanGmc>, ShiftRegistrar>;
  P p(detection::ReplayDetector::from_table(dets), tracking::BotSort<PanGmc>(), ShiftRegistrar({.px_per_frame = 2}));
  MatSequenceSource src(frames(6));
  TableSink sink;
  const RunReport rep = p.run(src, sink);
  CHECK(rep.frames == 6);
  CHECK(rep.tracks == 1);
  CHECK(p.tracker().gmc().seen == std::vector<FrameIndex>{0, 1, 2, 3, 4, 5});
  CHECK(p.tracker().gmc().last_shift == doctest::Approx(10));
  using Q = Pipeline<detection::ReplayDetector, tracking::BotSort<OpaqueGmc>, ShiftRegistrar>;
  Q q(detection::ReplayDetector::from_table(dets), tracking::BotSort<OpaqueGmc>(), ShiftRegistrar());
  MatSequenceSource src2(frames(3));
  TableSink sink2;
  (void)q.run(src2, sink2);
  CHECK(q.tracker().gmc().seen == std::vector<FrameIndex>{0, 1, 2});
}

namespace {
/// Replayed detections that count the frames they were asked for.
struct CountingDetector {
  detection::ReplayDetector replay;
  std::vector<FrameIndex>* asked;
  Detections detect(const cv::Mat& f, FrameIndex k) {
    asked->push_back(k);
    return replay.detect(f, k);
  }
};
/// Two vehicles at constant velocity on frames 0..n-1 (car-sized at 0.1 m/px, 30-45 km/h at 30 frames/s).
std::map<FrameIndex, Detections> moving_vehicles(FrameIndex n) {
  std::map<FrameIndex, Detections> dets;
  for (FrameIndex k = 0; k < n; ++k) {
    const auto x = static_cast<double>(k);
    dets[k] = {{{100 + 4 * x, 50 + x, 45, 20}, 0, 0.9}, {{300 - 3 * x, 120, 48, 21}, 1, 0.85}};
  }
  return dets;
}
}  // namespace

TEST_CASE("pipeline: detect_every N detects every N-th frame and the tracker coasts between") {
  const auto dets = moving_vehicles(20);
  using P = Pipeline<CountingDetector, tracking::BotSort<>, ShiftRegistrar>;
  std::vector<FrameIndex> asked;
  P p(CountingDetector{detection::ReplayDetector::from_table(dets), &asked}, tracking::BotSort<>(), ShiftRegistrar(),
      {.detect_every = 3});
  MatSequenceSource src(frames(20, 400, 200), 25, 0);
  TableSink sink;
  std::vector<bool> detected;
  struct Recording {
    TableSink& sink;
    std::vector<bool>& detected;
    void on_frame(const FrameResult& r) {
      detected.push_back(r.detected);
      sink.on_frame(r);
    }
  } rec{sink, detected};
  const RunReport rep = p.run(src, rec);
  CHECK(rep.frames == 20);
  CHECK(asked == std::vector<FrameIndex>{0, 3, 6, 9, 12, 15, 18});
  for (std::size_t k = 0; k < detected.size(); ++k) CHECK(detected[k] == (k % 3 == 0));
  // The masks of a skipped frame are the last detected frame's boxes.
  for (const std::size_t m : p.registrar().mask_sizes) CHECK(m == 2);
  // Rows on every frame once the tracks are confirmed (frame 0 reports its new tracks), the same two IDs.
  std::map<FrameIndex, int> rows;
  std::set<TrackId> ids;
  for (std::size_t i = 0; i < sink.tracks.size(); ++i) ++rows[sink.tracks.frame[i]], ids.insert(sink.tracks.id[i]);
  for (FrameIndex k = 0; k < 20; ++k) CHECK(rows[k] == 2);
  CHECK(ids == std::set<TrackId>{1, 2});
  CHECK(rep.tracks == 2);

  // Detecting ahead on a detection thread gives the same rows and asks for the same frames.
  for (const int ahead : {1, 3}) {
    CAPTURE(ahead);
    std::vector<FrameIndex> asked2;
    P q(CountingDetector{detection::ReplayDetector::from_table(dets), &asked2}, tracking::BotSort<>(), ShiftRegistrar(),
        {.detect_every = 3, .detect_ahead = ahead});
    MatSequenceSource src2(frames(20, 400, 200), 25, 0);
    TableSink sink2;
    (void)q.run(src2, sink2);
    CHECK(asked2 == asked);
    CHECK(q.registrar().mask_sizes == p.registrar().mask_sizes);
    REQUIRE(sink2.tracks.size() == sink.tracks.size());
    for (std::size_t i = 0; i < sink.tracks.size(); ++i) {
      CHECK(sink2.tracks.id[i] == sink.tracks.id[i]);
      CHECK(sink2.tracks.cx[i] == sink.tracks.cx[i]);
      CHECK(sink2.tracks.cy_s[i] == sink.tracks.cy_s[i]);
    }
  }

  CHECK_THROWS_WITH_AS(P(CountingDetector{detection::ReplayDetector::from_table(dets), &asked}, tracking::BotSort<>(),
                         ShiftRegistrar(), {.detect_every = 0}),
                       doctest::Contains("detect_every"), Error);
  using Q = Pipeline<detection::ReplayDetector, EchoTracker, ShiftRegistrar>;  // cannot coast
  CHECK_THROWS_WITH_AS(
      Q(detection::ReplayDetector::from_table(dets), EchoTracker(), ShiftRegistrar(), {.detect_every = 2}),
      doctest::Contains("cannot coast"), Error);
}

TEST_CASE_TEMPLATE("pipeline: detect_every N with the other trackers", T, tracking::OcSort, tracking::FastTracker<>,
                   tracking::TrackTrack<>) {
  const auto dets = moving_vehicles(20);
  std::vector<FrameIndex> asked;
  Pipeline<CountingDetector, T, ShiftRegistrar> p(CountingDetector{detection::ReplayDetector::from_table(dets), &asked},
                                                  T(), ShiftRegistrar(), {.detect_every = 3});
  MatSequenceSource src(frames(20, 400, 200), 25, 0);
  TableSink sink;
  (void)p.run(src, sink);
  CHECK(asked == std::vector<FrameIndex>{0, 3, 6, 9, 12, 15, 18});
  // Rows on every frame once the tracks are confirmed (OC-SORT's min_hits counts matches: 3 after
  // its first frame, i.e. frame 9 here), the same two IDs.
  std::map<FrameIndex, int> rows;
  std::set<TrackId> ids;
  for (std::size_t i = 0; i < sink.tracks.size(); ++i) ++rows[sink.tracks.frame[i]], ids.insert(sink.tracks.id[i]);
  for (FrameIndex k = 9; k < 20; ++k) CHECK(rows[k] == 2);
  CHECK(ids == std::set<TrackId>{1, 2});
}
