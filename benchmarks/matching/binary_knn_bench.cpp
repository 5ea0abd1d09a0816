// SPDX-License-Identifier: MIT
/// @file k = 2 Hamming search on 4000 x 2000 ORB descriptors of a real Songdo scene (the paper's
/// K_ref x K): cv::BFMatcher vs BinaryKnnMatcher on every dispatch path, side by side in one run.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <random>

#include "geotrack/matching/binary_knn.hpp"

namespace {

using geotrack::matching::BinaryKnnMatcher;
using geotrack::matching::SimdPath;

struct Descriptors {
  cv::Mat ref, cur;
};

/// ORB 4000 on the half-size scene (reference) and ORB 2000 on a warped copy (current frame);
/// random descriptors when the real data is absent.
const Descriptors& descriptors() {
  static const Descriptors d = [] {
    Descriptors out;
    const auto path = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes/00972.jpg";
    const cv::Mat img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      std::mt19937 rng(1);
      out.ref.create(4000, 32, CV_8U);
      out.cur.create(2000, 32, CV_8U);
      cv::randu(out.ref, 0, 256);
      cv::randu(out.cur, 0, 256);
      return out;
    }
    cv::Mat small, warped;
    cv::resize(img, small, {}, 0.5, 0.5, cv::INTER_LINEAR);
    const cv::Mat H = (cv::Mat_<double>(3, 3) << 0.99, -0.05, 40, 0.05, 0.99, -25, 1e-5, -2e-5, 1);
    cv::warpPerspective(small, warped, H, small.size());
    std::vector<cv::KeyPoint> k;
    cv::ORB::create(4000)->detectAndCompute(small, cv::noArray(), k, out.ref);
    cv::ORB::create(2000)->detectAndCompute(warped, cv::noArray(), k, out.cur);
    return out;
  }();
  return d;
}

void BM_OpenCV_BFMatcher(benchmark::State& state) {
  const auto& d = descriptors();
  const int saved = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  cv::BFMatcher bf(cv::NORM_HAMMING);
  for (auto _ : state) {
    std::vector<std::vector<cv::DMatch>> knn;
    bf.knnMatch(d.ref, d.cur, knn, 2);
    benchmark::DoNotOptimize(knn.data());
  }
  cv::setNumThreads(saved);
  state.counters["queries"] = d.ref.rows;
  state.counters["train"] = d.cur.rows;
}
BENCHMARK(BM_OpenCV_BFMatcher)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BinaryKnn(benchmark::State& state) {
  const auto path = static_cast<SimdPath>(state.range(0));
  if (!geotrack::matching::is_supported(path)) {
    state.SkipWithError("path not supported on this CPU");
    return;
  }
  const auto& d = descriptors();
  BinaryKnnMatcher m({.path = path, .threads = static_cast<int>(state.range(1))});
  for (auto _ : state) {
    auto r = m.knn2(d.ref, d.cur);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel(std::string(to_string(path)));
}
BENCHMARK(BM_BinaryKnn)
    ->ArgsProduct({{static_cast<int>(SimdPath::avx512), static_cast<int>(SimdPath::avx2),
                    static_cast<int>(SimdPath::portable)},
                   {1, 2}})
    ->ArgNames({"path", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
