// SPDX-License-Identifier: MIT
/// @file The object-detector policy: anything that turns a video frame into pixel boxes with a
/// class and a score (paper §3.2). The minimal conforming type is `ReplayDetector`
/// (replay.hpp); tests/detection/detection_test.cpp compiles a hand-written one as well (ConstantDetector).
#pragma once

#include <concepts>
#include <cstddef>
#include <span>
#include <vector>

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

/// Optional capability: a detector that detects several frames in one call (a model run on a
/// batch of inputs, a Python callable given a list of frames). `detect_batch(frames, ks)` returns
/// one `Detections` per frame, in order: frames[i] is 0-based frame ks[i] (the indices increase
/// but need not be consecutive: a damaged frame the decoder skipped leaves a gap). The result
/// must equal what `detect(frames[i], ks[i])` returns, whatever the batch's composition, so that
/// the pipeline's output does not depend on batching. `batch_size()` is the preferred number of
/// frames per call (>= 1; 1 = the pipeline calls `detect` frame by frame); the pipeline's last
/// call of a run may get fewer frames.
template <class T>
concept BatchObjectDetector = ObjectDetector<T> &&
    requires(T& d, const T& cd, std::span<const cv::Mat> frames, std::span<const FrameIndex> ks) {
  { d.detect_batch(frames, ks) } -> std::convertible_to<std::vector<Detections>>;
  { cd.batch_size() } -> std::convertible_to<std::size_t>;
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
