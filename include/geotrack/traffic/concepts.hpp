// SPDX-License-Identifier: MIT
/// @file Policy concepts of the traffic stage: a 1-D smoother and a vehicle dimension estimator.
/// Minimal conforming types: `smoothing::Gaussian` (smoothing.hpp) and `NaiveDimensionEstimator`
/// (dimensions.hpp); tests/traffic/stages_test.cpp compiles hand-written minimal ones (`Identity`
/// smoother, `PlaneGeo` georeferencer) and runs the estimator contract suite on both estimators.
#pragma once

#include <cmath>
#include <concepts>
#include <limits>
#include <span>

#include "geotrack/core/position_model.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::traffic {

/// The rows of one track, as parallel column spans (all the same length, frame order).
struct TrackView {
  std::span<const FrameIndex> frame;
  std::span<const double> cx, cy, w, h;  ///< unstabilised box (px)
  std::span<const double> cx_s, cy_s;    ///< stabilised centre (reference-frame px)
  ClassId class_id = 0;                  ///< the track's (voted) class
  [[nodiscard]] std::size_t size() const noexcept { return frame.size(); }
};

/// A vehicle's length and width in pixels; NaN when undecidable.
struct Dimensions {
  double length_px = std::numeric_limits<double>::quiet_NaN();
  double width_px = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] bool valid() const noexcept { return std::isfinite(length_px) && std::isfinite(width_px); }
};

namespace smoothing {
/// A 1-D smoother: writes the smoothed `x` into `y` (same length, y may not alias x).
template <class T>
concept Smoother = requires(const T& s, std::span<const double> x, std::span<double> y) {
  s(x, y);
};
}  // namespace smoothing

/// Estimates one vehicle's pixel dimensions from its track (paper Appendix A, steps 1-4).
template <class T>
concept DimensionEstimator = requires(const T& e, const TrackView& track) {
  { e.estimate(track) } -> std::same_as<Dimensions>;
};

}  // namespace geotrack::traffic
