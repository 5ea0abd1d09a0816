// SPDX-License-Identifier: MIT
/// @file The robust stage's shipped policies satisfy their concepts (the checks live here, not in the headers, so that
/// a translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/robust.hpp"

static_assert(geotrack::robust::Scorer<geotrack::robust::MsacScorer>);
static_assert(geotrack::robust::Scorer<geotrack::robust::MagsacScorer>);
static_assert(geotrack::robust::Sampler<geotrack::robust::UniformSampler>);
static_assert(geotrack::robust::Sampler<geotrack::robust::ProsacSampler>);
static_assert(geotrack::robust::WeightedRefit<geotrack::robust::HomographyEstimator> &&
              geotrack::robust::SampleCheck<geotrack::robust::HomographyEstimator>);
static_assert(geotrack::robust::WeightedRefit<geotrack::robust::AffineEstimator> &&
              geotrack::robust::SampleCheck<geotrack::robust::AffineEstimator>);
static_assert(geotrack::robust::WeightedRefit<geotrack::robust::SimilarityEstimator> &&
              geotrack::robust::SampleCheck<geotrack::robust::SimilarityEstimator>);
static_assert(geotrack::robust::RobustFitter<geotrack::robust::Fitter>);
