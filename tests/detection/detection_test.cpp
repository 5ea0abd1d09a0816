// SPDX-License-Identifier: MIT
/// @file Tests of the detection stage: NMS against brute force, letterbox geometry, the replay
/// detector on real files, the ObjectDetector contract, and the ONNX backend on tiny known models.
#include <doctest/doctest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <tuple>

#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geotrack/detection.hpp"
#include "geotrack/io/yolo.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::detection;

namespace {

/// Brute-force NMS reference: repeatedly take the highest-scoring remaining box (lowest index on
/// ties), drop every remaining box of the same group overlapping it by more than t.
std::vector<std::size_t> brute_nms(const std::vector<Box>& b, const std::vector<double>& s, double t,
                                   const std::vector<ClassId>& g) {
  std::vector<bool> alive(b.size(), true);
  std::vector<std::size_t> keep;
  while (true) {
    std::size_t best = b.size();
    for (std::size_t i = 0; i < b.size(); ++i)
      if (alive[i] && (best == b.size() || s[i] > s[best])) best = i;
    if (best == b.size()) break;
    keep.push_back(best);
    alive[best] = false;
    for (std::size_t i = 0; i < b.size(); ++i)
      if (alive[i] && (g.empty() || g[i] == g[best]) && iou(b[i], b[best]) > t) alive[i] = false;
  }
  return keep;
}

/// A minimal hand-written conforming detector (the docs' example in concepts.hpp).
struct ConstantDetector {
  Detections dets;
  Detections detect(const cv::Mat&, FrameIndex) { return dets; }
};
struct NotADetector {
  int detect(int) { return 0; }
};

}  // namespace

static_assert(ObjectDetector<ConstantDetector>);
static_assert(!ObjectDetector<NotADetector>);
static_assert(!ObjectDetector<int>);
static_assert(std::is_same_v<options_of_t<ConstantDetector>, NoOptions>);
static_assert(std::is_same_v<options_of_t<ReplayDetector>, ReplayDetector::Options>);

TEST_CASE("nms: greedy NMS equals brute force on random boxes agnostic and per class") {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> pos(0, 200), size(5, 60), score(0, 1);
  std::uniform_int_distribution<int> cls(0, 3);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = trial % 10 == 0 ? 0 : 1 + trial * 3;
    std::vector<Box> boxes;
    std::vector<double> scores;
    std::vector<ClassId> classes;
    for (int i = 0; i < n; ++i) {
      boxes.push_back({pos(gen), pos(gen), size(gen), size(gen)});
      scores.push_back(std::round(score(gen) * 20) / 20);  // many ties
      classes.push_back(cls(gen));
    }
    for (const double t : {0.3, 0.5, 0.7}) {
      CAPTURE(trial);
      CAPTURE(t);
      CHECK(nms_indices(boxes, scores, t) == brute_nms(boxes, scores, t, {}));
      CHECK(nms_indices(boxes, scores, t, 0, classes) == brute_nms(boxes, scores, t, classes));
      auto capped = brute_nms(boxes, scores, t, {});
      if (capped.size() > 3) capped.resize(3);
      CHECK(nms_indices(boxes, scores, t, 3) == capped);
    }
  }
}

TEST_CASE("nms: class-agnostic suppresses across classes and per-class does not") {
  const Detections d = {{{10, 10, 10, 10}, 0, 0.9}, {{11, 10, 10, 10}, 1, 0.8}, {{50, 50, 4, 4}, 2, 0.1}};
  const auto a = nms_class_agnostic(d, 0.7);
  REQUIRE(a.size() == 2);
  CHECK(a[0] == d[0]);
  CHECK(a[1] == d[2]);
  CHECK(nms_per_class(d, 0.7).size() == 3);
  // IoU exactly at the threshold is kept (strict >): IoU of these two is 0.5.
  const Detections e = {{{10, 10, 10, 10}, 0, 0.9}, {{10, 10 + 10.0 / 3, 10, 10}, 0, 0.8}};
  CHECK(iou(e[0].box, e[1].box) == doctest::Approx(0.5));
  CHECK(nms_class_agnostic(e, 0.5 + 1e-12).size() == 2);
  CHECK(nms_class_agnostic(e, 0.49).size() == 1);
  // Degenerate input: empty, NaN boxes and zero-area boxes are dropped.
  CHECK(nms_class_agnostic({}, 0.7).empty());
  const Detections bad = {{{NAN, 1, 1, 1}, 0, 0.9}, {{1, 1, 0, 5}, 0, 0.8}, {{1, 1, 2, 2}, 0, 0.7}};
  REQUIRE(nms_class_agnostic(bad, 0.7).size() == 1);
  CHECK(nms(bad, {.iou_threshold = 0.7}).front().score == 0.7);
  CHECK_THROWS_AS(validate(NmsOptions{.iou_threshold = 1.5}), Error);
}

