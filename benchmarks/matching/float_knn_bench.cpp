// SPDX-License-Identifier: MIT
/// @file k = 2 L2 search on SIFT descriptors of a real Songdo scene (reference vs a warped copy,
/// the campaign's SIFT setting at half size): cv::BFMatcher(NORM_L2) vs FloatKnnMatcher on every
/// dispatch path, side by side in one run. The results are identical
/// (tests/matching/float_knn_test.cpp).
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <string>

#include "geotrack/matching/float_knn.hpp"

namespace {

using geotrack::matching::FloatKnnMatcher;
using geotrack::matching::SimdPath;

struct Descriptors {
  cv::Mat ref, cur;
};

/// SIFT 4000 on the half-size scene (reference) and SIFT 2000 on a warped copy (current frame);
/// random 128-wide descriptors when the real data is absent.
const Descriptors& descriptors() {
  static const Descriptors d = [] {
    Descriptors out;
    const auto path = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes/00972.jpg";
    const cv::Mat img = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      out.ref.create(4000, 128, CV_32F);
      out.cur.create(2000, 128, CV_32F);
      cv::randu(out.ref, 0, 100);
      cv::randu(out.cur, 0, 100);
      return out;
    }
    cv::Mat small, warped;
    cv::resize(img, small, {}, 0.5, 0.5, cv::INTER_LINEAR);
    const cv::Mat H = (cv::Mat_<double>(3, 3) << 0.99, -0.05, 40, 0.05, 0.99, -25, 1e-5, -2e-5, 1);
    cv::warpPerspective(small, warped, H, small.size());
    std::vector<cv::KeyPoint> k;
    cv::SIFT::create(4000)->detectAndCompute(small, cv::noArray(), k, out.ref);
    cv::SIFT::create(2000)->detectAndCompute(warped, cv::noArray(), k, out.cur);
    return out;
  }();
  return d;
}

void BM_OpenCV_BFMatcher_L2(benchmark::State& state) {
  const auto& d = descriptors();
  const int saved = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  cv::BFMatcher bf(cv::NORM_L2);
  for (auto _ : state) {
    std::vector<std::vector<cv::DMatch>> knn;
    bf.knnMatch(d.ref, d.cur, knn, 2);
    benchmark::DoNotOptimize(knn.data());
  }
  cv::setNumThreads(saved);
  state.counters["queries"] = d.ref.rows;
  state.counters["train"] = d.cur.rows;
}
BENCHMARK(BM_OpenCV_BFMatcher_L2)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FloatKnn(benchmark::State& state) {
  const auto path = static_cast<SimdPath>(state.range(0));
  if (!geotrack::matching::is_supported(path)) {
    state.SkipWithError("path not supported on this CPU");
    return;
  }
  const auto& d = descriptors();
  const FloatKnnMatcher m({.path = path, .threads = static_cast<int>(state.range(1))});
  for (auto _ : state) {
    auto r = m.knn2(d.ref, d.cur);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel(std::string(to_string(path)));
}
BENCHMARK(BM_FloatKnn)
    ->ArgsProduct({{static_cast<int>(SimdPath::avx512), static_cast<int>(SimdPath::avx2), static_cast<int>(SimdPath::portable)},
                   {1, 2}})
    ->ArgNames({"path", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
