// SPDX-License-Identifier: MIT
/// @file The detector as the pipeline on a CPU: OnnxYoloDetector's own cost (letterbox + blob,
/// OpenCV's way and its own; decode + NMS) against OpenCV DNN's raw forward() of the same model in the same run, and a
/// whole `extract` (app::extract_video: decode, detect, register, track, post-process) against
/// the detector alone on the same frames with the same thread count, with the detection thread
/// ahead (PipelineOptions::detect_ahead = 1) and without (0).
///
/// Inputs (benchmarks/detection/detector_first.sh makes them): GEOTRACK_BENCH_MODEL, an ONNX
/// model (make_yolov8s_onnx.py: YOLOv8s's layers, random weights), GEOTRACK_BENCH_IMGSZ its input
/// size (default 1920), GEOTRACK_BENCH_VIDEO a synthetic 4K flight (geotrack synth),
/// GEOTRACK_BENCH_FRAMES frames of it to use (default 4), GEOTRACK_BENCH_THREADS
/// cv::setNumThreads (default: OpenCV's, one per core). Each benchmark runs once per repetition.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <cstdlib>
#include <string>

#include "geotrack/app/extract.hpp"
#include "geotrack/detection/onnx_yolo.hpp"
#include "geotrack/pipeline/ffmpeg_source.hpp"

using namespace geotrack;

namespace {

std::string env(const char* name, const char* fallback = "") {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? v : fallback;
}

struct Inputs {
  std::string model, video;
  int imgsz = 1920;
  int frames = 4;
  std::vector<cv::Mat> images;  ///< the video's first `frames` frames, BGR
  std::string missing;          ///< why the benchmarks cannot run ('' = they can)
};

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs i;
    i.model = env("GEOTRACK_BENCH_MODEL"), i.video = env("GEOTRACK_BENCH_VIDEO");
    i.imgsz = std::atoi(env("GEOTRACK_BENCH_IMGSZ", "1920").c_str());
    i.frames = std::atoi(env("GEOTRACK_BENCH_FRAMES", "4").c_str());
    if (const std::string t = env("GEOTRACK_BENCH_THREADS"); !t.empty()) cv::setNumThreads(std::atoi(t.c_str()));
    if (i.model.empty() || i.video.empty()) {
      i.missing = "set GEOTRACK_BENCH_MODEL and GEOTRACK_BENCH_VIDEO (benchmarks/detection/detector_first.sh)";
      return i;
    }
    pipeline::FfmpegVideoSource src(i.video);
    pipeline::VideoFrame f;
    while (static_cast<int>(i.images.size()) < i.frames && src.next(f)) i.images.push_back(f.image.clone());
    if (i.images.empty()) i.missing = "no frame decoded from " + i.video;
    return i;
  }();
  return in;
}

detection::OnnxYoloDetector::Options detector_options(const Inputs& in) {
  detection::OnnxYoloDetector::Options o;
  o.model = in.model, o.input_size = in.imgsz;
  return o;
}

#define GEOTRACK_BENCH_INPUTS(state)           \
  const Inputs& in = inputs();                 \
  if (!in.missing.empty()) {                   \
    (state).SkipWithError(in.missing.c_str()); \
    return;                                    \
  }

