// SPDX-License-Identifier: MIT
/// @file The program's figures draw through the application layer's gnuplot driver
/// (include/geotrack/app/gnuplot.hpp), by the names they have always used (`cli::plot::Script`).
#pragma once

#include "geotrack/app/gnuplot.hpp"

namespace geotrack::cli::plot {
using namespace ::geotrack::app::plot;  // NOLINT(google-build-using-namespace): the driver's names here too
}  // namespace geotrack::cli::plot
