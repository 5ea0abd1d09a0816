// SPDX-License-Identifier: MIT
/// @file The fast policy set: ORB (as the paper), geotrack's exact SIMD Hamming matcher (same
/// matches as OpenCV's brute force) and geotrack's MAGSAC++ fitter.
#pragma once

#include "geotrack/matching/binary_knn.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/registration/runner.hpp"
#include "geotrack/robust/fitter.hpp"

namespace geotrack::registration {

static_assert(matching::DescriptorMatcher<matching::BinaryKnnMatcher>);
using FastRegistrar = Registrar<features::Orb, matching::BinaryKnnMatcher, robust::Fitter>;
static_assert(SharedReferenceRegistrar<FastRegistrar>);
static_assert(SharedReferenceRegistrar<PaperRegistrar>);

}  // namespace geotrack::registration
