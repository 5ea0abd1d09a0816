// SPDX-License-Identifier: MIT
/// @file The fast policy set: geotrack's own ORB (features::SimdOrb: the same keypoints and
/// descriptors as the paper's cv::ORB), geotrack's exact SIMD Hamming matcher (same matches as
/// OpenCV's brute force) and geotrack's MAGSAC++ fitter.
#pragma once

#include "geotrack/features/orb.hpp"
#include "geotrack/matching/binary_knn.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/registration/runner.hpp"
#include "geotrack/robust/fitter.hpp"

namespace geotrack::registration {

using FastRegistrar = Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::Fitter>;

// Compiled once in geotrack::instances when it is linked (docs/architecture.md, "Compile cost").
#ifdef GEOTRACK_INSTANCES
extern template class Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::Fitter>;
#endif

}  // namespace geotrack::registration
