// SPDX-License-Identifier: MIT
/// @file The campaign's OpenCV trial registrar satisfies campaign::FeatureTrialRegistrar (the checks live here, not in
/// the headers, so that a translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/campaign.hpp"

static_assert(geotrack::campaign::FeatureTrialRegistrar<geotrack::campaign::OpenCvTrialRegistrar>);
