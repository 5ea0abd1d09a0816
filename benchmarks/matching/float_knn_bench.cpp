// SPDX-License-Identifier: MIT
/// @file k = 2 L2 search on SIFT descriptors of a real Songdo scene (reference vs a warped copy,
/// the campaign's SIFT setting at half size): cv::BFMatcher(NORM_L2) vs FloatKnnMatcher on every
/// dispatch path, side by side in one run. The results are identical
/// (tests/matching/float_knn_test.cpp).
#include "geotrack/matching/float_knn.hpp"
#include "knn_fixture.hpp"

namespace {

using geotrack::bench::KnnDescriptors;

/// SIFT 4000 on the half-size scene (reference) and SIFT 2000 on a warped copy (current frame);
/// random 128-wide descriptors when the real data is absent.
const KnnDescriptors& descriptors() {
  static const KnnDescriptors d =
      geotrack::bench::knn_descriptors([](int n) { return cv::SIFT::create(n); }, 128, CV_32F, 100);
  return d;
}

void BM_OpenCV_BFMatcher_L2(benchmark::State& state) {
  geotrack::bench::time_bf_matcher(state, descriptors(), cv::NORM_L2);
}
BENCHMARK(BM_OpenCV_BFMatcher_L2)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FloatKnn(benchmark::State& state) {
  geotrack::bench::time_knn2<geotrack::matching::FloatKnnMatcher>(state, descriptors());
}
BENCHMARK(BM_FloatKnn)->Apply(geotrack::bench::knn2_args);

}  // namespace

BENCHMARK_MAIN();
