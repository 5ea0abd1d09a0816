// SPDX-License-Identifier: MIT
/// @file What the pipeline needs from its three policies: a `detection::ObjectDetector`, a
/// `tracking::Tracker` and a `registration::FrameRegistrar`; and how the tracker's camera-motion
/// input is fed from the frame (sparse optical flow), the frame index (external warps) or the
/// registration (RegistrarGmc: one registration serves tracking and stabilisation).
#pragma once

#include <concepts>
#include <type_traits>

#include <opencv2/core.hpp>

#include "geotrack/core/types.hpp"
#include "geotrack/detection/concepts.hpp"
#include "geotrack/registration/concepts.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/embedding.hpp"
#include "geotrack/tracking/gmc.hpp"

namespace geotrack::pipeline {

/// The tracker policy (`tracking::BotSort<Gmc>`, `tracking::ByteTrack`).
template <class T>
concept TrackerPolicy = tracking::Tracker<T>;

/// The registrar policy (`registration::Registrar<F, M, R>`, `registration::AnyRegistrar`).
template <class T>
concept RegistrarPolicy = registration::FrameRegistrar<T>;

/// The tracker's camera-motion input kinds the pipeline can supply.
template <class T>
concept GmcFromImage = std::same_as<typename T::Input, cv::Mat>;
template <class T>
concept GmcFromFrameIndex = std::same_as<typename T::Input, FrameIndex>;
template <class T>
concept GmcFromRegistration = std::same_as<typename T::Input, Homography>;
template <class T>
concept GmcNone = std::same_as<typename T::Input, tracking::NoGmc::Input>;

/// What the pipeline knows of a frame when it feeds a tracker's camera-motion input.
struct GmcFrame {
  const cv::Mat& image;            ///< the decoded BGR frame
  FrameIndex frame;                ///< its 0-based index
  const Homography& ref_from_cur;  ///< its registration (identity before/without one)
};

/// Customisation point for a user's camera-motion policy: how its `Input` is made from a frame.
/// The primary template takes an `Input` constructible from `const GmcFrame&`; specialise it
/// for an `Input` type you cannot give such a constructor:
///   template <> struct geotrack::pipeline::GmcInputFrom<MyInput> {
///     static MyInput make(const GmcFrame& f) { return {f.frame}; }
///   };
template <class TInput>
struct GmcInputFrom {
  static TInput make(const GmcFrame& f) requires std::constructible_from<TInput, const GmcFrame&> { return TInput(f); }
};

/// A tracker whose camera-motion input comes from GmcInputFrom (a user's policy).
template <class T>
concept GmcFromFrame = requires(const GmcFrame& f) {
  { GmcInputFrom<typename T::Input>::make(f) } -> std::convertible_to<typename T::Input>;
};

/// A tracker that can carry its tracks through a frame without detections (`coast(input)`; every
/// shipped tracker): what `PipelineOptions::detect_every` > 1 needs.
template <class T>
concept CoastingTracker = TrackerPolicy<T> && requires(T& t, const typename T::Input* in) {
  t.coast(in);
};

/// True when the pipeline knows how to feed the tracker's `Input`: the shipped kinds above, or a
/// user's through GmcInputFrom.
template <class T>
concept FeedableTracker = TrackerPolicy<T> &&
    (GmcFromImage<T> || GmcFromFrameIndex<T> || GmcFromRegistration<T> || GmcNone<T> || GmcFromFrame<T>);

}  // namespace geotrack::pipeline
