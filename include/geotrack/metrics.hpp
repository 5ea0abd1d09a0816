// SPDX-License-Identifier: MIT
/// @file Umbrella header of the metrics stage (no OpenCV): detection (AP, confusion, centre error),
/// distributions (histograms, KL divergence), MOT (CLEAR-MOT, Identity, HOTA).
#pragma once

#include "geotrack/metrics/detection.hpp"
#include "geotrack/metrics/distribution.hpp"
#include "geotrack/metrics/mot.hpp"
