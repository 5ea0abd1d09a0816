// SPDX-License-Identifier: MIT
/// @file Umbrella header of the metrics stage (no OpenCV): registration accuracy (HEA, MIoU, corner
/// error), detection (AP, confusion, centre error), distributions (histograms, KL divergence), MOT
/// (CLEAR-MOT, Identity, HOTA), probe-vehicle comparison, GCP validation.
#pragma once

#include "geotrack/metrics/detection.hpp"
#include "geotrack/metrics/distribution.hpp"
#include "geotrack/metrics/gcp.hpp"
#include "geotrack/metrics/mot.hpp"
#include "geotrack/metrics/probe.hpp"
#include "geotrack/metrics/registration.hpp"
