// SPDX-License-Identifier: MIT
/// @file Shi-Tomasi corners on a real Songdo scene as the camera-motion compensation feeds them
/// (grey at half size, 1920 x 1080 from the 4K frame; the GMC's options: 1000 corners, quality
/// 0.01, min distance 1, block 3): cv::goodFeaturesToTrack of OpenCV 4.6 (one thread) vs
/// geotrack's ShiTomasi on every dispatch path, side by side in one run, with the minimum
/// eigenvalue (the GMC's) and with Harris. The corners are identical
/// (tests/features/shi_tomasi_test.cpp); compare the CPU time columns. BM_OpenCV_response times
/// OpenCV's response image alone.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/features/shi_tomasi.hpp"

namespace {

using geotrack::features::ShiTomasi;
using geotrack::features::ShiTomasiPath;

struct Input {
  cv::Mat grey;  ///< half size
  bool real = false;
};

/// Scene 00972 of the Songdo scenes, grey at half size; a synthetic textured image of the same
/// size when the data is absent.
const Input& input() {
  static const Input in = [] {
    Input out;
    const auto file = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes" / "00972.jpg";
    if (std::filesystem::exists(file)) {
      cv::Mat grey;
      cv::cvtColor(cv::imread(file.string()), grey, cv::COLOR_BGR2GRAY);
      cv::resize(grey, out.grey, {}, 0.5, 0.5, cv::INTER_LINEAR);
      out.real = !out.grey.empty();
    }
    if (!out.real) {
      out.grey.create(1080, 1920, CV_8UC1);
      cv::RNG rng(7);
      rng.fill(out.grey, cv::RNG::UNIFORM, 0, 256);
      cv::GaussianBlur(out.grey, out.grey, {5, 5}, 1.5);
    }
    return out;
  }();
  return in;
}

std::string label(bool harris, std::string_view what) {
  return std::string(input().real ? "songdo 00972 half size" : "synthetic 1920x1080") + (harris ? ", harris" : "") +
         ", " + std::string(what);
}

void BM_OpenCV_goodFeaturesToTrack(benchmark::State& state) {
  const Input& in = input();
  const bool harris = state.range(0) != 0;
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  std::vector<cv::Point2f> corners;
  for (auto _ : state) {
    cv::goodFeaturesToTrack(in.grey, corners, 1000, 0.01, 1, cv::noArray(), 3, harris, 0.04);
    benchmark::DoNotOptimize(corners.data());
  }
  cv::setNumThreads(saved);
  state.counters["corners"] = static_cast<double>(corners.size());
  state.SetLabel(label(harris, "opencv"));
}
BENCHMARK(BM_OpenCV_goodFeaturesToTrack)->Arg(0)->Arg(1)->ArgName("harris")->Unit(benchmark::kMillisecond);

/// OpenCV's response step alone (cv::cornerMinEigenVal / cv::cornerHarris, one thread): with
/// min distance 1 goodFeaturesToTrack spends most of its time after it, in its distance grid of
/// one cell per pixel, which ShiTomasi skips (no candidate can be rejected at distance 1).
void BM_OpenCV_response(benchmark::State& state) {
  const Input& in = input();
  const bool harris = state.range(0) != 0;
  const int saved = cv::getNumThreads();
  cv::setNumThreads(1);
  cv::Mat response;
  for (auto _ : state) {
    if (harris)
      cv::cornerHarris(in.grey, response, 3, 3, 0.04);
    else
      cv::cornerMinEigenVal(in.grey, response, 3, 3);
    benchmark::DoNotOptimize(response.data);
  }
  cv::setNumThreads(saved);
  state.SetLabel(label(harris, harris ? "cv::cornerHarris" : "cv::cornerMinEigenVal"));
}
BENCHMARK(BM_OpenCV_response)->Arg(0)->Arg(1)->ArgName("harris")->Unit(benchmark::kMillisecond);

void BM_ShiTomasi(benchmark::State& state) {
  const auto path = static_cast<ShiTomasiPath>(state.range(1));
  if (!geotrack::features::is_supported(path)) {
    state.SkipWithError("path not supported on this CPU");
    return;
  }
  const Input& in = input();
  const bool harris = state.range(0) != 0;
  ShiTomasi det({.use_harris = harris, .path = path});
  std::vector<cv::Point2f> corners;
  for (auto _ : state) {
    det.detect(in.grey, corners);
    benchmark::DoNotOptimize(corners.data());
  }
  state.counters["corners"] = static_cast<double>(corners.size());
  state.SetLabel(label(harris, to_string(path)));
}
BENCHMARK(BM_ShiTomasi)
    ->ArgsProduct({{0, 1},
                   {static_cast<int>(ShiTomasiPath::avx512), static_cast<int>(ShiTomasiPath::avx2),
                    static_cast<int>(ShiTomasiPath::portable)}})
    ->ArgNames({"harris", "path"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
