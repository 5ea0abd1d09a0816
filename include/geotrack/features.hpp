// SPDX-License-Identifier: MIT
/// @file Umbrella header of the features stage (keypoint detectors for registration, paper §3.4.1).
#pragma once

#include "geotrack/features/concepts.hpp"
#include "geotrack/features/opencv_detectors.hpp"
#include "geotrack/features/orb.hpp"
#include "geotrack/features/threshold_models.hpp"
#include "geotrack/features/types.hpp"
