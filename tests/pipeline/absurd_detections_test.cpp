// SPDX-License-Identifier: MIT
/// @file Absurd detections through the whole per-frame pipeline (docs/security.md): NaN / inf /
/// negative / zero / huge boxes, boxes far outside the frame, 100 000 boxes in one frame, the same
/// box 1000 times, 10 000 frames without detections, scores outside [0, 1], unknown classes. The
/// pipeline keeps its invariants (unique IDs per frame, finite raw and stabilised track boxes) and
/// the track file it writes reads back; the tracker drops what tracking/tracker.hpp documents.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <limits>
#include <map>
#include <random>
#include <set>

#include "geotrack/detection.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/pipeline.hpp"
#include "geotrack/registration.hpp"
#include "geotrack/tracking.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// A textured 320 x 240 scene moved by (k, k/2) px in frame k.
std::vector<cv::Mat> moving_scene(int n) {
  cv::Mat scene(480, 640, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(scene, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(scene, scene, cv::Size(5, 5), 1.5);
  std::vector<cv::Mat> out;
  for (int k = 0; k < n; ++k) out.push_back(scene(cv::Rect(40 + k, 40 + k / 2, 320, 240)).clone());
  return out;
}

/// The absurd detections of frame k, plus two ordinary ones.
Detections absurd(FrameIndex k) {
  Detections d{{Box{100.0 - static_cast<double>(k), 100, 30, 15}, 0, 0.9},
               {Box{200, 150.0 - static_cast<double>(k) / 2, 25, 25}, 1, 0.8}};
  const Detection bad[] = {
      {Box{kNaN, 10, 10, 10}, 0, 0.9}, {Box{10, kInf, 10, 10}, 0, 0.9},     {Box{10, 10, -10, 10}, 0, 0.9},
      {Box{10, 10, 0, 0}, 0, 0.9},     {Box{10, 10, 1e300, 1e300}, 0, 0.9}, {Box{1e9, -1e9, 10, 10}, 0, 0.9},
      {Box{50, 50, 10, 10}, 0, 7.5},   {Box{60, 60, 10, 10}, 0, -3},        {Box{70, 70, 10, 10}, 0, kInf},
      {Box{80, 80, 10, 10}, 0, kNaN},  {Box{90, 90, 10, 10}, -4, 0.9},      {Box{95, 95, 10, 10}, 1 << 30, 0.9}};
  d.insert(d.end(), std::begin(bad), std::end(bad));
  // A box covering the whole frame masks every feature: in the reference frame that is the
  // pipeline's "cannot be the registration reference" Error (pipeline.hpp), so from frame 1 on.
  if (k == 0) std::erase_if(d, [](const Detection& x) { return x.box.w == 1e300; });
  if (k == 5) {  // 100 000 boxes in one frame
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < 100000; ++i)
      d.push_back({Box{u(rng) * 320, u(rng) * 240, 1 + 3 * u(rng), 1 + 3 * u(rng)}, 0, u(rng)});
  }
  if (k == 7) d.insert(d.end(), 1000, Detection{Box{150, 120, 20, 10}, 2, 0.95});  // the same box 1000 times
  return d;
}

template <class TPipeline, class TSource>
TrackTable run_checked(TPipeline& p, TSource& src) {
  pipeline::TableSink table;
  pipeline::CallbackSink check{[](const pipeline::FrameResult& r) {
    INFO("frame " << r.frame);
    std::set<TrackId> ids;
    for (const auto& t : r.tracks) {
      REQUIRE(ids.insert(t.id).second);  // unique live IDs
      REQUIRE(t.box.is_finite());
      REQUIRE(t.stabilized.is_finite());
      REQUIRE(std::isfinite(t.score));
    }
  }};
  pipeline::TeeSink<pipeline::TableSink, pipeline::CallbackSink> sink{table, check};
  (void)p.run(src, sink);
  return std::move(table.tracks);
}
}  // namespace

TEST_CASE("absurd detections: the pipeline keeps unique IDs and finite boxes and writes a readable track file") {
  std::map<FrameIndex, Detections> dets;
  for (FrameIndex k = 0; k < 30; ++k) dets[k] = absurd(k);
  pipeline::Pipeline<detection::ReplayDetector, tracking::BotSort<tracking::SparseOptFlowGmc>,
                     registration::AnyRegistrar>
      p(detection::ReplayDetector::from_table(dets),
        tracking::BotSort<tracking::SparseOptFlowGmc>(tracking::TrackerOptions{}), registration::make_registrar({}),
        {.stabilize = true});
  pipeline::MatSequenceSource src(moving_scene(30));
  const TrackTable t = run_checked(p, src);
  CHECK(t.size() > 0);
  const std::set<TrackId> ids(t.id.begin(), t.id.end());
  CHECK(ids.size() >= 2);
  // What the tracker saw of the absurd boxes: none became a track at its position.
  for (std::size_t i = 0; i < t.size(); ++i) CHECK(std::abs(t.cx[i]) < 1e6);
  const TrackTable back = io::parse_tracks("written.txt", io::format_tracks(t));
  CHECK(back.size() == t.size());
}

TEST_CASE("absurd detections: 10000 frames without detections between two tracked stretches") {
  std::map<FrameIndex, Detections> dets;
  for (FrameIndex k = 0; k < 10; ++k) dets[k] = {{Box{100.0 + static_cast<double>(k), 100, 30, 15}, 0, 0.9}};
  for (FrameIndex k = 10010; k < 10020; ++k)
    dets[k] = {{Box{100.0 + static_cast<double>(k - 10000), 100, 30, 15}, 0, 0.9}};
  for (const bool empty_mode : {false, true}) {
    tracking::TrackerOptions o;
    o.update_on_empty_frame = empty_mode;
    pipeline::Pipeline<detection::ReplayDetector, tracking::ByteTrack, registration::AnyRegistrar> p(
        detection::ReplayDetector::from_table(dets), tracking::ByteTrack(o), registration::make_registrar({}),
        {.stabilize = false});
    std::vector<cv::Mat> frames(10020, cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(0)));
    pipeline::MatSequenceSource src(std::move(frames));
    const TrackTable t = run_checked(p, src);
    const std::set<TrackId> ids(t.id.begin(), t.id.end());
    INFO("update_on_empty_frame " << empty_mode);
    // 8.0.x skips empty frames: the track continues under its ID; processing them ages it out.
    CHECK(ids.size() == (empty_mode ? 2u : 1u));
  }
}
