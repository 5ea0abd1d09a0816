// SPDX-License-Identifier: MIT
/// @file `OnnxYoloDetector`: a YOLOv8-style detection model exported to ONNX, run with OpenCV DNN
/// (paper §3.2: YOLOv8 at 1920 px input, class-agnostic NMS). The caller supplies the model file.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/detection/concepts.hpp"
#include "geotrack/detection/letterbox.hpp"
#include "geotrack/detection/nms.hpp"

namespace geotrack::detection {

/// Decodes a YOLOv8 output tensor: shape [1, 4 + C, N] (or [1, N, 4 + C] when `transposed`), rows
/// cx, cy, w, h in network-input pixels followed by C class scores (already sigmoid-activated).
/// Keeps candidates whose best class score is > conf_threshold and whose class is allowed, maps
/// them to frame pixels with the letterbox and clips them to the frame.
/// @param classes allowed classes (empty = all). @return candidates before NMS, in anchor order.
[[nodiscard]] inline Detections decode_yolov8(const cv::Mat& out, const Letterbox& lb, int frame_w, int frame_h,
                                              double conf_threshold, const std::vector<ClassId>& classes = {},
                                              bool transposed = false) {
  if (out.dims != 3 || out.size[0] != 1 || out.type() != CV_32F)
    throw make_error({"", 0, "model output"}, "expected a float32 tensor of shape [1, 4 + classes, anchors]");
  const int channels = transposed ? out.size[2] : out.size[1];
  const int anchors = transposed ? out.size[1] : out.size[2];
  if (channels < 5)
    throw make_error({"", 0, "model output"}, "needs at least 5 channels (4 box + 1 class)", value_text(channels));
  const float* p = out.ptr<float>();
  auto at = [&](int c, int a) -> float {
    return transposed ? p[static_cast<std::size_t>(a) * channels + c] : p[static_cast<std::size_t>(c) * anchors + a];
  };
  Detections cand;
  for (int a = 0; a < anchors; ++a) {
    int best = 0;
    float best_s = at(4, a);
    for (int c = 1; c < channels - 4; ++c)
      if (const float s = at(4 + c, a); s > best_s) best_s = s, best = c;
    if (!(best_s > conf_threshold)) continue;
    if (!classes.empty() && std::find(classes.begin(), classes.end(), best) == classes.end()) continue;
    const Box in{at(0, a), at(1, a), at(2, a), at(3, a)};
    const Box f = lb.to_frame(in).clipped(frame_w, frame_h);
    cand.push_back({f, static_cast<ClassId>(best), static_cast<double>(best_s)});
  }
  return cand;
}

/// A YOLOv8 ONNX model run with OpenCV DNN; satisfies `ObjectDetector`.
/// Thread safety: one object per thread (cv::dnn::Net is not re-entrant).
class OnnxYoloDetector {
 public:
  struct Options {
    std::filesystem::path model;         ///< ONNX file (required)
    int input_size = 1920;               ///< square network input, px; default 1920 (paper)
    double conf_threshold = 0.25;        ///< keep candidates with best class score > this; [0, 1]; default 0.25
    double iou_threshold = 0.7;          ///< NMS IoU threshold; [0, 1]; default 0.7
    bool class_agnostic = true;          ///< class-agnostic NMS (paper); default true
    std::size_t max_detections = 300;    ///< cap after NMS (0 = none); default 300
    std::size_t max_candidates = 30000;  ///< cap before NMS, best scores first (0 = none); default 30000
    std::vector<ClassId> classes;        ///< allowed classes (empty = all); default all
    bool transposed_output = false;      ///< output is [1, N, 4 + C] instead of YOLOv8's [1, 4 + C, N]; default false
    int backend = cv::dnn::DNN_BACKEND_OPENCV;  ///< cv::dnn backend id; default OpenCV
    int target = cv::dnn::DNN_TARGET_CPU;       ///< cv::dnn target id; default CPU
  };

  /// Loads the model. @throws Error for invalid options or an unreadable model.
  explicit OnnxYoloDetector(Options o) : options_(std::move(o)) {
    validate(options_);
    try {
      net_ = cv::dnn::readNetFromONNX(options_.model.string());
    } catch (const cv::Exception& e) {
      throw make_error({options_.model.string()}, std::string("cannot load ONNX model: ") + e.what());
    }
    if (net_.empty()) throw make_error({options_.model.string()}, "cannot load ONNX model");
    net_.setPreferableBackend(options_.backend);
    net_.setPreferableTarget(options_.target);
  }

  /// @throws Error naming the offending option.
  static void validate(const Options& o) {
    if (o.model.empty()) throw make_error({"", 0, "model"}, "an ONNX model file is required");
    if (!std::filesystem::exists(o.model)) throw make_error({o.model.string(), 0, "model"}, "model file not found");
    if (o.input_size < 32 || o.input_size % 32 != 0)
      throw make_error({"", 0, "imgsz"}, "must be a positive multiple of 32", value_text(o.input_size));
    if (!(o.conf_threshold >= 0 && o.conf_threshold <= 1))
      throw make_error({"", 0, "conf"}, "must be in [0, 1]", value_text(o.conf_threshold));
    if (!(o.iou_threshold >= 0 && o.iou_threshold <= 1))
      throw make_error({"", 0, "iou"}, "must be in [0, 1]", value_text(o.iou_threshold));
  }

  /// Letterbox -> RGB, /255, NCHW blob -> forward -> decode -> NMS -> frame pixels.
  /// @return detections by decreasing score. Empty frame -> no detections.
  [[nodiscard]] Detections detect(const cv::Mat& frame, FrameIndex /*k*/) {
    if (frame.empty()) return {};
    const Letterbox lb = compute_letterbox(frame.cols, frame.rows, options_.input_size, options_.input_size);
    if (frame.type() == CV_8UC3)
      letterbox_blob(frame, lb, resized_, blob_);
    else  // other layouts as blobFromImage takes them (a model then checks its channels)
      blob_ = cv::dnn::blobFromImage(apply_letterbox(frame, lb), 1.0 / 255.0, cv::Size(), cv::Scalar(),
                                     /*swapRB=*/true, false, CV_32F);
    net_.setInput(blob_);
    const cv::Mat out = net_.forward();
    Detections cand = decode_yolov8(out, lb, frame.cols, frame.rows, options_.conf_threshold, options_.classes,
                                    options_.transposed_output);
    if (options_.max_candidates != 0 && cand.size() > options_.max_candidates) {
      std::stable_sort(cand.begin(), cand.end(),
                       [](const Detection& a, const Detection& b) { return a.score > b.score; });
      cand.resize(options_.max_candidates);
    }
    return nms(cand, {.iou_threshold = options_.iou_threshold,
                      .max_detections = options_.max_detections,
                      .class_agnostic = options_.class_agnostic});
  }

  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  Options options_;
  cv::dnn::Net net_;
  cv::Mat resized_, blob_;  ///< the letterbox's buffers, kept across frames (letterbox_blob)
};

}  // namespace geotrack::detection
