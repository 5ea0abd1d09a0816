// SPDX-License-Identifier: MIT
/// @file Umbrella header of the core stage (Eigen and the standard library only).
#pragma once

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/version.hpp"
