// SPDX-License-Identifier: MIT
/// @file Umbrella header of the registration stage (paper §3.4: masks, Registrar, stabilisation).
#pragma once

#include "geotrack/registration/any_registrar.hpp"
#include "geotrack/registration/concepts.hpp"
#include "geotrack/registration/config.hpp"
#include "geotrack/registration/fast_registrar.hpp"
#include "geotrack/registration/georegistration.hpp"
#include "geotrack/registration/make_registrar.hpp"
#include "geotrack/registration/mask.hpp"
#include "geotrack/registration/options.hpp"
#include "geotrack/registration/reference_frame.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/registration/report.hpp"
#include "geotrack/registration/runner.hpp"
#include "geotrack/registration/stabilize.hpp"
