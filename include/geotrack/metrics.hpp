// SPDX-License-Identifier: MIT
/// @file Umbrella header of the metrics stage.
#pragma once

#include "geotrack/metrics/registration.hpp"