TEST_CASE("letterbox: 4K into 1920 and portrait frames round-trip boxes") {
  const auto l = compute_letterbox(3840, 2160, 1920, 1920);
  CHECK(l.scale == 0.5);
  CHECK(l.resized_w == 1920);
  CHECK(l.resized_h == 1080);
  CHECK(l.pad_top == 420);
  CHECK(l.pad_bottom == 420);
  CHECK(l.pad_left == 0);
  const auto p = compute_letterbox(100, 201, 64, 64);  // odd padding: extra pixel right
  CHECK(p.resized_h == 64);
  CHECK(p.resized_w == 32);
  CHECK(p.pad_left + p.pad_right == 32);
  const auto q = compute_letterbox(101, 50, 64, 64);
  CHECK(q.pad_top + q.pad_bottom + q.resized_h == 64);
  CHECK(q.pad_bottom - q.pad_top >= 0);
  const Box b{123.5, 77.25, 10, 4};
  const Box r = l.to_frame(l.to_input(b));
  CHECK(r.cx == doctest::Approx(b.cx));
  CHECK(r.cy == doctest::Approx(b.cy));
  CHECK(r.w == doctest::Approx(b.w));
  cv::Mat img(201, 100, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat out = apply_letterbox(img, p);
  CHECK(out.cols == 64);
  CHECK(out.rows == 64);
  CHECK(out.at<cv::Vec3b>(10, 0) == cv::Vec3b(114, 114, 114));
  CHECK(out.at<cv::Vec3b>(10, 32) == cv::Vec3b(1, 2, 3));
  // A sub-matrix of the input size is padded with the value, not its parent's pixels.
  const cv::Mat parent(80, 64, CV_8UC3, cv::Scalar(9, 9, 9));
  const cv::Mat tile = apply_letterbox(parent(cv::Rect(0, 10, 64, 40)), compute_letterbox(64, 40, 64, 64));
  CHECK(tile.at<cv::Vec3b>(0, 0) == cv::Vec3b(114, 114, 114));
  CHECK(tile.at<cv::Vec3b>(63, 63) == cv::Vec3b(114, 114, 114));
  CHECK(tile.at<cv::Vec3b>(32, 32) == cv::Vec3b(9, 9, 9));
  CHECK_THROWS_AS((void)compute_letterbox(0, 10, 64, 64), Error);
}

TEST_CASE("letterbox: letterbox_blob gives blobFromImage's floats bit for bit") {
  cv::RNG rng(7);
  cv::Mat resized, blob;  // reused across sizes, as the detector does
  const std::vector<std::tuple<int, int, int, int>> cases = {{3840, 2160, 1920, 1920}, {1006, 566, 640, 640},
                                                             {100, 201, 64, 64},       {101, 50, 64, 64},
                                                             {64, 64, 64, 64},  // no resize
                                                             {3, 1, 32, 32},           {1920, 1080, 1920, 1920}};
  for (const auto& [w, h, iw, ih] : cases) {
    CAPTURE(w);
    CAPTURE(h);
    cv::Mat parent(h + 6, w + 10, CV_8UC3);
    rng.fill(parent, cv::RNG::UNIFORM, 0, 256);
    const cv::Mat img = parent(cv::Rect(3, 2, w, h));  // a sub-matrix: rows not contiguous
    const Letterbox l = compute_letterbox(w, h, iw, ih);
    for (const cv::Scalar& pad : {cv::Scalar(114, 114, 114), cv::Scalar(0, 127.6, 300)}) {
      letterbox_blob(img, l, resized, blob, pad);
      const cv::Mat want = cv::dnn::blobFromImage(apply_letterbox(img, l, pad), 1.0 / 255.0, cv::Size(), cv::Scalar(),
                                                  true, false, CV_32F);
      REQUIRE(blob.dims == 4);
      for (int d = 0; d < 4; ++d) CHECK(blob.size[d] == want.size[d]);
      CHECK(std::memcmp(blob.ptr<float>(), want.ptr<float>(), want.total() * sizeof(float)) == 0);
    }
  }
}

TEST_CASE("replay: per-frame YOLO label files with and without confidence") {
  test::TempDir dir;
  const Detections f0 = {{{100, 50, 20, 10}, 2, 0.75}, {{10, 20, 4, 8}, 0, 0.5}};
  io::write_yolo_labels(dir / "clip_1.txt", f0, 200, 100, true);
  std::ofstream(dir / "clip_3.txt") << "1 0.5 0.5 0.1 0.2\n";
  auto r = ReplayDetector::from_yolo_folder(dir.path(), {.pattern = "clip_%d.txt"});
  const cv::Mat frame(100, 200, CV_8UC3);
  const auto d0 = r.detect(frame, 0);
  REQUIRE(d0.size() == 2);
  CHECK(d0[0].class_id == 2);
  CHECK(d0[0].score == doctest::Approx(0.75));
  CHECK(d0[0].box.cx == doctest::Approx(100));
  CHECK(d0[0].box.w == doctest::Approx(20));
  CHECK(r.detect(frame, 1).empty());                     // no file: no detection
  CHECK_THROWS_AS((void)r.detect(cv::Mat(), 2), Error);  // empty frame and no image size
  auto sized = ReplayDetector::from_yolo_folder(dir.path(), {.pattern = "clip_%d.txt", .image_w = 200, .image_h = 100});
  const auto d2 = sized.detect(cv::Mat(), 2);
  REQUIRE(d2.size() == 1);
  CHECK(d2[0].score == 1.0);  // no conf column
  CHECK(d2[0].box.h == doctest::Approx(20));
  CHECK(sized.yolo_path(2).filename() == "clip_3.txt");
  std::ofstream(dir / "000012.txt") << "1 0.5 0.5 0.1 0.2\n";
  auto padded = ReplayDetector::from_yolo_folder(dir.path(), {.pattern = "%06d.txt", .file_number_offset = 0});
  CHECK(padded.yolo_path(12).filename() == "000012.txt");
  CHECK_THROWS_AS((void)ReplayDetector::from_yolo_folder(dir / "missing"), Error);
  std::ofstream(dir / "clip_5.txt") << "0 0.5 0.5 0.1\n";
  CHECK_THROWS_AS((void)r.detect(frame, 4), Error);
}

TEST_CASE("replay: a YOLO folder whose files match no frame is an error naming the pattern and the files") {
  // Regression: label files named for another stem ran to the end and wrote an
  // empty track file.
  test::TempDir dir;
  for (int i = 1; i <= 3; ++i) std::ofstream(dir / ("video_" + std::to_string(i) + ".txt")) << "0 0.5 0.5 0.1 0.1\n";
  try {
    (void)ReplayDetector::from_yolo_folder(dir.path(), {.pattern = "clip_%d.txt"});
    FAIL("expected an error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK(m.find(dir.path().string()) != std::string::npos);  // the folder
    CHECK(m.find("clip_%lld.txt") != std::string::npos);      // the pattern looked for
    CHECK(m.find("video_") != std::string::npos);             // what the folder holds
    CHECK(m.find("'video_%d.txt'") != std::string::npos);     // and the pattern that would match it
  }
  test::TempDir empty;
  CHECK_THROWS_WITH_AS((void)ReplayDetector::from_yolo_folder(empty.path()), doctest::Contains("holds no files"),
                       Error);
  // Zero padding is exact: "1.txt" is not file 1 of "%06d.txt".
  std::ofstream(empty / "1.txt") << "0 0.5 0.5 0.1 0.1\n";
  CHECK_THROWS_AS((void)ReplayDetector::from_yolo_folder(empty.path(), {.pattern = "%06d.txt"}), Error);
  // Coverage: 3 files, frames 0..4 asked for, 3 found.
  auto r = ReplayDetector::from_yolo_folder(dir.path(), {.pattern = "video_%d.txt"});
  const cv::Mat frame(100, 200, CV_8UC3);
  for (FrameIndex k = 0; k < 5; ++k) (void)r.detect(frame, k);
  CHECK(r.coverage().files == 3);
  CHECK(r.coverage().first_number == 1);
  CHECK(r.coverage().last_number == 3);
  CHECK(r.coverage().frames == 5);
  CHECK(r.coverage().labelled == 3);
}

TEST_CASE("replay: the tracker-golden-synth MOT detections file") {
  GEOTRACK_REQUIRE_DATA("tracker-golden-synth/det.txt");
  auto r = ReplayDetector::from_mot_file(test::data_path("tracker-golden-synth/det.txt"));
  const auto d = r.detect(cv::Mat(), 0);  // MOT frame 1
  REQUIRE(d.size() >= 3);
  CHECK(d[0].box.cx == doctest::Approx(430.156 + 59.990 / 2));
  CHECK(d[0].box.cy == doctest::Approx(324.735 + 21.623 / 2));
  CHECK(d[0].score == doctest::Approx(0.7236));
  CHECK(d[1].class_id == 1);
  CHECK(d[2].class_id == 2);
  CHECK(r.frames_in_memory() >= 50);
}

TEST_CASE("replay: MOT rows without class and malformed rows") {
  test::TempDir dir;
  std::ofstream(dir / "det.txt") << "1,-1,10,20,4,6,0.9,-1,-1,-1\n2 -1 0 0 2 2 0.5\n";
  auto r = ReplayDetector::from_mot_file(dir / "det.txt", {.default_class = 3});
  REQUIRE(r.detect(cv::Mat(), 0).size() == 1);
  CHECK(r.detect(cv::Mat(), 0)[0].class_id == 3);
  CHECK(r.detect(cv::Mat(), 1)[0].box.cx == 1.0);
  std::ofstream(dir / "bad.txt") << "1,-1,10,20,4,6,0.9\n0,-1,1,1,1,1,1\n";
  try {
    (void)ReplayDetector::from_mot_file(dir / "bad.txt");
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("bad.txt:2") != std::string::npos);
  }
}

TEST_CASE("replay: the geo-trax sample track file as detections") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  auto r = ReplayDetector::from_track_file(test::data_path("geotrax-U/results-full/U_video_cut.txt"));
  CHECK(r.frames_in_memory() == 150);
  const auto d = r.detect(cv::Mat(), 0);
  REQUIRE(d.size() > 100);
  CHECK(d[0].box.cx == doctest::Approx(3193.18));
  CHECK(d[0].box.w == doctest::Approx(94.8447));
  CHECK(d[0].score == doctest::Approx(0.92971));
  CHECK(d[0].class_id == 0);
  std::size_t rows = 0;
  for (FrameIndex k = 0; k < 150; ++k) rows += r.detect(cv::Mat(), k).size();
  CHECK(rows == 19817);
}

