// SPDX-License-Identifier: MIT
/// @file Umbrella header of the metrics stage (no OpenCV).
#pragma once

#include "geotrack/metrics/detection.hpp"
#include "geotrack/metrics/distribution.hpp"
