// SPDX-License-Identifier: MIT
/// @file The campaign trial's warp and grey conversion on a 4K Songdo scene, one thread:
/// cv::warpPerspective + cv::cvtColor(BGR2GRAY) (the baseline) against campaign/warp_grey.hpp's
/// one-pass `warp_perspective_grey` (portable and AVX-512 paths, the same bytes) over the
/// campaign's draws (seed 0); and the whole trial image (photometric change + warp) as the runner
/// makes it, colour (cv::warpPerspective) against grey. Compare CPU ms of the same run.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <vector>

#include "campaign_fixture.hpp"
#include "geotrack/campaign/distortion.hpp"

namespace {

using namespace geotrack;
using namespace geotrack::campaign;

const cv::Mat& scene() { return bench::songdo_scene("00972.jpg"); }
const std::vector<DistortionDraw>& draws() { return bench::campaign_draws(); }

/// range(0): 0 cv::warpPerspective + cvtColor (baseline), 1 warp_perspective_grey portable, 2 AVX-512.
void BM_warp_grey(benchmark::State& state) {
  const cv::Mat& img = scene();
  if (img.empty()) return state.SkipWithError("songdo-scenes not found");
  const int impl = static_cast<int>(state.range(0));
  if (impl == 2 && !is_supported(WarpGreyPath::avx512)) return state.SkipWithError("no AVX-512 on this CPU");
  WarpGreyScratch scratch;
  cv::Mat grey;
  std::size_t i = 0;
  for (auto _ : state) {
    const DistortionDraw& d = draws()[i++ % draws().size()];
    const Homography h = true_homography(d, img.cols, img.rows);
    if (impl == 0)
      cv::cvtColor(warp_image(img, h), grey, cv::COLOR_BGR2GRAY);
    else
      warp_perspective_grey(img, h, grey, scratch, impl == 1 ? WarpGreyPath::portable : WarpGreyPath::avx512);
    benchmark::DoNotOptimize(grey.data);
    benchmark::ClobberMemory();
  }
  state.SetLabel(impl == 0   ? "cv::warpPerspective + cvtColor (baseline)"
                 : impl == 1 ? "one pass, portable"
                             : "one pass, avx512");
}

/// The trial image the runner gives the registrars: range(0) 0 colour (cv::warpPerspective), 1 grey.
void BM_trial_image(benchmark::State& state) {
  const cv::Mat& img = scene();
  if (img.empty()) return state.SkipWithError("songdo-scenes not found");
  const TrialImage kind = state.range(0) == 0 ? TrialImage::colour : TrialImage::grey;
  TrialScratch scratch;
  (void)make_trial_image(img, draws()[0], kind, scratch);  // the photometric check once per process
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(make_trial_image(img, draws()[i++ % draws().size()], kind, scratch).data);
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(to_string(kind)));
}

}  // namespace

BENCHMARK(BM_warp_grey)
    ->ArgNames({"impl"})
    ->DenseRange(0, 2)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_trial_image)
    ->ArgNames({"grey"})
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK_MAIN();
