// SPDX-License-Identifier: MIT
/// @file Binding of the georeference stage (paper §3.5-3.6): geotrack.georeference runs the
/// program's stage (georeference.hpp: the chain, kinematics, dimensions, output filter) on a
/// track table and returns the dataset table's columns.
#include "common.hpp"
#include "georeference.hpp"
#include "track_table.hpp"

namespace geotrack::python {

void bind_georeference(py::module_& m) {
  m.def("_options_georeference", [] {
    CLI::App app;
    cli::GeoreferenceArgs a;
    cli::add_georeference_options(&app, a);
    return option_table(app, {"config"});
  });
  m.def(
      "_georeference",
      [](const py::object& tracks, const py::object& vid_transf, const py::object& geo_transf,
         const py::object& ortho_params, const py::object& flight_log, const py::object& segmentation,
         const py::object& config, const py::kwargs& kwargs) {
        cli::GeoreferenceArgs a;
        {
          CLI::App app;
          cli::add_georeference_options(&app, a);
          parse_options(app, kwargs, "georeference");
        }
        std::optional<app::PipelineConfig> base;
        if (is_path(config))
          a.config = path_text(config, "config");
        else if (!config.is_none())
          base = pipeline_config(config);
        const PyTrackTable* table = nullptr;
        if (py::isinstance<PyTrackTable>(tracks))
          table = &tracks.cast<const PyTrackTable&>();
        else
          a.tracks = path_text(tracks, "tracks");
        std::optional<io::FrameHomographies> hs;
        std::string hs_label = "vid_transf";
        if (is_path(vid_transf)) {
          a.vid_transf = hs_label = path_text(vid_transf, "vid_transf");
        } else if (!vid_transf.is_none()) {
          if (!py::isinstance<py::dict>(vid_transf))
            throw py::type_error(
                "vid_transf: expected None, a _vid_transf.txt path or a mapping {frame: (3, 3)}, got " +
                type_name(vid_transf));
          hs.emplace();
          for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(vid_transf))
            (*hs)[k.cast<FrameIndex>()] = homography_from(v, "vid_transf[frame]");
        }
        std::optional<Homography> h;
        if (is_path(geo_transf))
          a.geo_transf = path_text(geo_transf, "geo_transf");
        else
          h = homography_from(geo_transf, "geo_transf");
        a.ortho_params = path_text(ortho_params, "ortho_params");
        if (!flight_log.is_none()) a.flight_log = path_text(flight_log, "flight_log");
        if (!segmentation.is_none()) a.segmentation = path_text(segmentation, "segmentation");

        traffic::DatasetTable d;
        FrameIndex missing = -1;
        {
          py::gil_scoped_release nogil;
          const app::PipelineConfig cfg = cli::georeference_config(a, base ? &*base : nullptr);
          (void)cli::parse_frame_size(a.frame_size);
          TrackTable read;
          if (!table) read = io::read_tracks(a.tracks);
          const TrackTable& t = table ? table->table : read;
          if (!a.vid_transf.empty()) hs = io::read_vid_transf(a.vid_transf);
          if (hs) missing = cli::first_frame_without_homography(t, *hs, cfg.georef.ref_frame);
          const geo::Chain chain = cli::georeference_chain(a, cfg, h);
          d = cli::georeference_tracks(t, a, cfg, chain);
        }
        if (missing >= 0 &&
            PyErr_WarnEx(
                PyExc_UserWarning,
                (hs_label + " has no homography for frame " + std::to_string(missing) + " of the tracks").c_str(),
                1) < 0)
          throw py::error_already_set();
        return dataset_columns(d);
      },
      py::arg("tracks"), py::kw_only(), py::arg("vid_transf") = py::none(), py::arg("geo_transf"),
      py::arg("ortho_params"), py::arg("flight_log") = py::none(), py::arg("segmentation") = py::none(),
      py::arg("config") = py::none(), "The columns of geotrack.georeference (see there).");
}

}  // namespace geotrack::python
