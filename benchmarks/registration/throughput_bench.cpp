// SPDX-License-Identifier: MIT
/// @file Registration throughput at 4K with the paper defaults on the Songdo scenes with the
/// campaign's distortions (frames in memory): geotrack default (OpenCV policies) vs geotrack fast
/// (SIMD matcher + geotrack MAGSAC++), 1 and 2 frame threads, side by side in one run.
/// Counters: frames_per_s, hea_1px, median_ce_px and the mean per-step times (ms).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "geotrack/campaign/distortion.hpp"
#include "geotrack/campaign/scenes.hpp"
#include "geotrack/core/memory.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/metrics/registration.hpp"
#include "geotrack/registration/fast_registrar.hpp"

namespace {

using namespace geotrack;

struct SceneFrames {
  campaign::Scene scene;
  std::vector<cv::Mat> frames;
  std::vector<std::vector<Box>> boxes;
  std::vector<Homography> truth;
};

/// GEOTRACK_BENCH_FRAMES distorted frames per scene (default 6), seed 0.
const std::vector<SceneFrames>& data() {
  static const std::vector<SceneFrames> d = [] {
    (void)keep_frame_buffers_in_heap();  // as the geotrack program does
    std::vector<SceneFrames> out;
    const auto dir = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes";
    if (!std::filesystem::exists(dir)) return out;
    int n = 6;
    if (const char* e = std::getenv("GEOTRACK_BENCH_FRAMES"); e && *e) n = std::max(1, std::atoi(e));
    Rng rng(0);
    for (auto& s : campaign::load_scenes(dir)) {
      SceneFrames f;
      for (int i = 0; i < n; ++i) {
        const auto dr = campaign::draw_distortion(rng, s.image.cols, s.image.rows);
        f.truth.push_back(campaign::true_homography(dr, s.image.cols, s.image.rows));
        f.frames.push_back(campaign::distort_image(s.image, dr));
        f.boxes.push_back(campaign::warp_boxes(s.boxes, f.truth.back(), s.image.cols, s.image.rows));
      }
      f.scene = std::move(s);
      out.push_back(std::move(f));
    }
    return out;
  }();
  return d;
}

template <class R>
void run(benchmark::State& state) {
  const auto& d = data();
  if (d.empty()) {
    state.SkipWithError("songdo-scenes not found");
    return;
  }
  const int threads = static_cast<int>(state.range(0));
  registration::RegistrarOptions ro;
  ro.benchmark_mode = true;
  std::vector<registration::StabilizationRunner<R>> runners;
  for (const auto& s : d) {
    runners.emplace_back(typename registration::StabilizationRunner<R>::Options{.threads = threads},
                         [&] { return R(ro); });
    (void)runners.back().set_reference(s.scene.image, s.scene.boxes);
  }
  std::vector<double> ce;
  registration::StepTimings sum{};
  std::size_t frames = 0;
  for (auto _ : state) {
    ce.clear();
    sum = {};
    frames = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      const auto reps = runners[k].register_frames(d[k].frames, d[k].boxes);
      for (std::size_t i = 0; i < reps.size(); ++i) {
        ce.push_back(metrics::mean_corner_error(d[k].truth[i], reps[i].ref_from_cur, d[k].scene.image.cols,
                                                d[k].scene.image.rows));
        sum += reps[i].ms;
        ++frames;
      }
    }
  }
  const double n = static_cast<double>(frames);
  state.counters["frames_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["hea_1px"] = metrics::hea(ce, 1.0);
  state.counters["median_ce_px"] = metrics::median(ce);
  for (const auto& f : registration::kStepFields) state.counters[std::string(f.name) + "_ms"] = sum.*f.ms / n;
  state.counters["frame_ms"] = sum.total_ms / n;
}

void BM_Throughput_OpenCV(benchmark::State& state) { run<registration::PaperRegistrar>(state); }
void BM_Throughput_Fast(benchmark::State& state) { run<registration::FastRegistrar>(state); }
BENCHMARK(BM_Throughput_OpenCV)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK(BM_Throughput_Fast)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
