// SPDX-License-Identifier: MIT
/// @file The fast policy sets: geotrack's own ORB (features::SimdOrb: the same keypoints and
/// descriptors as the paper's cv::ORB) and geotrack's exact SIMD Hamming matcher (same matches as
/// OpenCV's brute force), with OpenCV's MAGSAC++ (`ExactFastRegistrar`: the paper's estimates bit
/// for bit, the runtime configuration's default) or geotrack's (`FastRegistrar`, `--fast`).
#pragma once

#include "geotrack/features/orb.hpp"
#include "geotrack/matching/binary_knn.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/registration/runner.hpp"
#include "geotrack/robust/fitter.hpp"
#include "geotrack/robust/opencv_fitter.hpp"

namespace geotrack::registration {

using FastRegistrar = Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::Fitter>;
/// `PaperRegistrar`'s estimates, bit for bit, with geotrack's exact ORB and matcher.
using ExactFastRegistrar = Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::OpenCvFitter>;

// Compiled once in geotrack::instances when it is linked (docs/architecture.md, "Compile cost").
#ifdef GEOTRACK_INSTANCES
extern template class Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::Fitter>;
extern template class Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::OpenCvFitter>;
#endif

}  // namespace geotrack::registration
