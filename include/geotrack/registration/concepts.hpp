// SPDX-License-Identifier: MIT
/// @file The registration::FrameRegistrar concept (what the pipeline needs from a registrar).
/// Conforming types: every `Registrar<F, M, R>` and `AnyRegistrar` (static_asserted in their
/// headers and tested in tests/registration).
#pragma once

#include <opencv2/core.hpp>

#include <concepts>
#include <span>

#include "geotrack/core/box.hpp"
#include "geotrack/registration/report.hpp"

namespace geotrack::registration {

/// Registers frames to a fixed reference frame, with vehicle boxes as exclusion masks.
template <class T>
concept FrameRegistrar = requires(T& r, const cv::Mat& frame, std::span<const Box> boxes) {
  r.set_reference(frame, boxes);
  { r.register_frame(frame, boxes) } -> std::same_as<RegistrationReport>;
};

}  // namespace geotrack::registration
