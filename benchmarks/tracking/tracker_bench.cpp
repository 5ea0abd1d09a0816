// SPDX-License-Identifier: MIT
/// @file Tracker-only time per frame (no GMC) at 50, 130 and 300 objects (synthetic scene) and on
/// the geo-trax sample (real, 127-136 vehicles); the sparse per-component assignment against the
/// dense extended LAPJV; and the camera-motion-compensation cost per 4K frame for each policy.
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <map>
#include <vector>

#include "geotrack/core/rng.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/tracking.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"

namespace {
using namespace geotrack;

std::filesystem::path data(const char* rel) { return std::filesystem::path(GEOTRACK_DATA_DIR) / rel; }

/// N vehicles moving at constant velocity over a 4K frame, detected with noise, 5% missed,
/// scores in [0.3, 0.95]; `frames` frames.
std::vector<Detections> synthetic(int n, int frames) {
  Rng rng(static_cast<std::uint32_t>(n));
  struct Obj {
    double x, y, vx, vy, w, h;
  };
  std::vector<Obj> objs(static_cast<std::size_t>(n));
  for (auto& o : objs)
    o = {rng.uniform(100, 3740), rng.uniform(100, 2060), rng.uniform(-8, 8),
         rng.uniform(-8, 8),     rng.uniform(40, 100),   rng.uniform(20, 45)};
  std::vector<Detections> out(static_cast<std::size_t>(frames));
  for (auto& f : out) {
    for (auto& o : objs) {
      o.x += o.vx, o.y += o.vy;
      if (o.x < 50 || o.x > 3790) o.vx = -o.vx;
      if (o.y < 50 || o.y > 2110) o.vy = -o.vy;
      if (rng.uniform(0, 1) < 0.05) continue;
      f.push_back({Box{o.x + rng.standard_normal(), o.y + rng.standard_normal(),
                       o.w * (1 + 0.02 * rng.standard_normal()), o.h * (1 + 0.02 * rng.standard_normal())},
                   0, rng.uniform(0.3, 0.95)});
    }
  }
  return out;
}

const std::vector<Detections>& geotrax_frames() {
  static const std::vector<Detections> frames = [] {
    std::vector<Detections> out;
    const auto p = data("geotrax-U/results-full/U_video_cut.txt");
    if (!std::filesystem::exists(p)) return out;
    io::LineReader in(p);
    std::map<FrameIndex, Detections> m;
    std::string_view line;
    while (in.next(line)) {
      const auto f = io::split_fields(line);
      if (f.size() < 12) continue;
      m[io::parse_int(f[0], {})].push_back({Box{io::parse_double(f[2], {}), io::parse_double(f[3], {}),
                                                io::parse_double(f[4], {}), io::parse_double(f[5], {})},
                                            static_cast<ClassId>(io::parse_int(f[10], {})),
                                            io::parse_double(f[11], {})});
    }
    for (auto& [k, d] : m) out.push_back(std::move(d));
    return out;
  }();
  return frames;
}

template <class T>
void run_sequence(benchmark::State& state, const std::vector<Detections>& frames) {
  if (frames.empty()) {
    state.SkipWithError("data not found");
    return;
  }
  std::size_t rows = 0;
  for (auto _ : state) {
    T t;
    for (const auto& d : frames) rows += t.update(d).size();
  }
  benchmark::DoNotOptimize(rows);
  const double n = static_cast<double>(state.iterations()) * static_cast<double>(frames.size());
  state.counters["time_per_frame"] = benchmark::Counter(n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  double dets = 0;
  for (const auto& d : frames) dets += static_cast<double>(d.size());
  state.counters["objects"] = dets / static_cast<double>(frames.size());
}

template <class T>
void BM_Synthetic(benchmark::State& state) {
  static std::map<int, std::vector<Detections>> cache;
  const int n = static_cast<int>(state.range(0));
  if (!cache.count(n)) cache[n] = synthetic(n, 150);
  run_sequence<T>(state, cache[n]);
}
BENCHMARK_TEMPLATE(BM_Synthetic, tracking::BotSort<>)
    ->Name("BoTSORT/synthetic")
    ->Arg(50)
    ->Arg(130)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Synthetic, tracking::ByteTrack)
    ->Name("ByteTrack/synthetic")
    ->Arg(50)
    ->Arg(130)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);

template <class T>
void BM_Geotrax(benchmark::State& state) {
  run_sequence<T>(state, geotrax_frames());
}
BENCHMARK_TEMPLATE(BM_Geotrax, tracking::BotSort<>)
    ->Name("BoTSORT/geotrax_sample_150_frames")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Geotrax, tracking::ByteTrack)
    ->Name("ByteTrack/geotrax_sample_150_frames")
    ->Unit(benchmark::kMillisecond);

