// SPDX-License-Identifier: MIT
/// @file A site's lanes derived from its trajectories as a typed library call (docs/layouts.md):
/// a dataset CSV -> lanes, sections, the intersection area, stop lines and turning movements
/// (traffic::derive_lanes), written as the geo-trax road segmentation (what `georeference
/// --segmentation` reads), as a layout file (what `synth --layout` flies over) and as GeoJSON for
/// QGIS, each atomically.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "geotrack/exports/lanes_geojson.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/segmentation.hpp"
#include "geotrack/sim/layout_file.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::app {

/// What `geotrack layout --from-dataset` does. Empty output paths are not written.
struct LayoutFromDatasetConfig {
  std::filesystem::path dataset;         ///< the dataset CSV (one site: one orthophoto)
  traffic::LaneDerivationOptions lanes;  ///< the derivation's options (defaults: docs/layouts.md)
  double fps = 30000.0 / 1001.0;         ///< frame rate of the dataset (frames/s) for the flows, > 0
  std::string scene_name;                ///< scene name in the layout file; '' = the dataset's stem
  /// The orthophoto the coordinates refer to (px); 0 = the extent of the dataset's Ortho_X/Y.
  double scene_width_px = 0, scene_height_px = 0;
  std::filesystem::path layout_out;        ///< layout file ('' = none)
  std::filesystem::path segmentation_out;  ///< road segmentation CSV ('' = none)
  std::filesystem::path geojson_out;       ///< GeoJSON in WGS84 ('' = none)
};

struct LayoutFromDatasetResult {
  traffic::LaneDerivation lanes;
  sim::DerivedLayout layout;  ///< the layout file's contents
  RoadSegmentation segmentation;
};

/// The lanes of the dataset read from `path` (traffic::derive_lanes).
/// @throws Error naming `path` for a dataset from several sites, invalid options or a dataset in
/// which no lane was found (with the candidates' count and the thresholds).
[[nodiscard]] inline traffic::LaneDerivation derive_site_lanes(const DatasetTable& d,
                                                               const traffic::LaneDerivationOptions& o,
                                                               const std::filesystem::path& path) {
  traffic::LaneDerivation lanes;
  try {
    lanes = traffic::derive_lanes(d, o);
  } catch (const Error& e) {
    throw make_error({path.string()}, e.what());
  }
  if (lanes.lanes.empty())
    throw make_error({path.string()}, "no lane found: " + std::to_string(lanes.vehicles) + " moving vehicles, " +
                                          std::to_string(lanes.rejected.size()) + " candidate lanes with fewer than " +
                                          std::to_string(o.min_vehicles) + " vehicles or shorter than " +
                                          value_text(o.min_length_m) +
                                          " m (lower --min-vehicles for a short recording)");
  return lanes;
}

/// Reads the dataset, derives its lanes and writes the outputs asked for.
/// @throws Error for an unreadable dataset, one from several sites, invalid options, a dataset in
/// which no lane was found (nothing is written then) or an I/O failure.
[[nodiscard]] inline LayoutFromDatasetResult layout_from_dataset(const LayoutFromDatasetConfig& c) {
  const DatasetTable d = io::read_dataset(c.dataset);
  LayoutFromDatasetResult r;
  r.lanes = derive_site_lanes(d, c.lanes, c.dataset);
  double w = c.scene_width_px, h = c.scene_height_px;
  for (std::size_t i = 0; i < d.size() && (c.scene_width_px == 0 || c.scene_height_px == 0); ++i)
    if (std::isfinite(d.ortho_x[i]) && std::isfinite(d.ortho_y[i])) {
      if (c.scene_width_px == 0) w = std::max(w, std::ceil(d.ortho_x[i]));
      if (c.scene_height_px == 0) h = std::max(h, std::ceil(d.ortho_y[i]));
    }
  r.layout = sim::layout_from_lanes(r.lanes, {.fps = c.fps, .width_px = w, .height_px = h});
  r.layout.spec.scene = c.scene_name.empty() ? c.dataset.stem().string() : c.scene_name;
  r.segmentation = traffic::to_segmentation(r.lanes);
  if (!c.layout_out.empty()) sim::write_layout(c.layout_out, r.layout.spec);
  if (!c.segmentation_out.empty()) io::write_segmentation(c.segmentation_out, r.segmentation);
  if (!c.geojson_out.empty()) exports::write_lanes_geojson(c.geojson_out, r.lanes, d);
  return r;
}

}  // namespace geotrack::app
