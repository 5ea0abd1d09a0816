// SPDX-License-Identifier: MIT
/// @file Umbrella header of the traffic stage (Eigen and the standard library only).
#pragma once

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/lanes.hpp"
#include "geotrack/core/timestamps.hpp"
#include "geotrack/traffic/class_vote.hpp"
#include "geotrack/traffic/concepts.hpp"
#include "geotrack/traffic/dimensions.hpp"
#include "geotrack/traffic/error_draws.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/interpolation.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/lane_derivation.hpp"
#include "geotrack/traffic/lane_relations.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "geotrack/traffic/short_tracks.hpp"
#include "geotrack/traffic/simplify.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/standstill.hpp"
#include "geotrack/traffic/surrogate_safety.hpp"
#include "geotrack/traffic/uncertainty.hpp"
#include "geotrack/traffic/visibility.hpp"
