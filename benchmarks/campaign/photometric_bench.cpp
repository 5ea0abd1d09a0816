// SPDX-License-Identifier: MIT
/// @file The campaign's photometric change on a 4K Songdo scene, one thread: the plain OpenCV
/// chain (`detail::apply_photometric_reference`, the baseline) against the strips of
/// campaign/photometric.hpp (portable and AVX-512 paths), per blur kernel and over the campaign's
/// mix of draws (k = 1 / 3 / 5 in 40 / 40 / 20 %). Compare CPU ms of the same run.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <vector>

#include "campaign_fixture.hpp"
#include "geotrack/campaign/distortion.hpp"
#include "geotrack/campaign/photometric.hpp"

namespace {

using namespace geotrack;
using namespace geotrack::campaign;

const cv::Mat& scene() { return bench::songdo_scene("00003.jpg"); }
const std::vector<DistortionDraw>& draws() { return bench::campaign_draws(); }

/// range(0): blur kernel (1, 3, 5) or 0 for the drawn mix; range(1): 0 reference (baseline),
/// 1 portable (cv::cvtColor on strips), 2 AVX-512 (one-pass colour stage), 3 AVX-512 with cv::cvtColor on strips.
void BM_photometric(benchmark::State& state) {
  const cv::Mat& img = scene();
  if (img.empty()) {
    state.SkipWithError("songdo-scenes not found");
    return;
  }
  const int k = static_cast<int>(state.range(0));
  const int impl = static_cast<int>(state.range(1));
  if (impl >= 2 && !is_supported(PhotometricPath::avx512)) {
    state.SkipWithError("no AVX-512 VBMI on this CPU");
    return;
  }
  PhotometricScratch scratch;
  scratch.options.path = impl >= 2 ? PhotometricPath::avx512 : PhotometricPath::portable;
  scratch.options.hsv = impl == 3 ? HsvMode::opencv : HsvMode::automatic;
  cv::Mat out;
  if (impl > 0)
    (void)apply_photometric_into(img, photometric_change(draws()[0]), out, scratch);  // once-per-process check
  std::size_t i = 0;
  for (auto _ : state) {
    PhotometricChange p = photometric_change(draws()[i++ % draws().size()]);
    if (k > 0) p.blur_kernel = k;
    if (impl == 0) {
      out = campaign::detail::apply_photometric_reference(img, p);
    } else {
      benchmark::DoNotOptimize(apply_photometric_into(img, p, out, scratch));
    }
    benchmark::DoNotOptimize(out.data);
    benchmark::ClobberMemory();
  }
  state.counters["fallbacks"] = static_cast<double>(scratch.fallbacks);
  state.SetLabel(impl == 0   ? "opencv chain (baseline)"
                 : impl == 1 ? "strips portable"
                 : impl == 2 ? "strips avx512"
                             : "strips avx512, cvtColor");
}

}  // namespace

BENCHMARK(BM_photometric)
    ->ArgNames({"k", "impl"})
    ->ArgsProduct({{0, 1, 3, 5}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK_MAIN();
