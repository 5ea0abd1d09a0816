// SPDX-License-Identifier: MIT
/// @file What `geotrack measures` does (docs/measures.md): reads a dataset and its gates (a
/// GeoJSON file, or count lines at the lanes derived from the trajectories), finds every gate
/// crossing, joins tracks broken by identity switches, builds the journeys and counts them per
/// interval, gate pair, movement and class; finds the stops, the queues of every approach, the
/// signal timings (green starts, discharge headways, saturation flow per lane), the control delay
/// and level of service, Edie's flow, density and speed per derived lane and section, the traffic
/// conflicts (TTC, PET), gap acceptance at a conflict gate; writes the tables and figures, each
/// atomically.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geotrack/app/measures_plot.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/measures.hpp"
#include "geotrack/traffic/lane_derivation.hpp"
#include "geotrack/traffic/standstill.hpp"
#if GEOTRACK_HAVE_XLSX
#include "geotrack/measures/workbook.hpp"
#endif

namespace geotrack::app {

/// What `geotrack measures` does. Output files go to `output_dir` ('' = none written).
struct MeasuresConfig {
  std::filesystem::path dataset;  ///< the dataset CSV (one site)
  std::filesystem::path gates;    ///< GeoJSON gates; '' = count lines at the lanes derived from the dataset
  measures::GateCoordinates gate_coordinates = measures::GateCoordinates::automatic;
  traffic::LaneDerivationOptions lanes;  ///< the derivation, when there is no gate file
  measures::LaneGateOptions lane_gates;  ///< where the derived count lines lie
  double fps = 30000.0 / 1001.0;         ///< frame rate of the dataset (frames/s), > 0; default 29.97
  measures::CrossingOptions crossings;   ///< (its fps is set from `fps`)
  measures::JourneyOptions journeys;     ///< (its fps is set from `fps`)
  measures::CountOptions counts;
  /// Standing vehicles read 0 km/h before anything is measured (traffic::zero_standing_speeds; a
  /// dataset written with georef.filtering.zero_standing is unchanged by it): always applied.
  traffic::StandstillOptions standstill;
  measures::StopOptions stops;  ///< (its fps is set from `fps`)
  /// Queues and signal timings at the approaches (the gates that are journeys' entries); default on.
  bool signals = true;
  measures::QueueOptions queues;           ///< (its fps is set from `fps`)
  measures::SignalOptions signal_options;  ///< (its fps is set from `fps`)
  /// Capacity and v/c of the signalised approaches: their known timings, a given saturation flow.
  measures::CapacityOptions capacity;
  bool delay = true;              ///< control delay and level of service; default on
  measures::DelayOptions delays;  ///< (its fps is set from `fps`)
  bool edie = true;               ///< Edie's measures per derived lane and section (the lanes are derived for them)
  measures::EdieOptions edie_options;  ///< (its fps is set from `fps`); default 60 s intervals
  /// Gap acceptance at a conflict gate of the gate file (GapOptions::conflict_gate, with the major
  /// and minor streams' entry gates); default none (an empty conflict_gate).
  measures::GapOptions gaps;
  bool conflicts = true;                       ///< traffic conflicts (TTC and PET); default on
  measures::ConflictOptions conflict_options;  ///< (its fps is set from `fps`)
  /// counts.xlsx in output_dir, the count report's workbook (needs geotrack::xlsx, libxlsxwriter:
  /// without it a warning); default on.
  bool workbook = true;
  /// queues.png, discharge_headways.png, od_matrix.png, fundamental_diagram.png and conflicts.png in
  /// output_dir (gnuplot; without it a warning); default on.
  bool figures = true;
  MeasuresPlotOptions figure_options;
  std::filesystem::path output_dir;
};

struct MeasuresResult {
  std::vector<measures::Gate> gates;
  std::vector<measures::GateCrossing> crossings;
  measures::JourneySet journeys;
  measures::Counts counts;
  std::vector<measures::VehicleStop> stops;
  measures::Queues queues;                                    ///< empty without MeasuresConfig::signals
  measures::SignalTimings signals;                            ///< empty without MeasuresConfig::signals
  std::vector<measures::ApproachCapacity> capacities;         ///< empty without MeasuresConfig::signals
  measures::Delays delays;                                    ///< empty without MeasuresConfig::delay
  std::vector<measures::EdieCell> edie_lanes, edie_sections;  ///< empty without derived lanes
  measures::Conflicts conflicts;                              ///< empty without MeasuresConfig::conflicts
  measures::GapAcceptance gaps;                               ///< empty without MeasuresConfig::gaps.conflict_gate
  double edie_bin_s = 60;                                     ///< their interval (s)
  bool conflicts_measured = false;                            ///< MeasuresConfig::conflicts was on
  double recording_s = 0;                                     ///< time spanned by the dataset's frames (s)
  std::size_t standing_rows = 0;                              ///< rows whose speed the standstill detector set to 0
  std::vector<std::string> warnings;  ///< gates no vehicle crossed, an interval longer than the recording
  std::vector<std::filesystem::path> written;
  /// Stops counted (a vehicle standing from its first row is not one).
  [[nodiscard]] std::size_t stop_count() const {
    return static_cast<std::size_t>(
        std::count_if(stops.begin(), stops.end(), [](const auto& s) { return !s.at_start; }));
  }
};

/// The summary the program prints and writes as `summary.json`.
[[nodiscard]] inline nlohmann::ordered_json measures_summary(const MeasuresResult& r) {
  nlohmann::ordered_json j;
  const auto& c = r.counts;
  j["recording_s"] = r.recording_s;
  j["gates"] = r.gates.size();
  j["crossings"] = r.crossings.size();
  j["stops"] = r.stop_count();
  j["standing_rows"] = r.standing_rows;
  j["journeys"] = {{"complete", c.complete},
                   {"entry_only", c.entry_only},
                   {"exit_only", c.exit_only},
                   {"no_gate", c.no_gate},
                   {"joined_pieces", r.journeys.joins}};
  j["interval_s"] = c.bin_s;
  j["intervals"] = c.intervals;
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  j["heavy_vehicle_share"] = num(c.heavy_share);
  if (c.peak.found)
    j["peak_hour"] = {{"start_s", c.origin_s + static_cast<double>(c.peak.first_interval) * c.bin_s},
                      {"vehicles", c.peak.vehicles},
                      {"pcu", c.peak.pcu},
                      {"peak_hour_factor", num(c.peak.peak_hour_factor)},
                      {"heavy_vehicle_share", num(c.peak.heavy_share)}};
  else
    j["peak_hour"] = nullptr;
  if (!r.queues.approaches.empty() || !r.signals.greens.empty()) {
    auto approaches = nlohmann::ordered_json::array();
    for (const auto& a : r.queues.approaches) {
      std::size_t greens = 0;
      for (const auto& g : r.signals.greens) greens += g.gate == a.gate;
      auto lanes = nlohmann::ordered_json::array();
      for (const auto& l : r.signals.lanes)
        if (l.gate == a.gate && l.saturated_headways > 0)
          lanes.push_back({{"lane", l.lane},
                           {"saturated_headways", l.saturated_headways},
                           {"saturation_flow_vph", num(l.saturation_flow_vph)},
                           {"startup_lost_time_s", num(l.startup_lost_time_s)}});
      nlohmann::ordered_json x = {{"gate", measures::detail::gate_name(r.gates, a.gate)},
                                  {"max_queue_vehicles", a.max_vehicles},
                                  {"p95_back_of_queue_m", a.p95_back_m},
                                  {"spillback_s", a.spillback_s},
                                  {"greens", greens},
                                  {"saturated_lanes", lanes}};
      for (const auto& k : r.capacities)
        if (k.gate == a.gate) {
          x["volume_vph"] = k.volume_vph, x["saturation_flow_vph"] = num(k.saturation_flow_vph);
          x["cycle_s"] = num(k.cycle_s), x["cycle_given"] = k.cycle_given;
          x["effective_green_s"] = num(k.effective_green_s), x["capacity_vph"] = num(k.capacity_vph);
          x["v_c"] = num(k.v_c);
        }
      approaches.push_back(x);
    }
    j["approaches"] = approaches;
  }
  if (r.delays.intersection.vehicles > 0) {
    auto approaches = nlohmann::ordered_json::array();
    for (const auto& a : r.delays.approaches)
      approaches.push_back({{"gate", measures::detail::gate_name(r.gates, a.gate)},
                            {"vehicles", a.vehicles},
                            {"mean_delay_s", num(a.mean_delay_s)},
                            {"los", std::string(1, a.los)}});
    j["delay"] = {{"control", measures::to_string(r.delays.control)},
                  {"vehicles", r.delays.intersection.vehicles},
                  {"mean_delay_s", num(r.delays.intersection.mean_delay_s)},
                  {"los", std::string(1, r.delays.intersection.los)},
                  {"approaches", approaches}};
  }
  if (!r.gaps.drivers.empty() || !r.gaps.major_passages_s.empty()) {
    const auto& g = r.gaps;
    j["gap_acceptance"] = {{"major_passages", g.major_passages_s.size()},
                           {"minor_drivers_stopped", g.drivers.size()},
                           {"not_stopped", g.not_stopped},
                           {"used", g.used},
                           {"inconsistent", g.inconsistent},
                           {"critical_gap_mean_s", num(g.mean_s)},
                           {"critical_gap_mean_se_s", num(g.mean_se_s)},
                           {"critical_gap_median_s", num(g.median_s)},
                           {"critical_gap_median_se_s", num(g.median_se_s)},
                           {"log_sd", num(g.sigma)},
                           {"follow_up_s", num(g.follow_up_s)},
                           {"follow_up_sd_s", num(g.follow_up_sd_s)},
                           {"follow_ups", g.follow_ups}};
  }
  if (r.conflicts_measured) {
    const auto& cs = r.conflicts;
    const auto& o = cs.options;
    nlohmann::ordered_json types, severities;
    for (const auto t :
         {measures::ConflictType::rear_end, measures::ConflictType::lane_change, measures::ConflictType::crossing})
      types[measures::to_string(t)] = cs.count(t);
    for (const auto s :
         {measures::ConflictSeverity::low, measures::ConflictSeverity::medium, measures::ConflictSeverity::high})
      severities[measures::to_string(s)] = cs.count(s);
    j["conflicts"] = {{"conflicts", cs.list.size()},
                      {"by_type", types},
                      {"by_severity", severities},
                      {"ttc_s", o.ttc_s},
                      {"pet_s", o.pet_s},
                      {"min_closing_mps", o.min_closing_mps},
                      {"min_speed_mps", o.min_speed_mps},
                      {"rear_end_deg", o.rear_end_deg},
                      {"crossing_deg", o.crossing_deg},
                      {"high_s", o.high_s},
                      {"medium_s", o.medium_s},
                      {"overlapping_pair_frames", cs.overlapping_pair_frames}};
  }
  j["warnings"] = r.warnings;
  return j;
}

/// Reads the dataset and the gates, measures, writes the tables asked for.
/// @throws Error naming the file for an unreadable dataset or gate file, bad gates, invalid
/// options, a dataset in which no lane was found (without a gate file) or an I/O failure.
[[nodiscard]] inline MeasuresResult run_measures(const MeasuresConfig& c) {
  DatasetTable d = io::read_dataset(c.dataset);
  MeasuresResult r;
  r.standing_rows = traffic::zero_standing_speeds(d, c.fps, c.standstill);
  if (!c.gates.empty()) r.gates = measures::read_gates(c.gates, d, c.gate_coordinates);
  std::optional<traffic::LaneDerivation> lanes;
  std::string lanes_error;
  if (c.gates.empty() || c.edie) try {
      lanes = traffic::derive_lanes(d, c.lanes);
    } catch (const Error& e) {
      if (c.gates.empty()) throw make_error({c.dataset.string()}, e.what());
      lanes_error = e.what();
    }
  if (c.gates.empty()) {
    r.gates = measures::gates_from_lanes(*lanes, d, c.lane_gates);
    if (r.gates.empty())
      throw make_error({c.dataset.string()},
                       "no lane found to place count lines on (give --gates, or lower --min-vehicles for a short "
                       "recording)");
  }
  if (!d.empty()) {
    const auto [lo, hi] = std::minmax_element(d.frame.begin(), d.frame.end());
    r.recording_s = static_cast<double>(*hi - *lo + 1) / c.fps;
  }
  measures::CrossingOptions co = c.crossings;
  co.fps = c.fps;
  measures::JourneyOptions jo = c.journeys;
  jo.fps = c.fps;
  r.crossings = measures::find_crossings(d, r.gates, co);
  r.journeys = measures::build_journeys(d, r.gates, r.crossings, jo);
  r.counts = measures::count_journeys(r.journeys, c.counts);
  measures::StopOptions so = c.stops;
  so.fps = c.fps;
  r.stops = measures::find_stops(d, so);
  measures::attach_stops(r.journeys, r.stops);
  if (c.signals) {
    measures::QueueOptions qo = c.queues;
    qo.fps = c.fps;
    measures::SignalOptions sg = c.signal_options;
    sg.fps = c.fps;
    r.queues = measures::queue_lengths(d, r.gates, r.journeys, r.stops, qo);
    r.signals = measures::signal_timings(d, r.gates, r.crossings, r.journeys, r.stops, sg, so);
    if (r.recording_s > 0)
      r.capacities = measures::approach_capacities(r.gates, r.journeys, r.signals, r.recording_s, c.capacity);
    for (const auto& t : c.capacity.timings)
      if (std::none_of(r.capacities.begin(), r.capacities.end(),
                       [&](const auto& k) { return r.gates[static_cast<std::size_t>(k.gate)].name == t.approach; }))
        r.warnings.push_back("signal timing of " + t.approach + ": no green seen at this approach, no capacity");
  }
  if (!c.signals && !c.capacity.timings.empty())
    r.warnings.push_back("signal timings given without the signals (--no-signals): no capacity");
  if (c.delay) {
    measures::DelayOptions dopt = c.delays;
    dopt.fps = c.fps;
    r.delays = measures::control_delays(d, r.journeys, dopt);
    if (r.delays.movements_without_free_flow > 0)
      r.warnings.push_back(std::to_string(r.delays.movements_without_free_flow) + " movement(s) with fewer than " +
                           std::to_string(dopt.min_journeys) + " journeys: no delay for them");
  }
  if (c.edie) {
    if (lanes && !lanes->lanes.empty()) {
      measures::EdieOptions eo = c.edie_options;
      eo.fps = c.fps, r.edie_bin_s = eo.bin_s;
      const auto regions = measures::regions_from_lanes(*lanes, d);
      r.edie_lanes = measures::edie(d, regions, eo);
      r.edie_sections = measures::section_cells(regions, r.edie_lanes);
    } else {
      r.warnings.push_back("no Edie measures: no lane derived from the trajectories" +
                           (lanes_error.empty() ? std::string() : " (" + lanes_error + ")"));
    }
  }
  if (!c.gaps.conflict_gate.empty()) {
    if (c.gates.empty())
      throw make_error({"", 0, "conflict_gate"}, "gap acceptance needs a gate file with the conflict gate",
                       c.gaps.conflict_gate);
    r.gaps = measures::gap_acceptance(d, r.gates, r.journeys, r.stops, c.gaps, c.fps);
    if (r.gaps.used < 3)
      r.warnings.push_back("gap acceptance: " + std::to_string(r.gaps.used) +
                           " minor-stream driver(s) usable, no critical gap estimated");
  }
  if (c.conflicts) {
    measures::ConflictOptions cfo = c.conflict_options;
    cfo.fps = c.fps;
    r.conflicts = measures::find_conflicts(d, cfo);
    r.conflicts_measured = true;
  }
  std::vector<std::size_t> hits(r.gates.size(), 0);
  for (const auto& x : r.crossings) ++hits[x.gate];
  for (std::size_t g = 0; g < r.gates.size(); ++g)
    if (hits[g] == 0) r.warnings.push_back("gate " + r.gates[g].name + ": no vehicle crossed it");
  if (c.counts.bin_s > r.recording_s)
    r.warnings.push_back("the count interval (" + value_text(c.counts.bin_s) + " s) is longer than the recording (" +
                         value_text(r.recording_s) + " s): one partial interval");
  if (!r.counts.peak.found)
    r.warnings.push_back("no peak hour: the recording is shorter than an hour or the interval does not divide 60 min");
  if (!c.output_dir.empty()) {
    namespace fs = std::filesystem;
    fs::create_directories(c.output_dir);
    const auto put = [&](const char* name, const std::string& text) {
      write_file_atomic(c.output_dir / name, text);
      r.written.push_back(c.output_dir / name);
    };
    put("crossings.csv", measures::format_crossings(r.crossings, r.gates));
    put("journeys.csv", measures::format_journeys(r.journeys, r.gates));
    put("counts.csv", measures::format_counts(r.counts, r.gates));
    put("turning_movements.csv", measures::format_turning_table(r.counts, r.gates));
    put("turning_movements_pcu.csv", measures::format_turning_table(r.counts, r.gates, true));
    put("od_matrix.csv", measures::format_od_matrix(r.counts, r.gates));
    put("stops.csv", measures::format_stops(r.stops));
    if (c.signals) {
      put("queues.csv", measures::format_queues(r.queues, r.gates));
      put("queue_summary.csv", measures::format_queue_summary(r.queues, r.gates));
      put("greens.csv", measures::format_greens(r.signals, r.gates));
      put("discharges.csv", measures::format_discharges(r.signals, r.gates));
      put("saturation.csv", measures::format_saturation(r.signals, r.gates));
      put("capacity.csv", measures::format_capacity(r.capacities, r.gates));
    }
    if (c.signals && c.figures) try {
        if (!r.queues.approaches.empty()) {
          plot_queues(c.output_dir / "queues.png", r.queues, r.signals, r.gates, c.figure_options);
          r.written.push_back(c.output_dir / "queues.png");
        }
        if (!r.signals.discharges.empty()) {
          plot_discharge_headways(c.output_dir / "discharge_headways.png", r.signals, r.gates, c.figure_options);
          r.written.push_back(c.output_dir / "discharge_headways.png");
        }
      } catch (const Error& e) {
        r.warnings.push_back(std::string("no queue figures: ") + e.what());
      }
    if (c.delay) {
      put("delays.csv", measures::format_delays(r.delays, r.journeys, r.gates));
      put("delay_summary.csv", measures::format_delay_summary(r.delays, r.gates));
    }
    if (!r.edie_lanes.empty()) {
      put("edie_lanes.csv", measures::format_edie(r.edie_lanes, c.edie_options.bin_s));
      put("edie_sections.csv", measures::format_edie(r.edie_sections, c.edie_options.bin_s));
    }
    if (c.conflicts) put("conflicts.csv", measures::format_conflicts(r.conflicts));
    if (!c.gaps.conflict_gate.empty()) put("gaps.csv", measures::format_gaps(r.gaps));
    if (c.figures) try {
        if (r.counts.complete > 0) {
          plot_od_matrix(c.output_dir / "od_matrix.png", r.counts, r.gates, c.figure_options);
          r.written.push_back(c.output_dir / "od_matrix.png");
        }
        if (!r.edie_sections.empty()) {
          plot_fundamental_diagram(c.output_dir / "fundamental_diagram.png", r.edie_sections, r.edie_bin_s,
                                   c.figure_options);
          r.written.push_back(c.output_dir / "fundamental_diagram.png");
        }
      } catch (const Error& e) {
        r.warnings.push_back(std::string("no OD matrix or fundamental diagram figure: ") + e.what());
      }
    if (c.conflicts && c.figures) try {
        plot_conflict_map(c.output_dir / "conflicts.png", d, r.conflicts, r.gates, c.figure_options);
        r.written.push_back(c.output_dir / "conflicts.png");
      } catch (const Error& e) {
        r.warnings.push_back(std::string("no conflict map: ") + e.what());
      }
    if (const measures::SiteFrame frame = measures::site_frame(d); frame.lonlat_from_local.ok) {
      put("gates.geojson", measures::format_gates_geojson(r.gates, frame));
      if (c.conflicts) put("conflicts.geojson", measures::format_conflicts_geojson(r.conflicts, frame));
    }
    if (c.workbook) {
#if GEOTRACK_HAVE_XLSX
      measures::write_count_workbook(c.output_dir / "counts.xlsx", r.counts, r.gates, r.journeys,
                                     {.site = c.dataset.filename().string()});
      r.written.push_back(c.output_dir / "counts.xlsx");
#else
      r.warnings.push_back("no counts.xlsx: built without libxlsxwriter (geotrack::xlsx)");
#endif
    }
    put("summary.json", measures_summary(r).dump(2) + "\n");
  }
  return r;
}

}  // namespace geotrack::app
