// SPDX-License-Identifier: MIT
/// @file Umbrella header of the wrangling stage: footage preparation and data-quality checks
/// (paper §3.1 and Appendix C). Needs OpenCV-free FFmpeg libraries (geotrack::media).
#pragma once

#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/clips.hpp"
#include "geotrack/wrangling/dataset_checks.hpp"
#include "geotrack/wrangling/findings.hpp"
#include "geotrack/wrangling/hover.hpp"
#include "geotrack/wrangling/log_checks.hpp"
#include "geotrack/wrangling/remux.hpp"
