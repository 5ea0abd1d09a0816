// SPDX-License-Identifier: MIT
/// @file k = 2 Hamming search on 4000 x 2000 ORB descriptors of a real Songdo scene (the paper's
/// K_ref x K): cv::BFMatcher vs BinaryKnnMatcher on every dispatch path, side by side in one run.
#include "geotrack/matching/binary_knn.hpp"
#include "knn_fixture.hpp"

namespace {

using geotrack::bench::KnnDescriptors;

/// ORB 4000 on the half-size scene (reference) and ORB 2000 on a warped copy (current frame);
/// random descriptors when the real data is absent.
const KnnDescriptors& descriptors() {
  static const KnnDescriptors d =
      geotrack::bench::knn_descriptors([](int n) { return cv::ORB::create(n); }, 32, CV_8U, 256);
  return d;
}

void BM_OpenCV_BFMatcher(benchmark::State& state) {
  geotrack::bench::time_bf_matcher(state, descriptors(), cv::NORM_HAMMING);
}
BENCHMARK(BM_OpenCV_BFMatcher)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BinaryKnn(benchmark::State& state) {
  geotrack::bench::time_knn2<geotrack::matching::BinaryKnnMatcher>(state, descriptors());
}
BENCHMARK(BM_BinaryKnn)->Apply(geotrack::bench::knn2_args);

}  // namespace

BENCHMARK_MAIN();
