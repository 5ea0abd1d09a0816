// SPDX-License-Identifier: MIT
/// @file What the pipeline needs from its three policies. The detector is a
/// `detection::ObjectDetector`; the tracker and the registrar are the tracking and registration
/// stages' concepts, restated here as the pipeline uses them.
#pragma once

#include <concepts>
#include <ranges>
#include <span>

#include <opencv2/core.hpp>

#include "geotrack/core/box.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/detection/concepts.hpp"

namespace geotrack::pipeline {

/// A multi-object tracker: `update(detections, &frame)` returns the rows of this frame (a range of
/// rows with `id`, `box`, `class_id`, `score`). The frame pointer may be used for camera-motion
/// compensation.
template <class T>
concept TrackerPolicy = requires(T& t, const Detections& d, const cv::Mat* frame) {
  { t.update(d, frame) } -> std::ranges::range;
  requires requires(std::ranges::range_value_t<decltype(t.update(d, frame))> row) {
    { row.id } -> std::convertible_to<TrackId>;
    { row.box } -> std::convertible_to<Box>;
    { row.class_id } -> std::convertible_to<ClassId>;
    { row.score } -> std::convertible_to<double>;
  };
};

/// A frame registrar: `set_reference(frame, boxes)` once, then `register_frame(frame, boxes)` per
/// frame returning a report with `ref_from_cur` (current -> reference) and `status`.
template <class T>
concept RegistrarPolicy = requires(T& r, const cv::Mat& frame, std::span<const Box> boxes) {
  r.set_reference(frame, boxes);
  { r.register_frame(frame, boxes).ref_from_cur } -> std::convertible_to<Homography>;
  { r.register_frame(frame, boxes).status } -> std::convertible_to<Status>;
};

/// Optional tracker capability: receives the frame's registration (current -> reference) before
/// `update`, so one registration serves both camera-motion compensation and stabilisation.
template <class T>
concept UsesRegistration = requires(T& t, FrameIndex k, const Homography& ref_from_cur) {
  t.observe_registration(k, ref_from_cur);
};

}  // namespace geotrack::pipeline
