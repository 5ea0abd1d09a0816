// SPDX-License-Identifier: MIT
/// @file Umbrella header of the metrics stage: registration accuracy (HEA, MIoU, corner error),
/// MOT metrics (CLEAR-MOT, Identity, HOTA), probe-vehicle comparison, GCP validation.
#pragma once

#include "geotrack/metrics/gcp.hpp"
#include "geotrack/metrics/mot.hpp"
#include "geotrack/metrics/probe.hpp"
#include "geotrack/metrics/registration.hpp"
