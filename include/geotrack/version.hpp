// SPDX-License-Identifier: MIT
/// @file The library version, the one source CMake reads it from.
#pragma once

#define GEOTRACK_VERSION_MAJOR 0
#define GEOTRACK_VERSION_MINOR 1
#define GEOTRACK_VERSION_PATCH 0
#define GEOTRACK_VERSION_STRING "0.1.0"
