// SPDX-License-Identifier: MIT
/// @file Cost of sliced inference (detection/sliced.hpp) per 4K frame, as a ratio to the
/// unsliced run of the same detector in the same process. The detector stands in for a network
/// with a fixed input (a YOLO model letterboxed to 640 px): it resizes its input to 640 px on the
/// longer side and then does a fixed amount of work there (a 5x5 blur, a threshold and connected
/// components), so its cost per call is nearly independent of the tile or frame size - as a
/// network's is. Counters: detector calls per frame and detections found. The ratio to report
/// is BM_Sliced / BM_Unsliced (same run).
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "geotrack/core/rng.hpp"
#include "geotrack/detection/sliced.hpp"

using namespace geotrack;
using namespace geotrack::detection;

namespace {
struct FixedInputDetector {
  int net = 640;
  Detections detect(const cv::Mat& frame, FrameIndex) const {
    const double scale = static_cast<double>(net) / std::max(frame.cols, frame.rows);
    cv::Mat small, grey, bin, labels, stats, centroids;
    cv::resize(frame, small, cv::Size(), scale, scale, cv::INTER_LINEAR);
    cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
    cv::GaussianBlur(grey, grey, cv::Size(5, 5), 0);
    cv::threshold(grey, bin, 64, 255, cv::THRESH_BINARY);
    const int n = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 8, CV_32S);
    Detections out;
    for (int i = 1; i < n; ++i) {
      const double x = stats.at<int>(i, cv::CC_STAT_LEFT) / scale, y = stats.at<int>(i, cv::CC_STAT_TOP) / scale;
      const double w = stats.at<int>(i, cv::CC_STAT_WIDTH) / scale, h = stats.at<int>(i, cv::CC_STAT_HEIGHT) / scale;
      if (w * scale < 3 || h * scale < 3) continue;  // too small in the network's input
      out.push_back({Box::from_xyxy({x, y, x + w, y + h}), 0, 0.9});
    }
    return out;
  }
};

/// A 3840 x 2160 frame with 200 cars of 18 x 9 px (white on black).
cv::Mat frame_4k() {
  cv::Mat img(2160, 3840, CV_8UC3, cv::Scalar::all(0));
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const int x = static_cast<int>(rng.uniform(10, 3800)), y = static_cast<int>(rng.uniform(10, 2140));
    cv::rectangle(img, cv::Point(x, y), cv::Point(x + 17, y + 8), cv::Scalar::all(255), cv::FILLED);
  }
  return img;
}

void BM_Unsliced(benchmark::State& state) {
  const cv::Mat f = frame_4k();
  FixedInputDetector d;
  std::size_t n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(n = d.detect(f, 0).size());
  state.counters["detections"] = static_cast<double>(n);
  state.counters["calls"] = 1;
}
BENCHMARK(BM_Unsliced)->Unit(benchmark::kMillisecond);

/// Sliced at 640 px, overlap 0.2, with the full-frame pass (SAHI's defaults); arg 0 = NMM, 1 = NMS.
void BM_Sliced(benchmark::State& state) {
  const cv::Mat f = frame_4k();
  SlicedDetector<FixedInputDetector> d(
      FixedInputDetector{},
      {.slice_size = 640, .overlap = 0.2, .merge = state.range(0) == 0 ? SliceMerge::nmm : SliceMerge::nms});
  std::size_t n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(n = d.detect(f, 0).size());
  state.counters["detections"] = static_cast<double>(n);
  state.counters["calls"] = static_cast<double>(d.last_tiles() + 1);
}
BENCHMARK(BM_Sliced)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
