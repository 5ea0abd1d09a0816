// SPDX-License-Identifier: MIT
/// @file The cached reference frame: its features (computed once with K_ref features and its own
/// boxes as mask, stabilo), shareable read-only between registrars.
#pragma once

#include <opencv2/core.hpp>

#include <memory>

#include "geotrack/features/types.hpp"

namespace geotrack::registration {

/// Immutable once built. Share it as `std::shared_ptr<const ReferenceFrame>` between several
/// Registrars (one per thread): it is only read during registration.
struct ReferenceFrame {
  features::Features features;  ///< keypoints in full-resolution pixels, descriptors
  cv::Size size;                ///< full-resolution frame size (px)
  int max_features = 0;         ///< K_ref used
  double downsample = 1;        ///< resize ratio used
};

using SharedReference = std::shared_ptr<const ReferenceFrame>;

}  // namespace geotrack::registration
