// SPDX-License-Identifier: MIT
/// @file Scalar aliases shared by every stage: frame and track indices, class ids, 2-D points.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace geotrack {

using FrameIndex = std::int64_t;  ///< 0-based video frame index (MOTChallenge files are 1-based)
using TrackId = std::int64_t;     ///< 1-based vehicle / track identifier
using ClassId = std::int32_t;     ///< object class (Songdo: 0 car, 1 bus, 2 truck, 3 motorcycle)

using Vec2 = Eigen::Vector2d;        ///< a 2-D point in pixels (x right, y down) unless stated
using Homography = Eigen::Matrix3d;  ///< a 3x3 projective map; name variables `dst_from_src`

}  // namespace geotrack
