// SPDX-License-Identifier: MIT
/// @file The 2x3 affine warp of the camera-motion compensation (`cur_from_prev`), shared by the
/// tracking stage and the warp files (io/mot.hpp).
#pragma once

#include <Eigen/Core>

namespace geotrack {

/// A 2x3 affine warp [R | t] mapping previous-frame pixels to current-frame pixels
/// (`cur_from_prev`), the form of the reference's camera-motion compensation.
using Affine2 = Eigen::Matrix<double, 2, 3>;

/// The identity warp.
[[nodiscard]] inline Affine2 identity_warp() noexcept {
  Affine2 a;
  a << 1, 0, 0, 0, 1, 0;
  return a;
}

/// The names under tracking::, where they lived before core/.
namespace tracking {
using geotrack::Affine2;
using geotrack::identity_warp;
}  // namespace tracking

}  // namespace geotrack
