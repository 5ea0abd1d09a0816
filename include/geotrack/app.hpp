// SPDX-License-Identifier: MIT
/// @file Umbrella header of the application layer: the typed configurations (loaded from the
/// reference's YAML keys and the presets), the run-time choice of tracker and georeferencing tier,
/// and the drivers the program and the Python package call (extract, georeference, batch, register,
/// track, the detection and MOT evaluations, synth, sweep, layout, measures, checkpoints, progress). Link
/// `geotrack::app` (it adds yaml-cpp and the generated preset header).
#pragma once

#include "geotrack/app/batch.hpp"
#include "geotrack/app/batch_inputs.hpp"
#include "geotrack/app/batch_records.hpp"
#include "geotrack/app/checkpointing.hpp"
#include "geotrack/app/config.hpp"
#include "geotrack/app/config_keys.hpp"
#include "geotrack/app/evaluate.hpp"
#include "geotrack/app/extract.hpp"
#include "geotrack/app/extract_summary.hpp"
#include "geotrack/app/georeference.hpp"
#include "geotrack/app/layout.hpp"
#include "geotrack/app/measures.hpp"
#include "geotrack/app/outputs.hpp"
#include "geotrack/app/overrides.hpp"
#include "geotrack/app/presets.hpp"
#include "geotrack/app/progress.hpp"
#include "geotrack/app/register.hpp"
#include "geotrack/app/shards.hpp"
#include "geotrack/app/sweep.hpp"
#include "geotrack/app/sweep_plot.hpp"
#include "geotrack/app/synth.hpp"
#include "geotrack/app/track.hpp"
#include "geotrack/app/tracker.hpp"
