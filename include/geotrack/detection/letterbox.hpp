// SPDX-License-Identifier: MIT
/// @file Letterboxing: resize a frame into a square (or rectangular) network input keeping its
/// aspect ratio, pad the rest with grey, and map boxes back to the frame (YOLOv8 preprocessing).
#pragma once

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"

namespace geotrack::detection {

/// Geometry of one letterbox: input pixel = frame pixel * scale + (pad_left, pad_top).
struct Letterbox {
  double scale = 1;   ///< frame -> input scale factor (same for x and y)
  int resized_w = 0;  ///< frame size after scaling, px (round(w * scale))
  int resized_h = 0;
  int pad_left = 0, pad_top = 0, pad_right = 0, pad_bottom = 0;  ///< grey border, px
  int input_w = 0, input_h = 0;                                  ///< network input size, px

  /// Maps a box from network-input pixels back to frame pixels (no clipping).
  [[nodiscard]] Box to_frame(const Box& b) const noexcept {
    return {(b.cx - pad_left) / scale, (b.cy - pad_top) / scale, b.w / scale, b.h / scale};
  }
  /// Maps a box from frame pixels to network-input pixels.
  [[nodiscard]] Box to_input(const Box& b) const noexcept {
    return {b.cx * scale + pad_left, b.cy * scale + pad_top, b.w * scale, b.h * scale};
  }
};

/// The letterbox of a frame_w x frame_h frame into input_w x input_h: scale = min of the two
/// ratios, resized size rounded to nearest, the padding split in two with the odd pixel going to
/// the bottom/right (left = round(d/2 - 0.1), right = round(d/2 + 0.1)).
/// @throws Error for a non-positive size.
[[nodiscard]] inline Letterbox compute_letterbox(int frame_w, int frame_h, int input_w, int input_h) {
  if (frame_w <= 0 || frame_h <= 0)
    throw make_error({"", 0, "frame size"}, "must be positive", value_text(frame_w) + "x" + value_text(frame_h));
  if (input_w <= 0 || input_h <= 0)
    throw make_error({"", 0, "input size"}, "must be positive", value_text(input_w) + "x" + value_text(input_h));
  Letterbox l;
  l.input_w = input_w, l.input_h = input_h;
  l.scale = std::min(static_cast<double>(input_w) / frame_w, static_cast<double>(input_h) / frame_h);
  l.resized_w = std::min(input_w, static_cast<int>(std::lround(frame_w * l.scale)));
  l.resized_h = std::min(input_h, static_cast<int>(std::lround(frame_h * l.scale)));
  const double dw = (input_w - l.resized_w) / 2.0, dh = (input_h - l.resized_h) / 2.0;
  l.pad_left = static_cast<int>(std::lround(dw - 0.1)), l.pad_right = input_w - l.resized_w - l.pad_left;
  l.pad_top = static_cast<int>(std::lround(dh - 0.1)), l.pad_bottom = input_h - l.resized_h - l.pad_top;
  return l;
}

/// Applies a letterbox: bilinear resize (skipped when the size is unchanged) and a constant
/// border of `pad_value` (114 grey by default, as YOLOv8).
[[nodiscard]] inline cv::Mat apply_letterbox(const cv::Mat& frame, const Letterbox& l,
                                             const cv::Scalar& pad_value = cv::Scalar(114, 114, 114)) {
  GEOTRACK_ASSERT(!frame.empty(), "frame must not be empty");
  cv::Mat resized;
  if (frame.cols != l.resized_w || frame.rows != l.resized_h)
    cv::resize(frame, resized, cv::Size(l.resized_w, l.resized_h), 0, 0, cv::INTER_LINEAR);
  else
    resized = frame;
  cv::Mat out;
  // Isolated: a sub-matrix frame (a tile) is padded with the value too, not with its parent's pixels.
  cv::copyMakeBorder(resized, out, l.pad_top, l.pad_bottom, l.pad_left, l.pad_right,
                     cv::BORDER_CONSTANT | cv::BORDER_ISOLATED, pad_value);
  return out;
}

/// The network input of a BGR frame (CV_8UC3) under letterbox `l` as a 1 x 3 x H x W float blob:
/// RGB planes, each value v * (1/255), the same floats as
/// `cv::dnn::blobFromImage(apply_letterbox(frame, l, pad_value), 1 / 255.0, {}, {}, true, false, CV_32F)`
/// (tests/detection/detection_test.cpp) in one pass without the padded image, rows in parallel
/// (OpenCV's thread pool), written into `blob` and `resized` (scratch), which keep their memory
/// across calls of one size: no allocation, and no page faults, after the first frame.
inline void letterbox_blob(const cv::Mat& frame, const Letterbox& l, cv::Mat& resized, cv::Mat& blob,
                           const cv::Scalar& pad_value = cv::Scalar(114, 114, 114)) {
  GEOTRACK_ASSERT(frame.type() == CV_8UC3, "frame must be CV_8UC3");
  const cv::Mat* src = &frame;
  if (frame.cols != l.resized_w || frame.rows != l.resized_h) {
    cv::resize(frame, resized, cv::Size(l.resized_w, l.resized_h), 0, 0, cv::INTER_LINEAR);
    src = &resized;
  }
  const int w = l.pad_left + l.resized_w + l.pad_right, h = l.pad_top + l.resized_h + l.pad_bottom;
  const int sizes[] = {1, 3, h, w};
  blob.create(4, sizes, CV_32F);
  // blobFromImage converts to float, then multiplies by the scale as a float (v * float(1/255)).
  const auto scale = static_cast<float>(1.0 / 255.0);
  float lut[256];
  for (int v = 0; v < 256; ++v) lut[v] = static_cast<float>(v) * scale;
  float pad[3];  // plane c (R, G, B) holds BGR channel 2 - c; the border is written as 8-bit first
  for (int c = 0; c < 3; ++c) pad[c] = static_cast<float>(cv::saturate_cast<uchar>(pad_value[2 - c])) * scale;
  const std::size_t plane = static_cast<std::size_t>(h) * static_cast<std::size_t>(w);
  float* const out = blob.ptr<float>();
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      float* row[3];
      for (int c = 0; c < 3; ++c) row[c] = out + c * plane + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      const int sy = y - l.pad_top;
      if (sy < 0 || sy >= l.resized_h) {
        for (int c = 0; c < 3; ++c) std::fill(row[c], row[c] + w, pad[c]);
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        std::fill(row[c], row[c] + l.pad_left, pad[c]);
        std::fill(row[c] + l.pad_left + l.resized_w, row[c] + w, pad[c]);
      }
      const uchar* s = src->ptr<uchar>(sy);
      float *r = row[0] + l.pad_left, *g = row[1] + l.pad_left, *b = row[2] + l.pad_left;
      for (int x = 0; x < l.resized_w; ++x, s += 3) r[x] = lut[s[2]], g[x] = lut[s[1]], b[x] = lut[s[0]];
    }
  });
}

}  // namespace geotrack::detection
