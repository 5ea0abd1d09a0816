// SPDX-License-Identifier: MIT
/// @file Umbrella header of the matching stage (descriptor matchers and match filters, paper §3.4.1).
#pragma once

#include "geotrack/matching/binary_knn.hpp"
#include "geotrack/matching/brute_force.hpp"
#include "geotrack/matching/concepts.hpp"
#include "geotrack/matching/filters.hpp"
#include "geotrack/matching/flann.hpp"
#include "geotrack/matching/float_knn.hpp"
#include "geotrack/matching/types.hpp"
