// SPDX-License-Identifier: MIT
/// @file The georeferencing chain satisfies traffic::Georeferencer (the checks live here, not in the headers, so that a
/// translation unit that includes a header does not instantiate the policies it does not use).
#include "geotrack/geo/chain.hpp"

static_assert(geotrack::traffic::Georeferencer<geotrack::geo::Chain>);
