// SPDX-License-Identifier: MIT
/// @file ORB on a real Songdo scene as the registrar feeds it (grey at half size, 1920 x 1080 from
/// the 4K frame, exclusion mask of the vehicles): cv::ORB of OpenCV 4.6 (one thread) vs geotrack's
/// SimdOrb on every dispatch path, side by side in one run, for the reference's 4000 and the
/// current frame's 2000 features. The outputs are identical (tests/features/orb_test.cpp); compare
/// the CPU time columns. SimdOrb's counters give its CPU time per step (ms: pyramid, fast, harris,
/// angle, blur, descriptor) and per pyramid level (fast_l<i>: FAST + first cull of level i).
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/campaign/scenes.hpp"
#include "geotrack/features/orb.hpp"
#include "geotrack/registration/mask.hpp"

namespace {

using geotrack::features::OrbPath;
using geotrack::features::SimdOrb;

struct Input {
  cv::Mat grey, mask;  ///< half size
  bool real = false;
};

/// Scene 00972 of the Songdo scenes (grey at half size, the registrar's exclusion mask); a
/// synthetic textured image of the same size when the data is absent.
const Input& input() {
  static const Input in = [] {
    Input out;
    const auto dir = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes";
    if (std::filesystem::exists(dir / "00972.jpg")) {
      for (const auto& scene : geotrack::campaign::load_scenes(dir)) {
        if (scene.name != "00972.jpg") continue;
        cv::Mat grey, mask;
        cv::cvtColor(scene.image, grey, cv::COLOR_BGR2GRAY);
        cv::resize(grey, out.grey, {}, 0.5, 0.5, cv::INTER_LINEAR);
        geotrack::registration::exclusion_mask(grey.size(), scene.boxes, 0.15, mask);
        cv::resize(mask, out.mask, {}, 0.5, 0.5, cv::INTER_LINEAR);
        out.real = true;
      }
    }
    if (!out.real) {
      out.grey.create(1080, 1920, CV_8UC1);
      cv::RNG rng(7);
      rng.fill(out.grey, cv::RNG::UNIFORM, 0, 256);
      cv::GaussianBlur(out.grey, out.grey, {5, 5}, 1.5);
      out.mask = cv::Mat(out.grey.size(), CV_8UC1, cv::Scalar(255));
    }
    return out;
  }();
  return in;
}

void BM_OpenCV_ORB(benchmark::State& state) {
  const Input& in = input();
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  const auto orb = cv::ORB::create(static_cast<int>(state.range(0)));
  std::size_t n = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> kp;
    cv::Mat desc;
    orb->detectAndCompute(in.grey, in.mask, kp, desc);
    n = kp.size();
    benchmark::DoNotOptimize(desc.data);
  }
  cv::setNumThreads(saved);
  state.counters["keypoints"] = static_cast<double>(n);
  state.SetLabel(in.real ? "songdo 00972 half size" : "synthetic 1920x1080");
}
BENCHMARK(BM_OpenCV_ORB)->Arg(2000)->Arg(4000)->ArgName("features")->Unit(benchmark::kMillisecond);

void BM_SimdOrb(benchmark::State& state) {
  const auto path = static_cast<OrbPath>(state.range(1));
  if (!geotrack::features::is_supported(path)) {
    state.SkipWithError("path not supported on this CPU");
    return;
  }
  const Input& in = input();
  SimdOrb orb({.path = path});
  geotrack::features::OrbTimings sum;
  std::size_t n = 0, runs = 0;
  for (auto _ : state) {
    auto f = orb.detect_and_compute(in.grey, in.mask, static_cast<int>(state.range(0)));
    n = f.keypoints.size();
    benchmark::DoNotOptimize(f.descriptors.data);
    const auto& t = orb.timings();
    sum.pyramid_ms += t.pyramid_ms, sum.fast_ms += t.fast_ms, sum.harris_ms += t.harris_ms;
    sum.angle_ms += t.angle_ms, sum.blur_ms += t.blur_ms, sum.descriptor_ms += t.descriptor_ms;
    sum.level_fast_ms.resize(t.level_fast_ms.size());
    for (std::size_t l = 0; l < t.level_fast_ms.size(); ++l) sum.level_fast_ms[l] += t.level_fast_ms[l];
    ++runs;
  }
  if (runs == 0) return;
  const double r = static_cast<double>(runs);
  state.counters["keypoints"] = static_cast<double>(n);
  state.counters["pyramid_ms"] = sum.pyramid_ms / r;
  state.counters["fast_ms"] = sum.fast_ms / r;
  state.counters["harris_ms"] = sum.harris_ms / r;
  state.counters["angle_ms"] = sum.angle_ms / r;
  state.counters["blur_ms"] = sum.blur_ms / r;
  state.counters["descriptor_ms"] = sum.descriptor_ms / r;
  for (std::size_t l = 0; l < sum.level_fast_ms.size(); ++l)
    state.counters["fast_l" + std::to_string(l)] = sum.level_fast_ms[l] / r;
  state.SetLabel(std::string(to_string(path)));
}
BENCHMARK(BM_SimdOrb)
    ->ArgsProduct({{2000, 4000},
                   {static_cast<int>(OrbPath::avx512), static_cast<int>(OrbPath::avx2),
                    static_cast<int>(OrbPath::portable)}})
    ->ArgNames({"features", "path"})
    ->Unit(benchmark::kMillisecond);

/// OpenCV's own steps that SimdOrb replaces, on the same input (one thread): the pyramid
/// (bilinear resize of each level from the previous one) and FAST-9 with non-maximum suppression
/// on the full-resolution level - the reference for the fast_ms / pyramid_ms counters.
void BM_OpenCV_ORB_steps(benchmark::State& state) {
  const Input& in = input();
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  const int step = static_cast<int>(state.range(0));
  std::vector<cv::Mat> levels(8);
  for (auto _ : state) {
    if (step == 0) {
      levels[0] = in.grey;
      for (int l = 1; l < 8; ++l) {
        const float s = std::pow(1.2f, static_cast<float>(l));
        cv::resize(
            levels[static_cast<std::size_t>(l - 1)], levels[static_cast<std::size_t>(l)],
            cv::Size(cvRound(static_cast<float>(in.grey.cols) / s), cvRound(static_cast<float>(in.grey.rows) / s)), 0,
            0, cv::INTER_LINEAR_EXACT);
      }
      benchmark::DoNotOptimize(levels.back().data);
    } else {
      std::vector<cv::KeyPoint> kp;
      cv::FAST(in.grey, kp, 20, true, cv::FastFeatureDetector::TYPE_9_16);
      benchmark::DoNotOptimize(kp.data());
    }
  }
  cv::setNumThreads(saved);
  state.SetLabel(step == 0 ? "pyramid (cv::resize x 7)" : "FAST-9 + NMS level 0 (cv::FAST)");
}
BENCHMARK(BM_OpenCV_ORB_steps)->Arg(0)->Arg(1)->ArgName("step")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
