// SPDX-License-Identifier: MIT
/// @file The fast policy set: ORB (as the paper), geotrack's exact SIMD Hamming matcher (same
/// matches as OpenCV's brute force) and geotrack's MAGSAC++ fitter.
#pragma once

#include "geotrack/matching/binary_knn.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/registration/runner.hpp"
#include "geotrack/robust/fitter.hpp"

namespace geotrack::registration {

using FastRegistrar = Registrar<features::Orb, matching::BinaryKnnMatcher, robust::Fitter>;

// Compiled once in geotrack::instances when it is linked (docs/architecture.md, "Compile cost").
#ifdef GEOTRACK_INSTANCES
extern template class Registrar<features::Orb, matching::BinaryKnnMatcher, robust::Fitter>;
#endif

}  // namespace geotrack::registration
