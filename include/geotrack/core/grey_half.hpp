// SPDX-License-Identifier: MIT
/// @file Colour -> grey -> half size in one strip-wise pass, byte-identical to cvtColor followed
/// by cv::resize(0.5, INTER_LINEAR): the registration's and the sparse-optical-flow GMC's first
/// step (an OpenCV-only leaf header).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace geotrack::detail {

/// Whether `grey_half` gives exactly cv::resize(grey(frame), 0.5, INTER_LINEAR): a colour frame
/// with even sides (OpenCV then decimates by 2x2 averages, so each output row depends only on
/// input rows 2y and 2y + 1 and strips of even height are exact).
[[nodiscard]] inline bool can_grey_half(const cv::Mat& frame, double ratio) noexcept {
  return ratio == 0.5 && frame.channels() != 1 && frame.rows % 2 == 0 && frame.cols % 2 == 0 && frame.rows >= 2;
}

/// Colour -> grey -> half size, in strips of `strip_rows` source rows: the same bytes as
/// cvtColor on the whole frame followed by resize(0.5, INTER_LINEAR), without the full-size
/// grey image (4K: 8 MB written and read back per frame). `strip` is scratch (reused).
/// @pre can_grey_half(frame, 0.5)
inline void grey_half(const cv::Mat& frame, cv::Mat& strip, cv::Mat& small, int strip_rows = 32) {
  const int code = frame.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY;
  small.create(frame.rows / 2, frame.cols / 2, CV_8UC1);
  for (int y = 0; y < frame.rows; y += strip_rows) {
    const int n = std::min(strip_rows, frame.rows - y);
    cv::cvtColor(frame.rowRange(y, y + n), strip, code);
    cv::Mat out = small.rowRange(y / 2, (y + n) / 2);
    cv::resize(strip, out, out.size(), 0, 0, cv::INTER_LINEAR);
  }
}

}  // namespace geotrack::detail
