// SPDX-License-Identifier: MIT
/// @file Value types of the tracking stage: one tracker output row, the track life-cycle state (the
/// 2x3 camera-motion warp `Affine2` is core's, core/affine.hpp).
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "geotrack/core/affine.hpp"
#include "geotrack/core/box.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::tracking {

/// `TrackOutput::det_index` of a row no detection was matched to (a coasted frame).
inline constexpr std::size_t kNoDetection = static_cast<std::size_t>(-1);

/// One output row of a tracker for one frame (the Ultralytics tracker's output).
struct TrackOutput {
  TrackId id = 0;             ///< 1-based track identifier
  Box box;                    ///< Kalman posterior box (centre, size; px), not the detection box
  double score = 0;           ///< score of the detection matched in this frame
  ClassId class_id = 0;       ///< class of the detection matched in this frame
  std::size_t det_index = 0;  ///< index of that detection in the frame's input list; kNoDetection for none
};

/// Life-cycle state of a track (reference: Tracked, Lost, Removed).
enum class TrackState : unsigned char { tracked, lost, removed };

}  // namespace geotrack::tracking