/// OpenCV DNN's forward() alone on a ready blob (the first frame, letterboxed).
void BM_RawForward(benchmark::State& state) {
  GEOTRACK_BENCH_INPUTS(state)
  cv::dnn::Net net = cv::dnn::readNetFromONNX(in.model);
  const detection::Letterbox lb =
      detection::compute_letterbox(in.images[0].cols, in.images[0].rows, in.imgsz, in.imgsz);
  const cv::Mat blob = cv::dnn::blobFromImage(detection::apply_letterbox(in.images[0], lb), 1.0 / 255.0, cv::Size(),
                                              cv::Scalar(), true, false, CV_32F);
  net.setInput(blob);
  (void)net.forward();  // warm: the first forward allocates
  for (auto _ : state) {
    net.setInput(blob);
    benchmark::DoNotOptimize(net.forward());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RawForward)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

/// OnnxYoloDetector::detect on the same frame: letterbox, blob, forward, decode, NMS.
void BM_Detect(benchmark::State& state) {
  GEOTRACK_BENCH_INPUTS(state)
  detection::OnnxYoloDetector d(detector_options(in));
  std::size_t n = d.detect(in.images[0], 0).size();  // warm
  for (auto _ : state) n = d.detect(in.images[0], 0).size();
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["detections"] = static_cast<double>(n);
}
BENCHMARK(BM_Detect)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

/// The backend's own work around forward(): letterbox + blob of a 4K frame, as OpenCV's
/// functions do it (apply_letterbox, then cv::dnn::blobFromImage).
void BM_Preprocess(benchmark::State& state) {
  GEOTRACK_BENCH_INPUTS(state)
  const cv::Mat& f = in.images[0];
  for (auto _ : state) {
    const detection::Letterbox lb = detection::compute_letterbox(f.cols, f.rows, in.imgsz, in.imgsz);
    benchmark::DoNotOptimize(cv::dnn::blobFromImage(detection::apply_letterbox(f, lb), 1.0 / 255.0, cv::Size(),
                                                    cv::Scalar(), true, false, CV_32F));
  }
}
BENCHMARK(BM_Preprocess)->Unit(benchmark::kMillisecond)->MinTime(0.5)->UseRealTime()->MeasureProcessCPUTime();

/// What OnnxYoloDetector::detect does instead for a BGR frame (the same floats): letterbox_blob,
/// one pass over the resized frame into the blob, rows on OpenCV's threads, buffers kept.
void BM_LetterboxBlob(benchmark::State& state) {
  GEOTRACK_BENCH_INPUTS(state)
  const cv::Mat& f = in.images[0];
  cv::Mat resized, blob;
  for (auto _ : state) {
    const detection::Letterbox lb = detection::compute_letterbox(f.cols, f.rows, in.imgsz, in.imgsz);
    detection::letterbox_blob(f, lb, resized, blob);
    benchmark::DoNotOptimize(blob.data);
  }
}
BENCHMARK(BM_LetterboxBlob)->Unit(benchmark::kMillisecond)->MinTime(0.5)->UseRealTime()->MeasureProcessCPUTime();

/// ... and decode + NMS of the model's output for that frame (candidates above 0.25, then NMS).
void BM_DecodeNms(benchmark::State& state) {
  GEOTRACK_BENCH_INPUTS(state)
  cv::dnn::Net net = cv::dnn::readNetFromONNX(in.model);
  const cv::Mat& f = in.images[0];
  const detection::Letterbox lb = detection::compute_letterbox(f.cols, f.rows, in.imgsz, in.imgsz);
  net.setInput(cv::dnn::blobFromImage(detection::apply_letterbox(f, lb), 1.0 / 255.0, cv::Size(), cv::Scalar(), true,
                                      false, CV_32F));
  const cv::Mat out = net.forward().clone();
  std::size_t cand = 0, kept = 0;
  for (auto _ : state) {
    const Detections c = detection::decode_yolov8(out, lb, f.cols, f.rows, 0.25);
    cand = c.size();
    kept = detection::nms(c, {.iou_threshold = 0.7, .max_detections = 300, .class_agnostic = true}).size();
  }
  state.counters["candidates"] = static_cast<double>(cand);
  state.counters["after_nms"] = static_cast<double>(kept);
}
BENCHMARK(BM_DecodeNms)->Unit(benchmark::kMillisecond)->MinTime(0.5)->UseRealTime();

/// The detector alone over the frames, as extract runs it: a fresh detector (model load and first
/// forward included), frame by frame.
void BM_DetectorAlone(benchmark::State& state) {
  GEOTRACK_BENCH_INPUTS(state)
  std::size_t dets = 0;
  for (auto _ : state) {
    detection::OnnxYoloDetector d(detector_options(in));
    for (std::size_t k = 0; k < in.images.size(); ++k)
      dets += d.detect(in.images[k], static_cast<FrameIndex>(k)).size();
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * in.images.size()), benchmark::Counter::kIsRate);
  state.counters["detections/frame"] =
      static_cast<double>(dets) / static_cast<double>(state.iterations() * in.images.size());
}
BENCHMARK(BM_DetectorAlone)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

/// The whole extract on the same frames (decode on the prefetch thread, one registration thread),
/// detect_ahead = the argument: 1 = the detection thread one frame ahead, 0 = the serial loop.
void BM_Extract(benchmark::State& state) {
  GEOTRACK_BENCH_INPUTS(state)
  app::PipelineConfig cfg;
  cfg.extraction.model = in.model;
  cfg.detection.imgsz = in.imgsz;
  cfg.processing.cut_frame_right = static_cast<FrameIndex>(in.images.size()) - 1;
  app::ExtractRunOptions run;
  run.registration_threads = 1, run.write_outputs = false;
  run.detect_ahead = static_cast<int>(state.range(0));
  app::ExtractResult r;
  for (auto _ : state) r = app::extract_video(in.video, cfg, {}, run);
  const double n = static_cast<double>(r.run.frames);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate);
  state.counters["detect_ms"] = r.run.ms.detect_ms / n;
  state.counters["detect_wait_ms"] = r.run.ms.detect_wait_ms / n;
  state.counters["register_ms"] = r.run.ms.register_ms / n;
  state.counters["track_ms"] = r.run.ms.track_ms / n;
  state.counters["detections/frame"] = static_cast<double>(r.run.detections) / n;
}
BENCHMARK(BM_Extract)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
