// SPDX-License-Identifier: MIT
/// @file The shipped feature detectors satisfy features::FeatureDetector (the checks live here, not in the headers, so
/// that a translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/features.hpp"

static_assert(geotrack::features::FeatureDetector<geotrack::features::Orb>);
static_assert(geotrack::features::FeatureDetector<geotrack::features::Sift>);
static_assert(geotrack::features::FeatureDetector<geotrack::features::RootSift>);
static_assert(geotrack::features::FeatureDetector<geotrack::features::Brisk>);
static_assert(geotrack::features::FeatureDetector<geotrack::features::Kaze>);
static_assert(geotrack::features::FeatureDetector<geotrack::features::Akaze>);
static_assert(geotrack::features::FeatureDetector<geotrack::features::SimdOrb>);
