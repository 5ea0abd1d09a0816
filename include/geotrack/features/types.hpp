// SPDX-License-Identifier: MIT
/// @file Keypoints and descriptors produced by a features::FeatureDetector.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace geotrack::features {

/// Descriptor kind: decides the matching norm (Hamming for binary, L2 for float).
enum class DescriptorKind { binary, floating };

/// Keypoints (full-resolution pixel coordinates after any downscaling is undone) and their
/// descriptors, one row per keypoint (CV_8U for binary, CV_32F for float descriptors).
struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  DescriptorKind kind = DescriptorKind::binary;
  [[nodiscard]] std::size_t size() const noexcept { return keypoints.size(); }
  [[nodiscard]] bool empty() const noexcept { return keypoints.empty(); }
};

}  // namespace geotrack::features
