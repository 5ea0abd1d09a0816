// SPDX-License-Identifier: MIT
/// @file What a checkpoint costs next to the frames it covers, at 4K on a real Songdo scene, side by
/// side in one run: BM_Frame (the baseline: one frame through the paper pipeline - replayed
/// detections, ORB/BF/MAGSAC++ registration against the reference, BoT-SORT with sparse optical
/// flow, stabilisation - serial) and BM_Checkpoint (one checkpoint as `geotrack extract` writes
/// it: Pipeline::save_state, the MD5 of the last frame, the 300 frames' new rows (130 a frame) and
/// homographies appended to the journals and flushed, the state written durably). The overhead at
/// N frames per checkpoint is BM_Checkpoint / (N x BM_Frame); counter `overhead_pct_at_300` of
/// BM_Checkpoint uses the BM_Frame time of the same run.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <filesystem>
#include <random>

#include "geotrack/core/memory.hpp"
#include "geotrack/detection/replay.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/pipeline.hpp"
#include "geotrack/pipeline/checkpoint.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"

namespace {

using namespace geotrack;
using P = pipeline::Pipeline<detection::ReplayDetector, tracking::BotSort<tracking::SparseOptFlowGmc>,
                             registration::PaperRegistrar>;

struct Setup {
  std::vector<cv::Mat> frames;
  std::map<FrameIndex, Detections> dets;
  std::unique_ptr<P> pipeline;
  pipeline::TableSink sink;
  FrameIndex next = 0;
  double frame_s = 0;  ///< BM_Frame's mean time of this run (s), for the overhead counter
};

Setup& setup() {
  static Setup s = [] {
    (void)keep_frame_buffers_in_heap();
    Setup d;
    const auto dir = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes";
    if (!std::filesystem::exists(dir / "00972.jpg")) return d;
    const cv::Mat scene = cv::imread((dir / "00972.jpg").string());
    const Detections boxes = io::read_yolo_labels(dir / "00972.txt", scene.cols, scene.rows);
    for (int k = 0; k < 8; ++k) {  // the scene drifting by (2, -1) px a frame
      const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 2.0 * k, 0, 1, -1.0 * k);
      cv::Mat f;
      cv::warpAffine(scene, f, m, scene.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
      d.frames.push_back(f);
    }
    for (FrameIndex k = 0; k < 4000; ++k) {  // more than BM_Frame runs at 4K (>= 20 ms a frame)
      Detections dk;
      const double dx = 2.0 * static_cast<double>(k % 8), dy = -1.0 * static_cast<double>(k % 8);
      for (const auto& b : boxes) dk.push_back({{b.box.cx + dx, b.box.cy + dy, b.box.w, b.box.h}, b.class_id, 0.85});
      d.dets[k] = std::move(dk);
    }
    d.pipeline = std::make_unique<P>(detection::ReplayDetector::from_table(d.dets),
                                     tracking::BotSort<tracking::SparseOptFlowGmc>(), registration::PaperRegistrar());
    for (; d.next < 8; ++d.next)
      d.sink.on_frame(d.pipeline->process(d.frames[static_cast<std::size_t>(d.next)], d.next));
    return d;
  }();
  return s;
}

void BM_Frame(benchmark::State& state) {
  Setup& s = setup();
  if (!s.pipeline) {
    state.SkipWithError("songdo-scenes not found");
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t n = 0;
  for (auto _ : state) {
    const FrameIndex k = s.next++;
    const auto r = s.pipeline->process(s.frames[static_cast<std::size_t>(k % 8)], k);
    benchmark::DoNotOptimize(r.tracks.size());
    ++n;
  }
  s.frame_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
              static_cast<double>(std::max<std::int64_t>(1, n));
  state.counters["frame_ms"] = s.frame_s * 1e3;
}

void BM_Checkpoint(benchmark::State& state) {
  Setup& s = setup();
  if (!s.pipeline) {
    state.SkipWithError("songdo-scenes not found");
    return;
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("geotrack-ckpt-bench-" + std::to_string(std::random_device{}()));
  pipeline::CheckpointStore store(dir);
  store.start_fresh();
  const pipeline::CheckpointKey key{GEOTRACK_VERSION_STRING, "bench input", "bench config"};
  TrackTable rows;
  io::FrameHomographies hs;
  FrameIndex frame = 0;
  std::size_t state_bytes = 0;
  double timed_s = 0;
  std::int64_t n = 0;
  for (auto _ : state) {
    state.PauseTiming();  // the 300 frames' rows and homographies the checkpoint covers
    for (int f = 0; f < 300; ++f, ++frame) {
      for (int i = 0; i < 130; ++i) {
        TrackRow r;
        r.frame = frame, r.id = i + 1, r.box = {100.0 + i, 200.0 + 0.01 * static_cast<double>(frame), 40, 20};
        r.stabilized = r.box, r.class_id = i % 4, r.score = 0.8;
        rows.push_back(r);
      }
      hs[frame + 1] = Homography::Identity();
    }
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    ArchiveWriter a;
    s.pipeline->save_state(a);
    const pipeline::InputPosition pos{frame, frame * 1001, pipeline::image_md5(s.frames[0])};
    store.save(key, pos, {.frames = frame}, {}, a.bytes(), rows, hs);
    timed_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state_bytes = a.bytes().size();
    ++n;
  }
  const double ckpt_s = timed_s / static_cast<double>(std::max<std::int64_t>(1, n));
  state.counters["checkpoint_ms"] = ckpt_s * 1e3;
  state.counters["state_MB"] = static_cast<double>(state_bytes) / 1e6;
  state.counters["journal_MB_per_checkpoint"] = 300.0 * (130 * 92 + 80) / 1e6;
  if (s.frame_s > 0) state.counters["overhead_pct_at_300"] = 100.0 * ckpt_s / (300.0 * s.frame_s);
  store.remove();
}

}  // namespace

BENCHMARK(BM_Frame)->Unit(benchmark::kMillisecond)->MinTime(5.0)->UseRealTime();
BENCHMARK(BM_Checkpoint)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK_MAIN();
