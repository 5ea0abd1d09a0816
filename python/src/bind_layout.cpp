// SPDX-License-Identifier: MIT
/// @file geotrack.layout_from_dataset and geotrack.sumo_scenario over the application layer's typed
/// calls (app::layout_from_dataset, app::sumo_scenario): LaneOptions (traffic::LaneDerivationOptions)
/// as a class whose keyword arguments are its fields, the derived lanes, movements and candidates
/// as plain data, the scenario's summary as its JSON text.
#include <filesystem>
#include <string>

#include "common.hpp"
#include "config_class.hpp"
#include "geotrack/app/layout.hpp"
#include "geotrack/app/sumo.hpp"

namespace geotrack::python {

namespace {

void bind_lane_options(py::module_& m) {
  using C = traffic::LaneDerivationOptions;
  ConfigClass<C>(m, "LaneOptions", "How lanes are derived from trajectories (docs/layouts.md); metres, degrees, km/h.")
      .field("gsd_m_per_px", &C::gsd_m_per_px, "Orthophoto m/px; default 0 = from the Ortho and Local columns")
      .field("step_m", &C::step_m, "Paths resampled every step (m); default 1")
      .field("moving_kmh", &C::moving_kmh, "Rows at or above this speed trace lanes (km/h); default 5")
      .field("standing_kmh", &C::standing_kmh, "Rows below this speed stand, for stop lines (km/h); default 2")
      .field("cell_m", &C::cell_m, "Cell of the flow density (m); default 0.25")
      .field("heading_bins", &C::heading_bins, "Direction bins of the density; default 24")
      .field("heading_tolerance_deg", &C::heading_tolerance_deg, "Directions within this are one flow; default 20")
      .field("turn_deg", &C::turn_deg, "A path turning more than turn_deg over turn_m traces no lane; default 10")
      .field("turn_m", &C::turn_m, "See turn_deg (m); default 10")
      .field("bandwidth_m", &C::bandwidth_m, "Sd of the mean shift's kernel across the flow (m); default 0.5")
      .field("window_m", &C::window_m, "Half-length of the kernel along the flow (m); default 4")
      .field("max_shift_m", &C::max_shift_m, "A seed moves at most this far across the flow (m); default 2")
      .field("iterations", &C::iterations, "Mean-shift steps; default 20")
      .field("crossing_deg", &C::crossing_deg, "Flows crossing at more than this mark the intersection; default 45")
      .field("crossing_radius_m", &C::crossing_radius_m, "Cell of the crossing test (m); default 3")
      .field("crossing_min_vehicles", &C::crossing_min_vehicles, "Vehicles each crossing flow needs; default 3")
      .field("link_m", &C::link_m, "Seeds this close along the flow join one lane (m); default 1.1")
      .field("link_across_m", &C::link_across_m, "Seeds this close across the flow join one lane (m); default 0.3")
      .field("gap_m", &C::gap_m, "Pieces of a lane this far apart end to end are joined (m); default 8")
      .field("queue_gap_m", &C::queue_gap_m, "A lane goes on through queued vehicles this far apart (m); default 10")
      .field("min_vehicles", &C::min_vehicles, "Distinct vehicles a lane needs; default 10")
      .field("min_length_m", &C::min_length_m, "Length a lane needs (m); default 15")
      .field("default_width_m", &C::default_width_m, "Width when no lane has a neighbour (m); default 3.2")
      .field("min_width_m", &C::min_width_m, "Widths are clamped to at least this (m); default 2.4")
      .field("max_width_m", &C::max_width_m, "Widths are clamped to at most this (m); default 4.6")
      .field("stop_cluster_m", &C::stop_cluster_m, "Fronts this close make the stop line (m); default 3")
      .field("min_stop_vehicles", &C::min_stop_vehicles, "Vehicles a stop line needs; default 3")
      .field("stop_search_m", &C::stop_search_m, "Stop lines are searched this far beyond a lane's end (m); default 20")
      .field("min_run_m", &C::min_run_m, "A vehicle is on a lane after this much of its path in it (m); default 5")
      .field("straight_deg", &C::straight_deg, "|heading change| below this is straight; default 30")
      .field("right_hand_traffic", &C::right_hand_traffic,
             "Lane 1 is the leftmost in the travel direction; default True")
      .field("max_site_residual_m", &C::max_site_residual_m,
             "RMS of the Ortho -> Local affine fit above this = several sites (m); default 2");
}

py::list points(const std::vector<Vec2>& ps) {
  py::list l;
  for (const auto& p : ps) l.append(py::make_tuple(p.x(), p.y()));
  return l;
}

py::dict to_python(const app::LayoutFromDatasetResult& r) {
  const auto& d = r.lanes;
  const double gsd = d.gsd_m_per_px;
  py::list lanes, movements, rejected;
  for (const auto& l : d.lanes) {
    py::dict x;
    x["section"] = l.section, x["lane"] = l.number, x["inbound"] = l.inbound;
    x["width_m"] = l.width_px * gsd, x["length_m"] = l.length_px() * gsd, x["vehicles"] = l.vehicles;
    x["stop_line_m"] = l.stop_s_px * gsd, x["stop_vehicles"] = l.stop_vehicles;
    x["centre_px"] = points(l.centre_px);
    lanes.append(x);
  }
  for (const auto& mv : d.movements) {
    py::dict x;
    const auto name = [&](std::size_t i) { return d.lanes[i].section + ":" + std::to_string(d.lanes[i].number); };
    x["from"] = name(mv.from), x["to"] = name(mv.to), x["turn"] = traffic::to_string(mv.turn);
    x["vehicles"] = mv.vehicles, x["share"] = mv.share, x["path_px"] = points(mv.path_px);
    movements.append(x);
  }
  for (const auto& c : d.rejected) {
    py::dict x;
    x["x_px"] = c.centre_px.x(), x["y_px"] = c.centre_px.y(), x["heading_rad"] = c.heading_rad;
    x["length_m"] = c.length_m, x["vehicles"] = c.vehicles;
    rejected.append(x);
  }
  py::dict out;
  out["gsd_m_per_px"] = gsd, out["vehicles"] = d.vehicles, out["vehicles_on_lanes"] = d.vehicles_on_lanes;
  out["lanes"] = lanes, out["movements"] = movements, out["rejected"] = rejected;
  out["intersection_px"] = points(d.intersection_px);
  return out;
}

}  // namespace

void bind_layout(py::module_& m) {
  bind_lane_options(m);
  m.def(
      "_layout_from_dataset",
      [](const py::object& dataset, const py::object& layout, const py::object& segmentation, const py::object& geojson,
         double fps, const py::object& config, const py::kwargs& fields) {
        app::LayoutFromDatasetConfig c;
        c.dataset = path_text(dataset, "dataset");
        if (!layout.is_none()) c.layout_out = path_text(layout, "layout");
        if (!segmentation.is_none()) c.segmentation_out = path_text(segmentation, "segmentation");
        if (!geojson.is_none()) c.geojson_out = path_text(geojson, "geojson");
        c.fps = fps;
        if (!config.is_none()) c.lanes = config.cast<traffic::LaneDerivationOptions>();
        ConfigClass<traffic::LaneDerivationOptions>::set_fields(c.lanes, fields, "layout_from_dataset");
        app::LayoutFromDatasetResult r;
        {
          py::gil_scoped_release nogil;
          r = app::layout_from_dataset(c);
        }
        return to_python(r);
      },
      py::arg("dataset"), py::arg("layout") = py::none(), py::arg("segmentation") = py::none(),
      py::arg("geojson") = py::none(), py::arg("fps") = 30000.0 / 1001.0, py::arg("config") = py::none());

  bind_enum<exports::SumoSignals>(
      m, "SumoSignals", {exports::SumoSignals::automatic, exports::SumoSignals::fixed_time, exports::SumoSignals::none},
      "Signal control of a SUMO scenario: auto (fixed where two approaches have measured greens), fixed (a "
      "fixed-time programme fitted to the measured green starts) or none (a priority junction).");
  m.def(
      "_sumo_scenario",
      [](const py::object& dataset, const py::object& out, const std::string& stem, double fps,
         const py::object& signals, double yellow_s, double all_red_s, double phase_group_s, double speed_quantile,
         double tau_s, bool calibrate_headway, double min_gap_m, double drain_s, bool right_hand_traffic, bool run,
         const std::string& netconvert, const std::string& sumo, const py::object& config, const py::kwargs& fields) {
        app::SumoScenarioConfig c;
        c.dataset = path_text(dataset, "dataset"), c.out_dir = path_text(out, "out"), c.stem = stem;
        auto& o = c.sumo;
        o.fps = fps, o.signals = enum_argument<exports::SumoSignals>(signals, "signals");
        o.yellow_s = yellow_s, o.all_red_s = all_red_s, o.phase_group_s = phase_group_s;
        o.speed_quantile = speed_quantile, o.tau_s = tau_s, o.min_gap_m = min_gap_m, o.drain_s = drain_s;
        o.right_hand_traffic = right_hand_traffic;
        c.calibrate_headway = calibrate_headway, c.run = run, c.netconvert = netconvert, c.sumo_binary = sumo;
        if (!config.is_none()) c.lanes = config.cast<traffic::LaneDerivationOptions>();
        ConfigClass<traffic::LaneDerivationOptions>::set_fields(c.lanes, fields, "sumo_scenario");
        c.lanes.right_hand_traffic = right_hand_traffic;
        app::SumoScenarioResult r;
        {
          py::gil_scoped_release nogil;
          r = app::sumo_scenario(c);
        }
        py::dict files;
        const auto& f = r.files;
        for (const auto& [k, v] : {std::pair{"net", f.net},
                                   {"routes", f.routes},
                                   {"config", f.config},
                                   {"observed_fcd", f.observed_fcd},
                                   {"nodes", f.nodes},
                                   {"edges", f.edges},
                                   {"connections", f.connections},
                                   {"tllogic", f.tllogic}})
          files[k] = v.string();
        return py::make_tuple(app::sumo_summary(r).dump(), files);
      },
      py::arg("dataset"), py::arg("out"), py::arg("stem") = "site", py::arg("fps") = 30000.0 / 1001.0,
      py::arg("signals") = "auto", py::arg("yellow_s") = 3.0, py::arg("all_red_s") = 2.0,
      py::arg("phase_group_s") = 3.0, py::arg("speed_quantile") = 0.95, py::arg("tau_s") = 0.0,
      py::arg("calibrate_headway") = true, py::arg("min_gap_m") = 2.0, py::arg("drain_s") = 120.0,
      py::arg("right_hand_traffic") = true, py::arg("run") = true, py::arg("netconvert") = "netconvert",
      py::arg("sumo") = "sumo", py::arg("config") = py::none());
}

}  // namespace geotrack::python
