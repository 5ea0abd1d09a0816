// SPDX-License-Identifier: MIT
/// @file The fixture of the k = 2 matcher benchmarks (binary_knn_bench.cpp, float_knn_bench.cpp):
/// descriptors of a real Songdo scene at half size (the reference) and of a warped copy (the
/// current frame), and the two timed loops - cv::BFMatcher with OpenCV's threads, and a geotrack
/// matcher on one dispatch path - so that both suites time the same work the same way.
#pragma once

#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/matching/binary_knn.hpp"  // SimdPath, is_supported

namespace geotrack::bench {

struct KnnDescriptors {
  cv::Mat ref, cur;
};

/// `make(4000)`'s descriptors of songdo-scenes/00972.jpg at half size and `make(2000)`'s of a
/// perspective-warped copy; random `cols`-wide descriptors of `type` in [0, high) when the data
/// is absent.
template <class MakeDetector>
[[nodiscard]] KnnDescriptors knn_descriptors(MakeDetector make, int cols, int type, double high) {
  KnnDescriptors out;
  const auto path = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes/00972.jpg";
  const cv::Mat img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (img.empty()) {
    out.ref.create(4000, cols, type);
    out.cur.create(2000, cols, type);
    cv::randu(out.ref, 0, high);
    cv::randu(out.cur, 0, high);
    return out;
  }
  cv::Mat small, warped;
  cv::resize(img, small, {}, 0.5, 0.5, cv::INTER_LINEAR);
  const cv::Mat H = (cv::Mat_<double>(3, 3) << 0.99, -0.05, 40, 0.05, 0.99, -25, 1e-5, -2e-5, 1);
  cv::warpPerspective(small, warped, H, small.size());
  std::vector<cv::KeyPoint> k;
  make(4000)->detectAndCompute(small, cv::noArray(), k, out.ref);
  make(2000)->detectAndCompute(warped, cv::noArray(), k, out.cur);
  return out;
}

/// cv::BFMatcher(norm).knnMatch(k = 2) with state.range(0) OpenCV threads.
inline void time_bf_matcher(benchmark::State& state, const KnnDescriptors& d, int norm) {
  const int saved = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  cv::BFMatcher bf(norm);
  for (auto _ : state) {
    std::vector<std::vector<cv::DMatch>> knn;
    bf.knnMatch(d.ref, d.cur, knn, 2);
    benchmark::DoNotOptimize(knn.data());
  }
  cv::setNumThreads(saved);
  state.counters["queries"] = d.ref.rows;
  state.counters["train"] = d.cur.rows;
}

/// `Matcher::knn2` on dispatch path state.range(0) with state.range(1) threads (skipped when the
/// CPU lacks the path).
template <class Matcher>
void time_knn2(benchmark::State& state, const KnnDescriptors& d) {
  const auto path = static_cast<matching::SimdPath>(state.range(0));
  if (!matching::is_supported(path)) {
    state.SkipWithError("path not supported on this CPU");
    return;
  }
  Matcher m({.path = path, .threads = static_cast<int>(state.range(1))});
  for (auto _ : state) {
    auto r = m.knn2(d.ref, d.cur);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel(std::string(to_string(path)));
}

/// Registers a time_knn2 benchmark over every dispatch path and 1 and 2 threads.
inline void knn2_args(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{static_cast<int>(matching::SimdPath::avx512), static_cast<int>(matching::SimdPath::avx2),
                   static_cast<int>(matching::SimdPath::portable)},
                  {1, 2}})
      ->ArgNames({"path", "threads"})
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace geotrack::bench
