// SPDX-License-Identifier: MIT
/// @file The shipped smoothers and dimension estimators satisfy their concepts (the checks live here, not in the
/// headers, so that a translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/traffic.hpp"

static_assert(geotrack::traffic::DimensionEstimator<geotrack::traffic::AzimuthFilterEstimator>);
static_assert(geotrack::traffic::DimensionEstimator<geotrack::traffic::NaiveDimensionEstimator>);
static_assert(geotrack::traffic::smoothing::Smoother<geotrack::traffic::smoothing::Gaussian>);
static_assert(geotrack::traffic::smoothing::Smoother<geotrack::traffic::smoothing::SavitzkyGolay>);