TEST_CASE_TEMPLATE_DEFINE("ObjectDetector contract", TDetector, detector_contract) {
  // Every detector returns finite boxes with non-negative size and scores in [0, 1]; an empty
  // source gives no detections; calling twice gives the same answer.
  TDetector det = [] {
    if constexpr (std::is_same_v<TDetector, ReplayDetector>)
      return ReplayDetector::from_table({{0, {{{5, 5, 2, 2}, 1, 0.5}}}});
    else
      return TDetector{{{{5, 5, 2, 2}, 1, 0.5}}};
  }();
  const cv::Mat frame(20, 20, CV_8UC3, cv::Scalar::all(0));
  const Detections a = det.detect(frame, 0), b = det.detect(frame, 0);
  CHECK(a == b);
  for (const auto& d : a) {
    CHECK(d.box.is_finite());
    CHECK(d.box.w >= 0);
    CHECK(d.score >= 0);
    CHECK(d.score <= 1);
  }
}
TEST_CASE_TEMPLATE_INVOKE(detector_contract, ReplayDetector, ConstantDetector);

namespace {
/// Builds the tiny ONNX model with Debian's python3-onnx; empty path when that is unavailable.
std::filesystem::path make_model(const test::TempDir& dir, int size) {
  const auto script = test::source_dir() / "tests/detection/make_yolo_onnx.py";
  const auto out = dir / ("tiny_" + std::to_string(size) + ".onnx");
  const std::string cmd =
      "/usr/bin/python3 '" + script.string() + "' '" + out.string() + "' " + std::to_string(size) + " 2>&1";
  if (std::system(cmd.c_str()) != 0 || !std::filesystem::exists(out)) return {};
  return out;
}
}  // namespace

