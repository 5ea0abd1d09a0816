// SPDX-License-Identifier: MIT
/// @file Umbrella header of the measures stage: gates and zones, crossings, journeys, counts and
/// OD matrices, stops, queues, signal timings, control delay and level of service, Edie's flow,
/// density and speed, traffic conflicts, gap acceptance (docs/measures.md). Eigen, nlohmann-json and the standard
/// library.
#pragma once

#include "geotrack/measures/capacity.hpp"
#include "geotrack/measures/conflicts.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/delay.hpp"
#include "geotrack/measures/edie.hpp"
#include "geotrack/measures/gate_file.hpp"
#include "geotrack/measures/gaps.hpp"
#include "geotrack/measures/gates.hpp"
#include "geotrack/measures/queues.hpp"
#include "geotrack/measures/signals.hpp"
#include "geotrack/measures/stops.hpp"
#include "geotrack/measures/tables.hpp"
