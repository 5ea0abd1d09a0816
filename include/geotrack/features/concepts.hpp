// SPDX-License-Identifier: MIT
/// @file The features::FeatureDetector concept: keypoints + descriptors from a grey image and a mask.
/// Minimal conforming types: every policy of `opencv_detectors.hpp` (`static_assert`ed there);
/// tests/features/detectors_test.cpp runs one contract suite over all of them.
#pragma once

#include <opencv2/core.hpp>

#include <concepts>

#include "geotrack/features/types.hpp"

namespace geotrack::features {

/// A keypoint detector + descriptor extractor (paper §3.4.1). `detect_and_compute(grey, mask, k)`
/// takes an 8-bit single-channel image, an optional CV_8U mask of the same size (empty = none,
/// non-zero = allowed) and the wanted feature count `k` (> 0), and returns keypoints in the
/// image's own pixel coordinates with one descriptor row each. `T::Descriptor` is the descriptor
/// element type (`std::uint8_t` for binary descriptors, `float` for float ones); `kind()` tells
/// the matcher which norm to use.
template <class T>
concept FeatureDetector = requires(T& f, const cv::Mat& grey, const cv::Mat& mask, int max_features) {
  typename T::Descriptor;
  { f.detect_and_compute(grey, mask, max_features) } -> std::same_as<Features>;
  { f.kind() } -> std::same_as<DescriptorKind>;
};

}  // namespace geotrack::features