TEST_CASE("onnx: a tiny YOLOv8-layout model gives its known detections") {
  GEOTRACK_REQUIRE_FILE(std::string("/usr/bin/python3"));
  GEOTRACK_REQUIRE_TOOL(test::kPythonOnnx, "python3-onnx (Debian package)");
  test::TempDir dir;
  const auto model = make_model(dir, 64);
  REQUIRE_FALSE(model.empty());
  // A 128 x 64 frame, solid BGR (51, 102, 204): letterbox scale 0.5, 16 px grey rows top and bottom.
  const cv::Mat frame(64, 128, CV_8UC3, cv::Scalar(51, 102, 204));
  OnnxYoloDetector det({.model = model, .input_size = 64});
  const Detections d = det.detect(frame, 0);
  // Anchor 0's scores are the letterboxed channel means in RGB order: (x + 114/255) / 2.
  const double r_mean = (204.0 / 255 + 114.0 / 255) / 2;
  REQUIRE(d.size() == 5);
  CHECK(d[0].score == doctest::Approx(0.9).epsilon(1e-6));  // anchor 1, class 0
  CHECK(d[0].class_id == 0);
  CHECK(d[0].box.cx == doctest::Approx(40));  // 20 / 0.5
  CHECK(d[0].box.cy == doctest::Approx(28));  // (30 - 16) / 0.5
  CHECK(d[0].box.w == doctest::Approx(20));
  CHECK(d[0].box.h == doctest::Approx(16));
  CHECK(d[1].score == doctest::Approx(r_mean).epsilon(1e-5));  // anchor 0: red channel mean wins
  CHECK(d[1].class_id == 0);
  CHECK(d[1].box.cx == doctest::Approx(10));
  CHECK(d[1].box.cy == doctest::Approx(48));
  CHECK(d[2].score == doctest::Approx(0.6).epsilon(1e-6));  // anchor 6, clipped to the frame
  CHECK(d[2].box.xyxy().x2 == doctest::Approx(128));
  CHECK(d[2].box.xyxy().y2 == doctest::Approx(64));
  CHECK(d[2].box.xyxy().x1 == doctest::Approx(116));
  CHECK(d[3].score == doctest::Approx(0.5).epsilon(1e-6));
  CHECK(d[4].class_id == 2);  // anchor 3: class 2 at 0.3
  // Score exactly 0.25 (anchor 4) is rejected (strict >); the class-1 box overlapping anchor 1 is
  // suppressed by class-agnostic NMS and survives per-class NMS.
  OnnxYoloDetector per_class({.model = model, .input_size = 64, .class_agnostic = false});
  const auto pc = per_class.detect(frame, 0);
  REQUIRE(pc.size() == 6);
  CHECK(std::count_if(pc.begin(), pc.end(), [](const Detection& x) { return x.class_id == 1; }) == 1);
  OnnxYoloDetector only0({.model = model, .input_size = 64, .classes = {0}});
  CHECK(only0.detect(frame, 0).size() == 4);
  OnnxYoloDetector capped({.model = model, .input_size = 64, .max_detections = 2});
  CHECK(capped.detect(frame, 0).size() == 2);
  OnnxYoloDetector strict({.model = model, .input_size = 64, .conf_threshold = 0.55});
  CHECK(strict.detect(frame, 0).size() == 3);
  // A blue frame makes anchor 0 a class-2 detection.
  const auto blue = det.detect(cv::Mat(64, 128, CV_8UC3, cv::Scalar(255, 0, 0)), 0);
  CHECK(std::count_if(blue.begin(), blue.end(),
                      [](const Detection& x) { return x.class_id == 2 && x.box.cx == doctest::Approx(10); }) == 1);
  CHECK(det.detect(cv::Mat(), 0).empty());
}

TEST_CASE("onnx: options are validated and a missing model is an error") {
  CHECK_THROWS_AS(OnnxYoloDetector({.model = "/nonexistent.onnx"}), Error);
  CHECK_THROWS_AS(OnnxYoloDetector({}), Error);
  test::TempDir dir;
  std::ofstream(dir / "junk.onnx") << "not a model";
  CHECK_THROWS_AS(OnnxYoloDetector({.model = dir / "junk.onnx"}), Error);
  CHECK_THROWS_AS(OnnxYoloDetector::validate({.model = dir / "junk.onnx", .input_size = 100}), Error);
  CHECK_THROWS_AS(OnnxYoloDetector::validate({.model = dir / "junk.onnx", .conf_threshold = -1}), Error);
  const OnnxYoloDetector::Options o;
  CHECK(o.input_size == 1920);
  CHECK(o.conf_threshold == 0.25);
  CHECK(o.iou_threshold == 0.7);
  CHECK(o.class_agnostic);
  CHECK(o.max_detections == 300);
  const NmsOptions n;
  CHECK(n.iou_threshold == 0.7);
}
