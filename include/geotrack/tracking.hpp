// SPDX-License-Identifier: MIT
/// @file Umbrella header of the tracking stage (Eigen and the standard library only; the OpenCV
/// sparse-optical-flow GMC is in geotrack/tracking/sparse_gmc.hpp).
#pragma once

#include "geotrack/core/lapjv.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/embedding.hpp"
#include "geotrack/tracking/fasttracker.hpp"
#include "geotrack/tracking/gmc.hpp"
#include "geotrack/tracking/kalman.hpp"
#include "geotrack/tracking/ocsort.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "geotrack/tracking/tracktrack.hpp"
#include "geotrack/tracking/types.hpp"
