// SPDX-License-Identifier: MIT
/// @file Georegistration tables (paper §3.5.3): the cut-out resolution table on a Songdo scene
/// against rescaled, rotated cut-outs of itself (GCPs derived from the known transform with 0.5 px
/// noise), and the graffiti pair's corner error over ratio x threshold x robust method. Each case
/// runs once (registrations take seconds); accuracy and memory are reported as counters.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <string>

#include "geotrack/core/homography.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/metrics/gcp.hpp"
#include "geotrack/registration/georegistration.hpp"
#include "geotrack/robust/fitter.hpp"

namespace {

using namespace geotrack;
const std::string kOpencvData = "/usr/share/doc/opencv-doc/examples/data/";

struct CutoutPair {
  cv::Mat scene, cutout;
  std::vector<metrics::Gcp> gcps;
};

/// The scene warped by a 10-degree rotation and scale `w / 3840 * 1.05` into a cut-out of width w
/// (16:10), i.e. an orthophoto cut-out of finer or coarser resolution than the frame.
CutoutPair make_pair(int width) {
  CutoutPair p;
  p.scene = cv::imread(std::string(GEOTRACK_DATA_DIR) + "/songdo-scenes/00003.jpg");
  if (p.scene.empty()) return p;
  const double s = width / 3840.0 * 0.9;
  const cv::Size out(width, width * 10 / 16);
  cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(p.scene.cols / 2.0f, p.scene.rows / 2.0f), 10.0, s);
  m.at<double>(0, 2) += out.width / 2.0 - p.scene.cols / 2.0;
  m.at<double>(1, 2) += out.height / 2.0 - p.scene.rows / 2.0;
  cv::warpAffine(p.scene, p.cutout, m, out, s < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
  Homography h = Homography::Identity();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) h(i, j) = m.at<double>(i, j);
  Rng rng(7);
  for (int i = 0; i < 40; ++i) {
    const Vec2 q(rng.uniform(200, 3640), rng.uniform(200, 1960));
    p.gcps.push_back({q, apply(h, q).point + Vec2(rng.normal(0, 0.5), rng.normal(0, 0.5)) * s});
  }
  return p;
}

/// Cut-out resolution table: register the 3840 x 2160 scene to a cut-out of width 2000 ... 8000,
/// built at that resolution (the registration then measures what the cut-out's detail gives).
void BM_CutoutResolution(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const auto p = make_pair(width);
  if (p.scene.empty()) {
    state.SkipWithError("songdo-scenes/00003.jpg not found");
    return;
  }
  registration::Georegistrar<> g({.max_features = 20000, .tile_px = 4096});
  registration::GeoregistrationReport rep;
  for (auto _ : state) rep = g.register_pair(p.scene, p.cutout);
  const auto e = rep.ok() ? metrics::gcp_error(rep.dst_from_src, p.gcps) : metrics::GcpError{rep.status};
  state.counters["inliers"] = static_cast<double>(rep.inliers);
  state.counters["gcp_mean_px"] = e.mean_px;
  state.counters["gcp_sd_px"] = e.sd_px;
  // In frame pixels (the cut-out's pixel is 1/s frame pixels): comparable across widths.
  state.counters["gcp_mean_frame_px"] = e.mean_px / (width / 3840.0 * 0.9);
  state.counters["peak_rss_mib"] = rep.peak_rss_mib;
}
BENCHMARK(BM_CutoutResolution)->DenseRange(2000, 8000, 1000)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

/// Graffiti 1 -> 3: corner error against H1to3p over ratio x threshold x robust policy (OpenCV
/// method codes, and 0 = geotrack's MAGSAC++).
void BM_GraffitiSettings(benchmark::State& state) {
  const cv::Mat a = cv::imread(kOpencvData + "graf1.png"), b = cv::imread(kOpencvData + "graf3.png");
  cv::FileStorage fs(kOpencvData + "H1to3p.xml", cv::FileStorage::READ);
  cv::Mat hm;
  if (fs.isOpened()) fs.getFirstTopLevelNode() >> hm;
  if (a.empty() || b.empty() || hm.rows != 3) {
    state.SkipWithError("opencv-doc graffiti data not found");
    return;
  }
  Homography truth;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) truth(i, j) = hm.at<double>(i, j);
  registration::GeoregistrationOptions o;
  o.ratio = static_cast<double>(state.range(0)) / 100.0;
  o.fitter.threshold_px = static_cast<double>(state.range(1));
  registration::GeoregistrationReport rep;
  if (state.range(2) == 0) {  // geotrack's own MAGSAC++ (robust::Fitter), same threshold
    robust::Fitter::Options fo;
    fo.threshold_px = o.fitter.threshold_px;
    fo.ransac.confidence = o.fitter.confidence;
    fo.ransac.max_iterations = static_cast<std::size_t>(o.fitter.max_iterations);
    registration::Georegistrar<features::RootSift, matching::BruteForceMatcher, robust::Fitter> g(
        o, features::RootSift(), matching::BruteForceMatcher(), robust::Fitter(fo));
    for (auto _ : state) rep = g.register_pair(a, b);
  } else {
    o.fitter.method = static_cast<int>(state.range(2));
    registration::Georegistrar<> g(o);
    for (auto _ : state) rep = g.register_pair(a, b);
  }
  double err = -1;
  if (rep.ok()) {
    err = 0;
    for (const Vec2& c : {Vec2(0, 0), Vec2(a.cols, 0), Vec2(a.cols, a.rows), Vec2(0, a.rows)})
      err += (apply(rep.dst_from_src, c).point - apply(truth, c).point).norm() / 4;
  }
  state.counters["corner_error_px"] = err;
  state.counters["inliers"] = static_cast<double>(rep.inliers);
}
BENCHMARK(BM_GraffitiSettings)
    ->ArgsProduct({{55, 60, 70, 80, 90}, {1, 2, 3}, {38, 8, 32, 0}})
    ->ArgNames({"ratio_pct", "threshold_px", "method"})  // method 0 = geotrack's MAGSAC++
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
