// SPDX-License-Identifier: MIT
/// @file Detection ahead of the pipeline (PipelineOptions::detect_ahead, pipeline/detect_ahead.hpp)
/// and batch detectors (detection::BatchObjectDetector): on a synthetic flight with a slow fake
/// detector (real ORB registration, BoT-SORT with sparse optical flow), every detect_ahead, batch
/// size and registration thread count gives the serial loop's rows, in the same order; a detector's
/// error reaches the caller in frame order; checkpoints see only fully processed frames. No test
/// depends on timing: the sleeps only make the detection thread run behind or ahead.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <thread>
#include <tuple>

#include "geotrack/detection.hpp"
#include "geotrack/pipeline.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::pipeline;

namespace {

/// A drifting textured ground with eight vehicles moving over it; frame `blank` is grey (no
/// features: the registration's failure policy).
struct Flight {
  std::vector<cv::Mat> frames;
  std::vector<Detections> truth;
};
Flight synthetic_flight(int n, int blank = -1) {
  cv::Mat ground(240, 320, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(ground, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(ground, ground, {5, 5}, 1.5);
  Flight f;
  for (int k = 0; k < n; ++k) {
    cv::Mat img;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1.5 * k, 0, 1, -0.8 * k);
    cv::warpAffine(ground, img, m, ground.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    Detections d;
    for (int v = 0; v < 8; ++v) {
      const double cx = 30 + 35 * v + (v % 2 == 0 ? 2.0 : -1.5) * k, cy = 40 + 20 * v + 1.0 * k;
      cv::rectangle(img, cv::Rect(static_cast<int>(cx) - 8, static_cast<int>(cy) - 4, 16, 8),
                    cv::Scalar(40 * v, 255 - 30 * v, 200), cv::FILLED);
      d.push_back({{cx, cy, 16, 8}, static_cast<ClassId>(v % 3), 0.6 + 0.04 * v});
    }
    if (k == blank) img.setTo(cv::Scalar(100, 100, 100));
    f.frames.push_back(img);
    f.truth.push_back(d);
  }
  return f;
}

/// A slow detector: sleeps, then gives frame k's vehicles (read from the frame's own pixels'
/// brightness too, so that a wrong frame would show) and drops one vehicle per frame in turn.
/// Throws at frame `throw_at`. With `batch` > 1 a BatchObjectDetector.
struct SlowDetector {
  const Flight* flight = nullptr;
  std::size_t batch = 1;
  FrameIndex throw_at = -1;
  std::chrono::microseconds sleep{2000};
  std::vector<std::size_t>* calls = nullptr;  ///< frames per call, in order (set by the test)

  [[nodiscard]] Detections detect(const cv::Mat& frame, FrameIndex k) {
    std::this_thread::sleep_for(sleep);
    if (k == throw_at) throw Error("detector failed on frame " + std::to_string(k));
    if (calls) calls->push_back(1);
    Detections d = flight->truth.at(static_cast<std::size_t>(k));
    d.erase(d.begin() + static_cast<std::ptrdiff_t>(k % static_cast<FrameIndex>(d.size())));
    const double mean = cv::mean(frame)[0];
    for (auto& x : d) x.score = std::min(0.99, x.score + mean * 1e-4);
    return d;
  }
  [[nodiscard]] std::vector<Detections> detect_batch(std::span<const cv::Mat> frames, std::span<const FrameIndex> ks) {
    REQUIRE(frames.size() == ks.size());
    std::vector<Detections> out;
    auto* c = std::exchange(calls, nullptr);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (ks[i] == throw_at) {
        calls = c;
        throw Error("detector failed on frame " + std::to_string(ks[i]));
      }
      out.push_back(detect(frames[i], ks[i]));
    }
    calls = c;
    if (calls) calls->push_back(frames.size());
    return out;
  }
  [[nodiscard]] std::size_t batch_size() const { return batch; }
};
static_assert(detection::ObjectDetector<SlowDetector>);
static_assert(detection::BatchObjectDetector<SlowDetector>);
static_assert(!detection::BatchObjectDetector<detection::ReplayDetector>);

using Tracker = tracking::BotSort<tracking::SparseOptFlowGmc>;
using P = Pipeline<SlowDetector, Tracker, registration::PaperRegistrar>;

struct Setup {
  int ahead = 0;
  int threads = 1;
  std::size_t batch = 1;
  FrameIndex throw_at = -1;
};
P make_pipeline(const Flight& f, const Setup& s, std::vector<std::size_t>* calls = nullptr) {
  SlowDetector d{&f, s.batch, s.throw_at, std::chrono::microseconds(2000), calls};
  P p(d, Tracker(), registration::PaperRegistrar(), {.detect_ahead = s.ahead});
  p.set_registration_workers(s.threads, [] { return registration::PaperRegistrar(); });
  return p;
}

/// Everything a sink sees, row by row, as exact values.
struct Seen {
  std::vector<std::tuple<FrameIndex, TrackId, double, double, double, double, double, double, ClassId, double>> rows;
  std::vector<std::tuple<FrameIndex, std::size_t, Status, bool>> frames;
  std::vector<Homography> h;
  bool operator==(const Seen&) const = default;
};
CallbackSink recorder(Seen& s) {
  return CallbackSink{[&s](const FrameResult& r) {
    REQUIRE(r.image != nullptr);
    s.frames.emplace_back(r.frame, r.detections.size(), r.registration_status, r.is_reference);
    s.h.push_back(r.ref_from_cur);
    for (const TrackRow& t : r.tracks)
      s.rows.emplace_back(t.frame, t.id, t.box.cx, t.box.cy, t.box.w, t.box.h, t.stabilized.cx, t.stabilized.cy,
                          t.class_id, t.score);
  }};
}

Seen run(const Flight& f, const Setup& s, std::vector<std::size_t>* calls = nullptr) {
  P p = make_pipeline(f, s, calls);
  MatSequenceSource src(f.frames);
  Seen seen;
  auto sink = recorder(seen);
  const RunReport rep = p.run(src, sink);
  CHECK(rep.frames == static_cast<FrameIndex>(f.frames.size()));
  return seen;
}

}  // namespace

TEST_CASE("detect ahead: every detect_ahead and registration thread count gives the serial rows") {
  const Flight f = synthetic_flight(14, 6);
  const Seen serial = run(f, {});
  REQUIRE(serial.frames.size() == 14);
  REQUIRE(serial.rows.size() > 60);
  CHECK(std::get<2>(serial.frames[6]) != Status::ok);  // the grey frame
  for (const int threads : {1, 2}) {
    for (const int ahead : {0, 1, 3}) {
      CAPTURE(threads);
      CAPTURE(ahead);
      CHECK(run(f, {.ahead = ahead, .threads = threads}) == serial);
    }
  }
}

TEST_CASE("detect ahead: a batch detector gives the unbatched rows with calls of its batch size") {
  const Flight f = synthetic_flight(11);
  const Seen serial = run(f, {});
  for (const int threads : {1, 2}) {
    for (const int ahead : {0, 2}) {
      for (const std::size_t batch : {std::size_t{3}, std::size_t{4}}) {
        CAPTURE(threads);
        CAPTURE(ahead);
        CAPTURE(batch);
        std::vector<std::size_t> calls;
        CHECK(run(f, {.ahead = ahead, .threads = threads, .batch = batch}, &calls) == serial);
        // groups of `batch` frames in order; the last call gets the rest
        std::size_t total = 0;
        for (std::size_t i = 0; i < calls.size(); ++i) {
          total += calls[i];
          if (i + 1 < calls.size()) CHECK(calls[i] == batch);
        }
        CHECK(total == 11);
        CHECK(calls.size() == (11 + batch - 1) / batch);
      }
    }
  }
}

TEST_CASE("detect ahead: a detector error reaches the caller after the frames before it") {
  const Flight f = synthetic_flight(12);
  const Seen whole = run(f, {});
  for (const int threads : {1, 2}) {
    for (const int ahead : {0, 1, 4}) {
      for (const std::size_t batch : {std::size_t{1}, std::size_t{3}}) {
        CAPTURE(threads);
        CAPTURE(ahead);
        CAPTURE(batch);
        P p = make_pipeline(f, {.ahead = ahead, .threads = threads, .batch = batch, .throw_at = 7});
        MatSequenceSource src(f.frames);
        Seen seen;
        auto sink = recorder(seen);
        CHECK_THROWS_WITH_AS((void)p.run(src, sink), doctest::Contains("detector failed on frame 7"), Error);
        // frame by frame: frames 0..6; a batch of 3 fails on its call for frames 6..8: frames 0..5
        const std::size_t delivered = batch == 1 ? 7 : 6;
        REQUIRE(seen.frames.size() == delivered);
        for (std::size_t i = 0; i < delivered; ++i) CHECK(seen.frames[i] == whole.frames[i]);
        CHECK(std::equal(seen.h.begin(), seen.h.end(), whole.h.begin()));
        CHECK(std::equal(seen.rows.begin(), seen.rows.end(), whole.rows.begin()));
      }
    }
  }
}

namespace {
/// Fails on its third frame (the first two are delivered).
struct FailingSource {
  const Flight* f;
  int n = 0;
  bool next(VideoFrame& v) {
    if (n == 3) throw Error("decoder failed");
    v.index = n;
    v.image = f->frames[static_cast<std::size_t>(n++)];
    return true;
  }
  VideoInfo info() const { return {}; }
};
}  // namespace

TEST_CASE("detect ahead: a source's error comes after every frame it delivered also through PrefetchSource") {
  const Flight f = synthetic_flight(6);
  for (const int ahead : {0, 2}) {
    for (const bool prefetch : {false, true}) {
      CAPTURE(ahead);
      CAPTURE(prefetch);
      P p = make_pipeline(f, {.ahead = ahead});
      Seen seen;
      auto sink = recorder(seen);
      if (prefetch) {
        PrefetchSource src(FailingSource{&f}, 2);
        CHECK_THROWS_WITH_AS((void)p.run(src, sink), doctest::Contains("decoder failed"), Error);
      } else {
        FailingSource src{&f};
        CHECK_THROWS_WITH_AS((void)p.run(src, sink), doctest::Contains("decoder failed"), Error);
      }
      CHECK(seen.frames.size() == 3);
    }
  }
}

TEST_CASE("detect ahead: the checkpoint hook sees the state of fully processed frames only") {
  const Flight f = synthetic_flight(13, 5);
  // The serial loop's state after each checkpoint, and the frames delivered by then.
  const auto checkpoints = [&](const Setup& s) {
    P p = make_pipeline(f, s);
    MatSequenceSource src(f.frames);
    Seen seen;
    auto sink = recorder(seen);
    std::vector<std::tuple<FrameIndex, std::size_t, std::string>> out;
    p.set_checkpoint_hook(3, [&](const FrameResult& last) {
      CHECK(std::get<0>(seen.frames.back()) == last.frame);  // the sink has every frame up to it
      ArchiveWriter a;
      p.save_state(a);
      out.emplace_back(last.frame, seen.frames.size(), a.bytes());
    });
    (void)p.run(src, sink);
    return out;
  };
  const auto serial = checkpoints({});
  REQUIRE(serial.size() == 4);  // after frames 2, 5, 8, 11
  CHECK(std::get<0>(serial[0]) == 2);
  for (const int ahead : {1, 3}) {
    CAPTURE(ahead);
    CHECK(checkpoints({.ahead = ahead}) == serial);
    for (const std::size_t batch : {std::size_t{2}, std::size_t{5}}) {
      CAPTURE(batch);
      CHECK(checkpoints({.ahead = ahead, .batch = batch}) == serial);
    }
  }
  // With registration workers the hook comes after each batch (4 frames with two threads): the
  // same states at the frames both loops stop at.
  const auto batched = checkpoints({.ahead = 2, .threads = 2});
  const auto batched_inline = checkpoints({.threads = 2});
  CHECK(batched == batched_inline);
  for (const auto& [frame, delivered, state] : batched) {
    CHECK(delivered == static_cast<std::size_t>(frame) + 1);
    for (const auto& s : serial)
      if (std::get<0>(s) == frame) CHECK(std::get<2>(s) == state);
  }
}

TEST_CASE("detect ahead: a negative detect_ahead is refused") {
  const Flight f = synthetic_flight(1);
  CHECK_THROWS_WITH_AS(P(SlowDetector{&f}, Tracker(), registration::PaperRegistrar(), {.detect_ahead = -1}),
                       doctest::Contains("detect_ahead"), Error);
}
