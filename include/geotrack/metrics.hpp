// SPDX-License-Identifier: MIT
/// @file Umbrella header of the metrics stage (MOT part: CLEAR-MOT, Identity, HOTA).
#pragma once

#include "geotrack/metrics/mot.hpp"
