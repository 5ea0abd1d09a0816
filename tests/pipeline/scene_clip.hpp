// SPDX-License-Identifier: MIT
/// @file A short drifting MJPEG clip of a real Songdo scene for the decoder's tests
/// (ffmpeg_source_test.cpp, luma_decode_test.cpp).
#pragma once

#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>

#include "test_support.hpp"

namespace geotrack::test {

/// `frames` frames of songdo-scenes/03936.jpg at 1/4 size (960 x 540), cut to `width` px when
/// > 0 (e.g. 938: a width the decoder pads, its rows then have a stride > width), each shifted by
/// (1.5, -0.7) px from the previous one: MJPEG AVI at 29.97 frames/s.
inline void write_scene_mjpeg(const std::filesystem::path& out, int frames, int width = 0) {
  cv::Mat scene = cv::imread(data_path("songdo-scenes/03936.jpg").string());
  REQUIRE_FALSE(scene.empty());
  cv::resize(scene, scene, cv::Size(), 0.25, 0.25, cv::INTER_AREA);
  if (width > 0) scene = scene.colRange(0, width).clone();
  cv::VideoWriter w(out.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 29.97, scene.size());
  REQUIRE(w.isOpened());
  for (int k = 0; k < frames; ++k) {
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1.5 * k, 0, 1, -0.7 * k);
    cv::Mat f;
    cv::warpAffine(scene, f, m, scene.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    w.write(f);
  }
}

}  // namespace geotrack::test
