// SPDX-License-Identifier: MIT
/// @file Policy concepts of the tracking stage: motion model (Kalman filter), camera-motion
/// compensation and tracker. Minimal conforming types: `KalmanXywh` (kalman.hpp), `NoGmc`
/// (gmc.hpp), `BotSort<>` (tracker.hpp); tests/tracking/concepts_test.cpp compiles them.
#pragma once

#include <array>
#include <concepts>
#include <span>

#include "geotrack/core/box.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking {

/// A linear Kalman filter over a box: fixed-size state, covariance and measurement, with the
/// reference's float32 box-to-measurement conversion.
/// `apply_warp` compensates camera motion in the model's own state parametrisation.
template <class T>
concept MotionModel = requires(typename T::State& x, typename T::Covariance& P, const typename T::Measurement& z,
                               const std::array<float, 4>& tlwh, const Affine2& warp) {
  typename T::State;
  typename T::Covariance;
  typename T::Measurement;
  requires T::kStateDim == 8 && T::kMeasDim == 4;
  { T::measure(tlwh) } -> std::same_as<typename T::Measurement>;
  { T::box(x) } -> std::same_as<Box>;
  T::initiate(z, x, P);
  T::predict(x, P);
  T::update(x, P, z);
  T::freeze_size(x);
  T::apply_warp(x, P, warp);
};

/// Camera-motion compensation: from this frame's input (an image, a frame index, a homography,
/// ... as `T::Input` says) the warp previous processed frame -> this frame; identity on failure.
template <class T>
concept CameraMotion = requires(T& g, const typename T::Input& in) {
  typename T::Input;
  { g.estimate(in) } -> std::same_as<Affine2>;
  g.reset();
};

/// A multi-object tracker fed one frame at a time; `nullptr` input = no camera-motion input.
template <class T>
concept Tracker = requires(T& t, std::span<const Detection> d, const typename T::Input* in, const Affine2& warp) {
  typename T::Input;
  typename T::Options;
  { t.update(d, in) } -> std::convertible_to<std::span<const TrackOutput>>;
  { t.update(d, warp) } -> std::convertible_to<std::span<const TrackOutput>>;
  t.reset();
};

}  // namespace geotrack::tracking
