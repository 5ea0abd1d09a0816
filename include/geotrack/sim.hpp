// SPDX-License-Identifier: MIT
/// @file Umbrella header of the sim stage: synthetic drone flights with exact ground truth.
#pragma once

#include "geotrack/sim/camera_log.hpp"
#include "geotrack/sim/detector.hpp"
#include "geotrack/sim/drone.hpp"
#include "geotrack/sim/encounters.hpp"
#include "geotrack/sim/flight.hpp"
#include "geotrack/sim/georef.hpp"
#include "geotrack/sim/lanes.hpp"
#include "geotrack/sim/layout_file.hpp"
#include "geotrack/sim/output.hpp"
#include "geotrack/sim/render.hpp"
#include "geotrack/sim/scene.hpp"
#include "geotrack/sim/traffic_sim.hpp"
