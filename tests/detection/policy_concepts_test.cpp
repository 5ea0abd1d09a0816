// SPDX-License-Identifier: MIT
/// @file The shipped object detectors satisfy detection::ObjectDetector (the checks live here, not in the headers, so
/// that a translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/detection.hpp"

static_assert(geotrack::detection::ObjectDetector<geotrack::detection::OnnxYoloDetector>);
static_assert(geotrack::detection::ObjectDetector<geotrack::detection::ReplayDetector>);
