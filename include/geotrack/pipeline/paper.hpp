// SPDX-License-Identifier: MIT
/// @file The paper's configuration of the pipeline as type aliases: BoT-SORT with sparse optical
/// flow camera-motion compensation (§3.3) and the ORB / brute force / MAGSAC++ registrar (§3.4).
#pragma once

#include "geotrack/pipeline/pipeline.hpp"
#include "geotrack/registration/any_registrar.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/tracking/gmc.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"

namespace geotrack::pipeline {

/// The paper's pipeline (§3.2-3.4) around the caller's detector: BoT-SORT + sparse optical flow
/// GMC (Ultralytics 8.0.x defaults), ORB 2000/4000 + BF + ratio 0.9 + MAGSAC++ 2 px registration.
template <detection::ObjectDetector TDetector>
using PaperPipeline = Pipeline<TDetector, tracking::BotSort<tracking::SparseOptFlowGmc>, registration::PaperRegistrar>;

/// The toolkit's cheaper variant: the tracker's camera motion is derived from the stabilisation
/// homographies (one registration per frame serves both; an explicit option, not the paper's).
template <detection::ObjectDetector TDetector>
using SharedRegistrationPipeline =
    Pipeline<TDetector, tracking::BotSort<tracking::RegistrarGmc>, registration::PaperRegistrar>;

/// The pipeline with a run-time registrar (policies chosen from the configuration).
template <detection::ObjectDetector TDetector, TrackerPolicy TTracker>
using ConfiguredPipeline = Pipeline<TDetector, TTracker, registration::AnyRegistrar>;

}  // namespace geotrack::pipeline
