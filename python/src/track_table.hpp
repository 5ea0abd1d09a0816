// SPDX-License-Identifier: MIT
/// @file The Python TrackTable: the geo-trax track table (geotrack::TrackTable) with what an
/// extraction knows besides (the stabilisation homographies, the video's size and rate, the run
/// summary).
#pragma once

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include <optional>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/pipeline/video.hpp"

namespace geotrack::python {

/// What `geotrack.extract` returns and `geotrack.georeference` takes.
struct PyTrackTable {
  TrackTable table;
  std::optional<io::FrameHomographies> ref_from_cur;  ///< per frame, from an extraction
  std::optional<pipeline::VideoInfo> video;           ///< the extracted video's size and rate
  nlohmann::json summary;                             ///< the run summary (null unless extracted)
};

/// The columns of a dataset table in the CSV's order, as [(name, values)]: integer and float
/// columns as owning numpy arrays, Timestamp and Road_Section as lists of str, Lane_Number as
/// float64 with NaN for none.
pybind11::list dataset_columns(const traffic::DatasetTable& d);

}  // namespace geotrack::python
