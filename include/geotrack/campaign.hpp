// SPDX-License-Identifier: MIT
/// @file Umbrella header of the campaign stage: distortions, sweep specifications, scenes, the
/// grid runner and its results (paper §3.4.3).
#pragma once

#include "geotrack/campaign/distortion.hpp"
#include "geotrack/campaign/registrar_factory.hpp"
#include "geotrack/campaign/results.hpp"
#include "geotrack/campaign/runner.hpp"
#include "geotrack/campaign/scenes.hpp"
#include "geotrack/campaign/spec.hpp"
