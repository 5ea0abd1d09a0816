// SPDX-License-Identifier: MIT
/// @file Umbrella header of the geo stage (the only GeographicLib user).
#pragma once

#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/crs.hpp"
#include "geotrack/geo/ortho.hpp"
