// SPDX-License-Identifier: MIT
/// @file The shipped descriptor matchers satisfy their concepts (the checks live here, not in the headers, so that a
/// translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/matching.hpp"

static_assert(geotrack::matching::DescriptorMatcher<geotrack::matching::FlannMatcher>);
static_assert(geotrack::matching::CrossCheckMatcher<geotrack::matching::BruteForceMatcher>);
static_assert(geotrack::matching::DescriptorMatcher<geotrack::matching::BinaryKnnMatcher>);
static_assert(geotrack::matching::DescriptorMatcher<geotrack::matching::FloatKnnMatcher>);
