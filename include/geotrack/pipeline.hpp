// SPDX-License-Identifier: MIT
/// @file Umbrella header of the pipeline stage: the Pipeline facade, frame sources and sinks.
#pragma once

#include "geotrack/pipeline/concepts.hpp"
#include "geotrack/pipeline/detect_ahead.hpp"
#include "geotrack/pipeline/paper.hpp"
#include "geotrack/pipeline/pipeline.hpp"
#include "geotrack/pipeline/sink.hpp"
#include "geotrack/pipeline/video.hpp"
