// SPDX-License-Identifier: MIT
/// @file What `geotrack sumo` does (docs/layouts.md, "A SUMO scenario"): a dataset CSV -> its
/// lanes (traffic::derive_lanes) and green starts (measures::signal_timings) -> a SUMO scenario in
/// a folder: the plain network compiled by SUMO's netconvert (twice where the junction is
/// signalised: the programme's states are written against the first build's link indices), the
/// demand, a configuration, and the observed vehicles' FCD on the network's lanes; optionally
/// `sumo` runs it and the run is compared with the observation (teleports, collisions, green
/// starts, counts per movement), in `<stem>.summary.json`.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "geotrack/app/layout.hpp"
#include "geotrack/app/tools.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/exports/dataset_input.hpp"
#include "geotrack/exports/sumo_fcd.hpp"
#include "geotrack/exports/sumo_net.hpp"
#include "geotrack/exports/sumo_scenario.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/gate_file.hpp"
#include "geotrack/measures/gates.hpp"
#include "geotrack/measures/signals.hpp"
#include "geotrack/measures/stops.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/lane_derivation.hpp"
#include "geotrack/version.hpp"

namespace geotrack::app {

struct SumoScenarioConfig {
  std::filesystem::path dataset;         ///< the dataset CSV (one site)
  std::filesystem::path out_dir;         ///< the scenario's folder (created)
  std::string stem = "site";             ///< file names: STEM.net.xml, STEM.rou.xml, ...
  traffic::LaneDerivationOptions lanes;  ///< the lane derivation's options (docs/layouts.md)
  exports::SumoScenarioOptions sumo;     ///< the scenario's options (fps is the dataset's)
  measures::SignalOptions signal;        ///< how green starts are measured (its fps is set from sumo.fps)
  bool run = true;                       ///< run `sumo` on the scenario and compare it with the observation
  /// Where sumo.tau_s is 0: set the drivers' time headway from the measured saturation headways
  /// (exports::saturation_tau_s, clamped to [0.3, 3] s) where they were measured; default on.
  bool calibrate_headway = true;
  std::string netconvert = "netconvert", sumo_binary = "sumo";  ///< the programs (on PATH or paths)
};

struct SumoScenarioResult {
  traffic::LaneDerivation lanes;
  std::vector<measures::Gate> gates;  ///< the approaches' lines (signalised sites)
  measures::SignalTimings timings;    ///< the measured greens
  exports::SumoNetworkPlan network;
  std::optional<exports::SumoSignalPlan> signals;
  exports::SumoDemand demand;
  double tau_s = std::numeric_limits<double>::quiet_NaN();  ///< saturation_tau_s (NaN: not measured)
  exports::SumoNet net;                                     ///< the compiled network
  exports::SumoScenarioFiles files;
  std::size_t fcd_rows = 0, fcd_rows_on_lanes = 0;  ///< observed rows written, of them on a lane of the net
  /// The rows of the simulated vehicles (those that drove a derived lane: parked ones are not), of them on a lane.
  std::size_t fcd_simulated_rows = 0, fcd_simulated_rows_on_lanes = 0;
  std::optional<exports::SumoRunCheck> check;  ///< with run
  std::vector<std::string> notes;
};

/// The scenario's summary (what `<stem>.summary.json` holds).
[[nodiscard]] inline nlohmann::ordered_json sumo_summary(const SumoScenarioResult& r) {
  nlohmann::ordered_json j;
  j["geotrack"] = GEOTRACK_VERSION_STRING;
  j["lanes"] = r.lanes.lanes.size(), j["movements"] = r.lanes.movements.size();
  j["edges"] = r.network.edges.size(), j["connections"] = r.network.connections.size();
  j["signalised"] = r.network.signalised;
  if (r.signals) {
    nlohmann::ordered_json s;
    s["cycle_s"] = r.signals->cycle_s, s["offset_s"] = r.signals->offset_s, s["fit_rms_s"] = r.signals->fit_rms_s;
    s["greens"] = r.signals->greens;
    for (const auto& [arm, t] : r.signals->off_plan) s["off_plan"].push_back({{"approach", arm}, {"start_s", t}});
    for (const auto& [arm, t] : r.signals->arm_start_s) s["approach_start_s"][arm] = t;
    s["phases"] = r.signals->phases.size();
    j["signals"] = s;
  }
  j["vehicles"] = r.demand.trips.size(), j["vehicles_without_lane"] = r.demand.without_lane;
  j["tau_s"] = r.demand.tau_s;
  j["recording_s"] = r.demand.recording_s;
  j["fcd_rows"] = r.fcd_rows, j["fcd_rows_on_lanes"] = r.fcd_rows_on_lanes;
  const auto share = [](std::size_t a, std::size_t b) {
    return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  j["fcd_share_on_lanes"] = share(r.fcd_rows_on_lanes, r.fcd_rows);
  j["fcd_simulated_rows"] = r.fcd_simulated_rows, j["fcd_simulated_rows_on_lanes"] = r.fcd_simulated_rows_on_lanes;
  j["fcd_simulated_share_on_lanes"] = share(r.fcd_simulated_rows_on_lanes, r.fcd_simulated_rows);
  if (r.check) {
    const auto& c = *r.check;
    nlohmann::ordered_json k;
    k["loaded"] = c.statistics.loaded, k["inserted"] = c.statistics.inserted, k["arrived"] = c.arrived;
    k["teleports"] = c.statistics.teleports, k["collisions"] = c.statistics.collisions;
    k["emergency_stops"] = c.statistics.emergency_stops;
    for (const auto& g : c.greens)
      k["greens"].push_back({{"approach", g.arm},
                             {"observed", g.observed},
                             {"off_plan", g.off_plan},
                             {"within_1s", g.within_1s},
                             {"max_abs_error_s", g.max_abs_error_s},
                             {"mean_abs_error_s", g.mean_abs_error_s}});
    for (const auto& m : c.movements)
      k["movements"].push_back(
          {{"from", m.from},
           {"to", m.to},
           {"observed", m.observed},
           {"simulated", m.simulated},
           {"median_delay_s",
            std::isfinite(m.median_delay_s) ? nlohmann::ordered_json(m.median_delay_s) : nlohmann::ordered_json()}});
    j["run"] = k;
  }
  j["notes"] = r.notes;
  return j;
}

namespace detail {

/// Runs a SUMO tool and throws with its log's last lines when it fails, after removing what it
/// wrote (`outputs`: SUMO writes in place, a failed run leaves no partial file).
inline void run_sumo_tool(const std::vector<std::string>& argv, const std::filesystem::path& log,
                          const std::filesystem::path& cwd, const std::vector<std::filesystem::path>& outputs) {
  std::vector<std::string> env;
  if (!std::getenv("SUMO_HOME") && std::filesystem::exists("/usr/share/sumo"))
    env.push_back("SUMO_HOME=/usr/share/sumo");
  for (const auto& o : outputs) std::filesystem::remove(o);
  const ToolRun t = run_tool(argv, log, cwd, env);
  if (t.exit_code != 0) {
    for (const auto& o : outputs) std::filesystem::remove(o);
    throw make_error({log.string()},
                     argv[0] + " failed (exit status " + std::to_string(t.exit_code) + "): " + tail_of(log, 3));
  }
}

}  // namespace detail

/// Reads the dataset, derives the site and writes (and with `run`, runs and checks) its scenario.
/// @throws Error naming the file for an unreadable dataset, a dataset without lanes, a failed
/// netconvert or sumo (with the last lines of its log), invalid options or an I/O failure.
[[nodiscard]] inline SumoScenarioResult sumo_scenario(const SumoScenarioConfig& c) {
  exports::validate(c.sumo);
  const exports::DatasetInput in = exports::read_dataset_input(c.dataset);
  const DatasetTable& d = in.table;
  SumoScenarioResult r;
  r.lanes = derive_site_lanes(d, c.lanes, c.dataset);
  const double fps = c.sumo.fps;
  const bool has_x = !r.lanes.intersection_px.empty();
  if (has_x && c.sumo.signals != exports::SumoSignals::none) {
    r.gates = measures::gates_from_lanes(r.lanes, d);
    const auto crossings = measures::find_crossings(d, r.gates, {.fps = fps});
    auto journeys = measures::build_journeys(d, r.gates, crossings, {.fps = fps});
    const auto stops = measures::find_stops(d, {.fps = fps});
    measures::attach_stops(journeys, stops);
    measures::SignalOptions so = c.signal;
    so.fps = fps;
    r.timings = measures::signal_timings(d, r.gates, crossings, journeys, stops, so, {.fps = fps});
    if (c.calibrate_headway && c.sumo.tau_s == 0)
      r.tau_s = exports::saturation_tau_s(d, r.timings, crossings, so.first_saturated, c.sumo.min_gap_m);
  }
  std::map<int, std::size_t> greens_per_gate;
  for (const auto& g : r.timings.greens) ++greens_per_gate[g.gate];
  const auto with_cycle =
      std::count_if(greens_per_gate.begin(), greens_per_gate.end(), [](const auto& x) { return x.second >= 2; });
  bool signalised = false;
  if (c.sumo.signals == exports::SumoSignals::fixed_time) {
    if (!has_x)
      throw make_error({c.dataset.string()}, "no intersection found: nothing to signalise (use signals none)");
    signalised = true;
  } else if (c.sumo.signals == exports::SumoSignals::automatic) {
    signalised = has_x && with_cycle >= 2;
    if (has_x && !signalised)
      r.notes.push_back("fewer than two approaches with two measured greens: an unsignalised junction");
  }
  r.network = exports::plan_sumo_network(d, r.lanes, c.sumo);
  r.network.signalised = signalised;
  std::filesystem::create_directories(c.out_dir);
  const auto f = r.files = exports::SumoScenarioFiles::in(c.out_dir, c.stem);
  write_file_atomic(f.nodes, exports::sumo_nodes_xml(r.network));
  write_file_atomic(f.edges, exports::sumo_edges_xml(r.network));
  write_file_atomic(f.connections, exports::sumo_connections_xml(r.network));
  const std::filesystem::path log = c.out_dir / (c.stem + ".log");
  std::filesystem::remove(log);
  const auto name = [](const std::filesystem::path& p) { return p.filename().string(); };
  std::vector<std::string> nc{c.netconvert,
                              "--node-files",
                              name(f.nodes),
                              "--edge-files",
                              name(f.edges),
                              "--connection-files",
                              name(f.connections),
                              "--no-turnarounds",
                              "true",
                              "--offset.disable-normalization",
                              "true",
                              "--output-file",
                              name(f.net)};
  if (!c.sumo.right_hand_traffic) nc.insert(nc.end(), {"--lefthand", "true"});
  detail::run_sumo_tool(nc, log, c.out_dir, {f.net});
  r.net = exports::read_sumo_net(f.net);
  std::filesystem::remove(f.tllogic);  // a programme from an earlier build in this folder
  if (signalised) {
    r.signals = exports::fixed_time_programme(r.gates, r.timings.greens, r.lanes, r.network, r.net, c.sumo);
    for (const auto& n : r.signals->notes) r.notes.push_back(n);
    write_file_atomic(f.tllogic, exports::sumo_tllogic_xml(r.network, *r.signals));
    nc.insert(nc.end() - 2, {"--tllogic-files", name(f.tllogic)});
    detail::run_sumo_tool(nc, log, c.out_dir, {f.net});
    r.net = exports::read_sumo_net(f.net);
  }
  exports::SumoScenarioOptions so = c.sumo;
  if (std::isfinite(r.tau_s) && r.tau_s > 0) so.tau_s = std::clamp(r.tau_s, 0.3, 3.0);
  r.demand = exports::plan_sumo_demand(d, r.lanes, r.network, r.net, so);
  write_file_atomic(f.routes, exports::sumo_routes_xml(r.demand));
  write_file_atomic(f.additional, exports::sumo_additional_xml(r.network, f));
  write_file_atomic(f.config, exports::sumo_config_xml(f, r.demand.recording_s + c.sumo.drain_s));
  // the observed vehicles' FCD on the network's lanes
  const traffic::DatasetMotion motion = traffic::dataset_motion(d, {.fps = fps});
  std::vector<Vec2> p(d.size());
  std::vector<double> heading(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    p[i] = Vec2(d.local_x[i], d.local_y[i]) - r.network.offset_m,
    heading[i] = motion.heading_deg[i] * std::numbers::pi / 180;
  const exports::SumoLanePositions on = exports::match_sumo_lanes(r.net, p, heading);
  const exports::FcdLanes fl = exports::fcd_lanes(r.net, on);
  exports::Provenance prov;
  prov.geotrack_version = GEOTRACK_VERSION_STRING, prov.source_csv = c.dataset.string(), prov.fps = fps;
  const auto rep = exports::write_sumo_fcd(in, motion, f.observed_fcd, {.fps = fps, .offset_m = r.network.offset_m},
                                           prov, nullptr, &fl);
  r.fcd_rows = rep.written;
  std::set<TrackId> simulated;
  for (const auto& t : r.demand.trips) simulated.insert(t.vehicle);
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d.local_x[i]) || !std::isfinite(d.local_y[i])) continue;
    const bool sim = simulated.count(d.vehicle_id[i]) > 0;
    r.fcd_rows_on_lanes += on.lane[i] >= 0, r.fcd_simulated_rows += sim,
        r.fcd_simulated_rows_on_lanes += sim && on.lane[i] >= 0;
  }
  const std::vector<std::filesystem::path> outputs{f.statistics, f.switches, f.vehroutes};
  for (const auto& o : outputs) std::filesystem::remove(o);  // an earlier run's
  if (c.run) {
    detail::run_sumo_tool({c.sumo_binary, "--configuration-file", name(f.config)}, log, c.out_dir, outputs);
    const auto stats = exports::read_sumo_statistics(f.statistics);
    const auto switches = signalised ? exports::read_sumo_switches(f.switches) : std::vector<exports::SumoSwitch>{};
    const auto routes = exports::read_sumo_vehroutes(f.vehroutes);
    r.check = exports::check_sumo_run(
        r.network, r.demand, r.gates, signalised ? r.timings.greens : std::vector<measures::GreenStart>{},
        r.signals ? &*r.signals : nullptr, stats, switches, routes, r.demand.recording_s + c.sumo.drain_s);
  }
  write_file_atomic(c.out_dir / (c.stem + ".summary.json"), sumo_summary(r).dump(2) + "\n");
  return r;
}

}  // namespace geotrack::app
