// SPDX-License-Identifier: MIT
/// @file Per-step cost of registering one 3840 x 2160 Songdo frame with the paper defaults and
/// ~200 mask boxes (scene 00972's 84 boxes plus synthetic ones): grey, mask, resize, detect,
/// match, fit, whole frame, set reference; and, side by side, the same OpenCV calls made directly
/// in the reference order (the baseline for geotrack's overhead). Threads: cv::setNumThreads(arg).
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "../../tests/registration/registration_scenes.hpp"
#include "geotrack/registration.hpp"

namespace {

using namespace geotrack;

struct Inputs {
  cv::Mat ref_image, cur_image;
  std::vector<Box> ref_boxes, cur_boxes;
  cv::Mat cur_grey, cur_mask, cur_small, cur_small_mask;
  features::Features ref_features, cur_features;
  std::vector<robust::Correspondence> corr;
  bool ok = false;
};

const Inputs& inputs() {
  static const std::unique_ptr<Inputs> in = [] {
    auto p = std::make_unique<Inputs>();
    const std::filesystem::path dir = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes";
    if (!std::filesystem::exists(dir / "00972.jpg")) return p;
    const test::Scene s = test::load_scene(dir, "00972");
    p->ref_image = s.image;
    p->ref_boxes = s.boxes;
    Rng rng(42);
    while (p->ref_boxes.size() < 199)  // synthetic vehicle-sized boxes up to the reference's 199
      p->ref_boxes.push_back({rng.uniform(0, 3840), rng.uniform(0, 2160), rng.uniform(40, 120), rng.uniform(20, 60)});
    test::Scene with_all{s.image, p->ref_boxes};
    Rng wr(0);
    const test::Warp w = test::make_warp(with_all, test::random_homography(wr, 3840, 2160));
    p->cur_image = w.image;
    p->cur_boxes = w.boxes;
    cv::cvtColor(p->cur_image, p->cur_grey, cv::COLOR_BGR2GRAY);
    registration::exclusion_mask(p->cur_grey.size(), p->cur_boxes, 0.15, p->cur_mask);
    cv::resize(p->cur_grey, p->cur_small, cv::Size(), 0.5, 0.5, cv::INTER_LINEAR);
    cv::resize(p->cur_mask, p->cur_small_mask, cv::Size(), 0.5, 0.5, cv::INTER_LINEAR);
    registration::PaperRegistrar reg;
    (void)reg.set_reference(p->ref_image, p->ref_boxes);
    p->ref_features = reg.reference()->features;
    registration::RegistrationTrace t;
    const auto rep = reg.register_frame(p->cur_image, p->cur_boxes, &t);
    p->cur_features = t.current;
    p->corr = t.correspondences;
    p->ok = rep.ok();
    std::printf("inputs: %zu ref boxes, %zu cur boxes, %zu/%zu keypoints, %zu matches, %zu inliers\n",
                p->ref_boxes.size(), p->cur_boxes.size(), rep.keypoints_ref, rep.keypoints_cur, rep.good_matches,
                rep.inliers);
    return p;
  }();
  return *in;
}

bool setup(benchmark::State& state) {
  if (!inputs().ok) {
    state.SkipWithError("songdo-scenes/00972.jpg not found (set GEOTRACK_DATA_DIR)");
    return false;
  }
  cv::setNumThreads(static_cast<int>(state.range(0)));
  return true;
}

void BM_Grey(benchmark::State& state) {
  if (!setup(state)) return;
  cv::Mat grey;
  for (auto _ : state) cv::cvtColor(inputs().cur_image, grey, cv::COLOR_BGR2GRAY);
}
void BM_Mask(benchmark::State& state) {
  if (!setup(state)) return;
  cv::Mat mask;
  for (auto _ : state) registration::exclusion_mask(inputs().cur_grey.size(), inputs().cur_boxes, 0.15, mask);
}
void BM_Resize(benchmark::State& state) {
  if (!setup(state)) return;
  cv::Mat g, m;
  for (auto _ : state) {
    cv::resize(inputs().cur_grey, g, cv::Size(), 0.5, 0.5, cv::INTER_LINEAR);
    cv::resize(inputs().cur_mask, m, cv::Size(), 0.5, 0.5, cv::INTER_LINEAR);
  }
}
void BM_Detect(benchmark::State& state) {
  if (!setup(state)) return;
  features::Orb orb;
  for (auto _ : state)
    benchmark::DoNotOptimize(orb.detect_and_compute(inputs().cur_small, inputs().cur_small_mask, 2000));
}
void BM_Match(benchmark::State& state) {
  if (!setup(state)) return;
  matching::BruteForceMatcher bf;
  for (auto _ : state)
    benchmark::DoNotOptimize(matching::select_matches(bf, inputs().ref_features, inputs().cur_features, {}));
}
void BM_Fit(benchmark::State& state) {
  if (!setup(state)) return;
  const robust::OpenCvFitter fitter;
  for (auto _ : state) benchmark::DoNotOptimize(fitter.fit(inputs().corr));
}
void BM_WholeFrame(benchmark::State& state) {
  if (!setup(state)) return;
  registration::PaperRegistrar reg;
  (void)reg.set_reference(inputs().ref_image, inputs().ref_boxes);
  for (auto _ : state) benchmark::DoNotOptimize(reg.register_frame(inputs().cur_image, inputs().cur_boxes));
}
void BM_SetReference(benchmark::State& state) {
  if (!setup(state)) return;
  registration::PaperRegistrar reg;
  for (auto _ : state) benchmark::DoNotOptimize(reg.set_reference(inputs().ref_image, inputs().ref_boxes));
}

/// Baseline: the reference's OpenCV calls made directly (the parity test's sequence).
void BM_ReferenceSequenceBaseline(benchmark::State& state) {
  if (!setup(state)) return;
  const Inputs& in = inputs();
  std::vector<cv::Point2f> ref_pts;
  for (const auto& kp : in.ref_features.keypoints) ref_pts.push_back(kp.pt);
  for (auto _ : state) {
    cv::Mat grey, g, m, desc, inl;
    cv::cvtColor(in.cur_image, grey, cv::COLOR_BGR2GRAY);
    cv::Mat mask(grey.size(), CV_8UC1, cv::Scalar(255));
    for (const Box& b : in.cur_boxes) {
      const double w = b.w * 1.15, h = b.h * 1.15;
      const int x1 = std::max(0, static_cast<int>(b.cx - w / 2)),
                x2 = std::min(grey.cols, static_cast<int>(b.cx + w / 2));
      const int y1 = std::max(0, static_cast<int>(b.cy - h / 2)),
                y2 = std::min(grey.rows, static_cast<int>(b.cy + h / 2));
      if (x1 < x2 && y1 < y2) mask(cv::Range(y1, y2), cv::Range(x1, x2)).setTo(0);
    }
    cv::resize(grey, g, cv::Size(), 0.5, 0.5, cv::INTER_LINEAR);
    cv::resize(mask, m, cv::Size(), 0.5, 0.5, cv::INTER_LINEAR);
    std::vector<cv::KeyPoint> kps;
    cv::ORB::create(2000)->detectAndCompute(g, m, kps, desc);
    std::vector<std::vector<cv::DMatch>> knn;
    cv::BFMatcher(cv::NORM_HAMMING).knnMatch(in.ref_features.descriptors, desc, knn, 2);
    std::vector<cv::Point2f> src, dst;
    for (const auto& mn : knn)
      if (mn.size() == 2 && mn[0].distance < 0.9 * mn[1].distance) {
        src.emplace_back(kps[static_cast<std::size_t>(mn[0].trainIdx)].pt * 2.0f);
        dst.push_back(ref_pts[static_cast<std::size_t>(mn[0].queryIdx)]);
      }
    benchmark::DoNotOptimize(cv::findHomography(src, dst, cv::USAC_MAGSAC, 2.0, inl, 5000, 0.999999));
  }
}

#define GEOTRACK_STEP(fn)             \
  BENCHMARK(fn)                       \
      ->ArgName("threads")            \
      ->Arg(2)                        \
      ->Arg(1)                        \
      ->Unit(benchmark::kMillisecond) \
      ->UseRealTime()                 \
      ->MeasureProcessCPUTime()
GEOTRACK_STEP(BM_Grey);
GEOTRACK_STEP(BM_Mask);
GEOTRACK_STEP(BM_Resize);
GEOTRACK_STEP(BM_Detect);
GEOTRACK_STEP(BM_Match);
GEOTRACK_STEP(BM_Fit);
GEOTRACK_STEP(BM_WholeFrame);
GEOTRACK_STEP(BM_ReferenceSequenceBaseline);
GEOTRACK_STEP(BM_SetReference);

}  // namespace

BENCHMARK_MAIN();
