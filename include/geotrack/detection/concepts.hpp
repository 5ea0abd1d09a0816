// SPDX-License-Identifier: MIT
/// @file The object-detector policy: anything that turns a video frame into pixel boxes with a
/// class and a score (paper §3.2). The minimal conforming type is `ReplayDetector`
/// (replay.hpp); tests/detection/detection_test.cpp compiles a hand-written one as well (ConstantDetector).
#pragma once

#include <concepts>

#include <opencv2/core.hpp>

#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::detection {

/// An object detector: `detect(frame, k)` returns the detections of 0-based frame `k` of a BGR
/// frame as pixel boxes (centre, size) in the frame's own pixel coordinates, with class and score.
/// Not to be confused with `features::FeatureDetector` (keypoints for registration).
template <class T>
concept ObjectDetector = requires(T& d, const cv::Mat& frame, FrameIndex k) {
  { d.detect(frame, k) } -> std::convertible_to<Detections>;
};

/// Optional capability: a detector with a nested `Options` struct (composed into the pipeline's).
template <class T>
concept HasOptions = requires {
  typename T::Options;
};

/// Placeholder used by option-composing facades for a policy without `Options`.
struct NoOptions {
  friend bool operator==(const NoOptions&, const NoOptions&) = default;
};

namespace detail {
template <class T>
struct options_of {
  using type = NoOptions;
};
template <HasOptions T>
struct options_of<T> {
  using type = typename T::Options;
};
}  // namespace detail

/// `T::Options` when the policy has one, else `NoOptions`.
template <class T>
using options_of_t = typename detail::options_of<T>::type;

}  // namespace geotrack::detection
