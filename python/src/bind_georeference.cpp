// SPDX-License-Identifier: MIT
/// @file Binding of the georeference stage (paper §3.5-3.6): geotrack.georeference fills the
/// typed app::GeoreferenceConfig from its keyword arguments (the program's option names, through
/// the program's own declarations in georeference.hpp) and runs app::georeference on a track
/// table, with any of the four tiers; it returns the dataset table's columns.
#include "common.hpp"
#include "georeference.hpp"
#include "geotrack/io/tracks.hpp"
#include "track_table.hpp"

namespace geotrack::python {

/// The keyword options of geotrack.georeference: every option of `geotrack georeference` but
/// the files the function takes by name (and --config, which it takes as a path or a mapping).
void add_georeference_keywords(CLI::App& app, app::GeoreferenceConfig& g, std::string& config_file) {
  cli::add_geo_source_option(&app, g);
  cli::add_georeference_options(&app, g, config_file);
  cli::add_tier_options(&app, g);
}

void bind_georeference(py::module_& m) {
  m.def("_options_georeference", [] {
    CLI::App app;
    app::GeoreferenceConfig g;
    std::string config_file;
    add_georeference_keywords(app, g, config_file);
    return option_table(app, {"config"});
  });
  m.def(
      "_georeference",
      [](const py::object& tracks, const py::object& vid_transf, const py::object& geo_transf,
         const py::object& ortho_params, const py::object& flight_log, const py::object& segmentation,
         const py::object& config, const py::kwargs& kwargs) {
        app::GeoreferenceConfig g;
        {
          CLI::App app;
          std::string config_file;  // config= is the function's own argument
          add_georeference_keywords(app, g, config_file);
          parse_options(app, kwargs, "georeference");
        }
        g.pipeline = pipeline_config(config);
        const PyTrackTable* table = nullptr;
        if (py::isinstance<PyTrackTable>(tracks))
          table = &tracks.cast<const PyTrackTable&>();
        else
          g.tracks = path_text(tracks, "tracks");
        std::optional<io::FrameHomographies> hs;
        std::string hs_label = "vid_transf";
        if (is_path(vid_transf)) {
          hs_label = path_text(vid_transf, "vid_transf");
          g.vid_transf = hs_label;
        } else if (!vid_transf.is_none()) {
          if (!py::isinstance<py::dict>(vid_transf))
            throw py::type_error(
                "vid_transf: expected None, a _vid_transf.txt path or a mapping {frame: (3, 3)}, got " +
                type_name(vid_transf));
          hs.emplace();
          for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(vid_transf))
            (*hs)[k.cast<FrameIndex>()] = homography_from(v, "vid_transf[frame]");
        }
        if (is_path(geo_transf))
          g.geo_transf = path_text(geo_transf, "geo_transf");
        else if (!geo_transf.is_none())
          g.ref_to_ortho = homography_from(geo_transf, "geo_transf");
        if (!ortho_params.is_none()) g.ortho_params = path_text(ortho_params, "ortho_params");
        if (!flight_log.is_none()) g.flight_log = path_text(flight_log, "flight_log");
        if (!segmentation.is_none()) g.segmentation = path_text(segmentation, "segmentation");

        app::GeoreferenceResult r;
        FrameIndex missing = -1;
        {
          py::gil_scoped_release nogil;
          app::validate(g);
          const app::PipelineConfig cfg = app::effective_pipeline(g);
          TrackTable read;
          if (!table) read = io::read_tracks(g.tracks.string());
          const TrackTable& t = table ? table->table : read;
          if (hs) missing = app::first_frame_without_homography(t, *hs, cfg.georef.ref_frame);
          r = app::georeference(t, g);
          if (r.frame_without_homography >= 0) missing = r.frame_without_homography;
        }
        auto warn = [](const std::string& text) {
          if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) < 0) throw py::error_already_set();
        };
        if (missing >= 0) warn(hs_label + " has no homography for frame " + std::to_string(missing) + " of the tracks");
        for (const std::string& w : r.warnings) warn(w);
        py::dict provenance = py::module_::import("json").attr("loads")(r.provenance.dump());
        return py::make_tuple(dataset_columns(r.dataset), provenance);
      },
      py::arg("tracks"), py::kw_only(), py::arg("vid_transf") = py::none(), py::arg("geo_transf") = py::none(),
      py::arg("ortho_params") = py::none(), py::arg("flight_log") = py::none(), py::arg("segmentation") = py::none(),
      py::arg("config") = py::none(), "The columns and the tier's provenance of geotrack.georeference (see there).");
}

}  // namespace geotrack::python