/// The first association's problem on the geo-trax sample: fused costs of 130 tracks x 130 dets.
struct CostProblem {
  int rows = 0, cols = 0;
  std::vector<float> dense;
  std::vector<tracking::Edge> edges;
};
const CostProblem& sample_costs() {
  static const CostProblem p = [] {
    CostProblem c;
    const auto& f = geotrax_frames();
    if (f.size() < 2) return c;
    const Detections& a = f[0];
    const Detections& b = f[1];
    c.rows = static_cast<int>(a.size()), c.cols = static_cast<int>(b.size());
    c.dense.assign(a.size() * b.size(), 1.0f);
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t j = 0; j < b.size(); ++j) {
        const double v = 1.0 - iou(a[i].box, b[j].box) * b[j].score;
        c.dense[i * b.size() + j] = static_cast<float>(v);
        if (v < 0.8) c.edges.push_back({static_cast<int>(i), static_cast<int>(j), v});
      }
    return c;
  }();
  return p;
}
void BM_AssignDenseExtended(benchmark::State& state) {
  const CostProblem& c = sample_costs();
  for (auto _ : state) benchmark::DoNotOptimize(tracking::lapjv_extended<float>(c.dense, c.rows, c.cols, 0.8));
}
BENCHMARK(BM_AssignDenseExtended)->Name("assignment/dense_extended_lapjv_130x130")->Unit(benchmark::kMicrosecond);
void BM_AssignSparse(benchmark::State& state) {
  const CostProblem& c = sample_costs();
  tracking::SparseAssigner s;
  tracking::MatchResult r;
  for (auto _ : state) {
    s.solve(c.rows, c.cols, c.edges, 0.8, r);
    benchmark::DoNotOptimize(r.matches.data());
  }
}
BENCHMARK(BM_AssignSparse)->Name("assignment/sparse_components_130x130")->Unit(benchmark::kMicrosecond);

// ---- GMC cost per 4K frame.
const std::vector<cv::Mat>& frames_4k() {
  static const std::vector<cv::Mat> f = [] {
    std::vector<cv::Mat> out;
    const cv::Mat img = cv::imread(data("songdo-scenes/00003.jpg").string(), cv::IMREAD_COLOR);
    if (img.empty()) return out;
    cv::Mat shifted;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0.0005, 3.0, -0.0005, 1, -2.0);
    cv::warpAffine(img, shifted, m, img.size());
    out = {img, shifted};
    return out;
  }();
  return f;
}
void BM_GmcSparseOptFlow(benchmark::State& state) {
  const auto& f = frames_4k();
  if (f.empty()) return state.SkipWithError("songdo-scenes/00003.jpg not found");
  tracking::SparseOptFlowGmc g;
  (void)g.estimate(f[0]);
  std::size_t i = 1;
  for (auto _ : state) benchmark::DoNotOptimize(g.estimate(f[i++ % 2]));
  state.SetLabel(std::to_string(f[0].cols) + "x" + std::to_string(f[0].rows));
}
BENCHMARK(BM_GmcSparseOptFlow)->Name("gmc/sparse_optical_flow_4k")->Unit(benchmark::kMillisecond);
void BM_GmcRegistrar(benchmark::State& state) {
  std::vector<Homography> hs(150);
  for (std::size_t k = 0; k < hs.size(); ++k) {
    hs[k] = Homography::Identity();
    hs[k](0, 2) = -1.5 * static_cast<double>(k), hs[k](0, 1) = 1e-5 * static_cast<double>(k), hs[k](2, 0) = 1e-9;
  }
  tracking::RegistrarGmc g;
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(g.estimate(hs[i++ % hs.size()]));
}
BENCHMARK(BM_GmcRegistrar)->Name("gmc/registrar_from_homography")->Unit(benchmark::kMicrosecond);
void BM_GmcExternal(benchmark::State& state) {
  std::map<FrameIndex, tracking::Affine2> w;
  for (FrameIndex k = 0; k < 150; ++k) w[k] = tracking::identity_warp();
  tracking::ExternalWarps g(w);
  FrameIndex i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(g.estimate(i++ % 150));
}
BENCHMARK(BM_GmcExternal)->Name("gmc/external_warps_lookup")->Unit(benchmark::kMicrosecond);
void BM_GmcNone(benchmark::State& state) {
  tracking::NoGmc g;
  for (auto _ : state) benchmark::DoNotOptimize(g.estimate({}));
}
BENCHMARK(BM_GmcNone)->Name("gmc/none")->Unit(benchmark::kMicrosecond);
/// BoT-SORT on the sample with a non-identity warp every frame: the cost of applying the warp.
void BM_BotSortWithWarp(benchmark::State& state) {
  const auto& frames = geotrax_frames();
  if (frames.empty()) return state.SkipWithError("data not found");
  tracking::Affine2 w = tracking::identity_warp();
  w(0, 2) = 0.01;
  for (auto _ : state) {
    tracking::BotSort<> t;
    for (const auto& d : frames) benchmark::DoNotOptimize(t.update(d, w).size());
  }
  const double n = static_cast<double>(state.iterations()) * static_cast<double>(frames.size());
  state.counters["time_per_frame"] = benchmark::Counter(n, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_BotSortWithWarp)->Name("BoTSORT/geotrax_sample_with_warp_applied")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
