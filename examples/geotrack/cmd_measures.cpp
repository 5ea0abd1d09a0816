// SPDX-License-Identifier: MIT
/// @file `geotrack measures`: gate crossings, journeys, turning-movement counts, the OD matrix,
/// stops, queues, signal timings, control delay, Edie's flow, density and speed and the traffic conflicts
/// of a dataset (docs/measures.md); a shell over app::run_measures.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "geotrack/app/measures.hpp"

namespace cmd_measures {  // not anonymous: the program is a unity build (CMakeLists.txt)

using namespace geotrack;

struct MeasuresArgs {
  app::MeasuresConfig config;
  std::string gates, out;
  double bin_min = 15;
  std::vector<double> pcu;
  std::vector<std::string> timings;
  bool no_join = false, heading_movements = false, no_edie = false, no_signals = false, no_delay = false,
       no_figures = false, no_conflicts = false;
};

void run(MeasuresArgs& a) {
  app::MeasuresConfig& c = a.config;
  c.gates = a.gates, c.output_dir = a.out;
  c.counts.bin_s = a.bin_min * 60;
  if (!a.pcu.empty()) {
    if (a.pcu.size() != 4)
      throw make_error({"", 0, "--pcu"}, "needs 4 weights: car bus truck motorcycle", std::to_string(a.pcu.size()));
    for (std::size_t k = 0; k < 4; ++k) c.counts.pcu.weight[k] = a.pcu[k];
  }
  for (const auto& t : a.timings) c.capacity.timings.push_back(measures::parse_approach_timing(t));
  c.journeys.join_pieces = !a.no_join;
  c.edie = !a.no_edie;
  c.signals = !a.no_signals;
  c.delay = !a.no_delay;
  c.figures = !a.no_figures;
  c.conflicts = !a.no_conflicts;
  if (a.heading_movements) c.journeys.movement_rule = measures::MovementRule::headings;
  const app::MeasuresResult r = app::run_measures(c);
  const auto& k = r.counts;
  std::printf(
      "measures %s: %zu gates%s, %zu crossings; journeys: %zu complete, %zu seen only entering, %zu only "
      "leaving, %zu crossed no gate; %zu track pieces joined\n",
      c.dataset.string().c_str(), r.gates.size(), c.gates.empty() ? " (at the derived lanes)" : "", r.crossings.size(),
      k.complete, k.entry_only, k.exit_only, k.no_gate, r.journeys.joins);
  if (k.peak.found)
    std::printf("peak hour from %g s: %zu vehicles, %.1f PCU, peak-hour factor %.3f, heavy vehicles %.1f %%\n",
                k.origin_s + static_cast<double>(k.peak.first_interval) * k.bin_s, k.peak.vehicles, k.peak.pcu,
                k.peak.peak_hour_factor, 100 * k.peak.heavy_share);
  std::printf("%zu stops; Edie's measures on %zu lane x interval cells\n", r.stop_count(), r.edie_lanes.size());
  for (const auto& q : r.queues.approaches) {
    std::size_t greens = 0;
    for (const auto& g : r.signals.greens) greens += g.gate == q.gate;
    std::printf("approach %s: queue up to %zu vehicles, back of queue p95 %.1f m, spillback %.0f s, %zu greens",
                measures::detail::approach_name(r.gates, q.gate).c_str(), q.max_vehicles, q.p95_back_m, q.spillback_s,
                greens);
    for (const auto& l : r.signals.lanes)
      if (l.gate == q.gate && l.saturated_headways > 0)
        std::printf("; lane %d %.0f veh/h (%zu headways)", l.lane, l.saturation_flow_vph, l.saturated_headways);
    for (const auto& x : r.capacities)
      if (x.gate == q.gate && std::isfinite(x.cycle_s)) {
        std::printf("; cycle %.1f s", x.cycle_s);
        if (std::isfinite(x.v_c)) std::printf(", capacity %.0f veh/h, v/c %.2f", x.capacity_vph, x.v_c);
      }
    std::printf("\n");
  }
  if (r.delays.intersection.vehicles > 0)
    std::printf("control delay: %.1f s/veh over %zu vehicles, level of service %c (%s)\n",
                r.delays.intersection.mean_delay_s, r.delays.intersection.vehicles, r.delays.intersection.los,
                measures::to_string(r.delays.control));
  if (!c.gaps.conflict_gate.empty()) {
    const auto& g = r.gaps;
    std::printf(
        "gap acceptance at %s: %zu major passages, %zu minor drivers stopped, %zu used; critical gap %.2f "
        "+- %.2f s (median %.2f s), follow-up %.2f s over %zu\n",
        c.gaps.conflict_gate.c_str(), g.major_passages_s.size(), g.drivers.size(), g.used, g.mean_s, g.mean_se_s,
        g.median_s, g.follow_up_s, g.follow_ups);
  }
  if (r.conflicts_measured) {
    const auto& cs = r.conflicts;
    std::printf(
        "%zu conflicts (TTC <= %g s or PET <= %g s): %zu rear end, %zu lane change, %zu crossing; severity "
        "%zu high, %zu medium, %zu low\n",
        cs.list.size(), cs.options.ttc_s, cs.options.pet_s, cs.count(measures::ConflictType::rear_end),
        cs.count(measures::ConflictType::lane_change), cs.count(measures::ConflictType::crossing),
        cs.count(measures::ConflictSeverity::high), cs.count(measures::ConflictSeverity::medium),
        cs.count(measures::ConflictSeverity::low));
  }
  for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!r.written.empty()) std::printf("wrote %zu files to %s\n", r.written.size(), a.out.c_str());
}

void setup(CLI::App& app) {
  auto args = std::make_shared<MeasuresArgs>();
  auto* cmd = app.add_subcommand(
      "measures",
      "Gate crossings, journeys, turning-movement counts, the OD matrix, stops, queues, signal timings, control "
      "delay, Edie's measures and traffic conflicts (TTC, PET) of a dataset (docs/measures.md)");
  cmd->add_option("dataset", args->config.dataset, "The dataset CSV (one site)")->required();
  cmd->add_option("--gates", args->gates,
                  "GeoJSON gates: LineString count lines and Polygon zones, properties name, role "
                  "(both|entry|exit|none), approach, inward (left|right); default none = one cordon line per arm "
                  "at the lanes derived from the trajectories");
  static const char* const coords[] = {"auto", "wgs84", "local", "ortho"};
  cli::add_enum_option(cmd, "--gate-coordinates", args->config.gate_coordinates, coords,
                       "Coordinates of --gates: WGS84 lon/lat, the local CRS (m) or orthophoto px; default auto "
                       "(WGS84 when the points lie on the dataset's lon/lat, else local)");
  cmd->add_option("--out,-o", args->out,
                  "Folder for crossings.csv, journeys.csv, counts.csv, turning_movements(_pcu).csv, od_matrix.csv, "
                  "stops.csv, queues.csv, queue_summary.csv, greens.csv, discharges.csv, saturation.csv, capacity.csv, "
                  "delays.csv, "
                  "delay_summary.csv, conflicts.csv, gaps.csv, queues.png, discharge_headways.png, od_matrix.png, "
                  "fundamental_diagram.png, conflicts.png, "
                  "edie_lanes.csv, edie_sections.csv, gates.geojson, conflicts.geojson, summary.json; default none "
                  "(print the summary "
                  "only)");
  cmd->add_option("--fps", args->config.fps, "Frame rate of the dataset (frames/s); default 29.97");
  cmd->add_option("--interval", args->bin_min, "Count interval (min); default 15");
  cmd->add_option("--pcu", args->pcu, "Passenger car units of car bus truck motorcycle (4 numbers); default 1 2 2 1")
      ->expected(4);
  cmd->add_option("--debounce", args->config.crossings.debounce_s,
                  "A crossing undone within this time is dropped with its undoing (s); default 1");
  cmd->add_flag("--no-join", args->no_join,
                "Do not join tracks broken by identity switches; default: joined (gap <= 2 s, miss <= 4 m)");
  cmd->add_option("--join-gap", args->config.journeys.join_gap_s,
                  "Longest gap between two pieces of one vehicle (s); default 2");
  cmd->add_option("--join-distance", args->config.journeys.join_distance_m,
                  "Largest miss of a piece's predicted position by the next piece (m); default 4");
  cmd->add_option("--straight", args->config.journeys.straight_deg,
                  "Turns up to this angle are through movements (deg); default 45");
  cmd->add_flag("--heading-movements", args->heading_movements,
                "Classify movements by each vehicle's change of heading, not by the entry and exit lines' "
                "directions; default off");
  cmd->add_option("--stop-speed", args->config.stops.stop_kmh, "Below this speed a vehicle stops (km/h); default 5");
  cmd->add_option("--go-speed", args->config.stops.go_kmh,
                  "Above this speed a stopped vehicle moves again (km/h); default 10");
  cmd->add_option("--edie-interval", args->config.edie_options.bin_s,
                  "Interval of Edie's flow, density and speed per derived lane and section (s); default 60");
  cmd->add_flag("--no-edie", args->no_edie,
                "Skip Edie's measures (and, with --gates, the lane derivation they need); default off");
  cmd->add_flag("--no-signals", args->no_signals, "Skip the queues and signal timings at the approaches; default off");
  cmd->add_option("--queue-step", args->config.queues.step_s, "Sampling interval of the queues (s); default 1");
  cmd->add_option("--spillback", args->config.queues.spillback_m,
                  "Distance from the entry line at which the queue spills back (m, e.g. to an upstream "
                  "intersection); default: the edge of the view (the median distance at which the vehicles are "
                  "first seen, less 7 m)");
  cmd->add_option("--cycle-gap", args->config.signal_options.cycle_gap_s,
                  "Queue departures further apart than this begin a new green (s); default 20");
  cmd->add_option("--lane-split", args->config.signal_options.lane_split_m,
                  "Entry crossings further apart along the entry line than this are in different lanes (m); "
                  "default 1.5");
  cmd->add_option("--signal-timing", args->timings,
                  "Known effective green of an approach, NAME=GREEN or NAME=GREEN/CYCLE (s; the approach is its "
                  "entry gate's name; repeat for each), for its capacity and v/c in capacity.csv; the cycle is "
                  "measured from the green starts unless given; default none (no capacity)");
  cmd->add_option("--saturation-flow", args->config.capacity.saturation_flow_vph,
                  "Saturation flow of every lane for the capacity (veh/h/lane); default: measured per lane from the "
                  "discharge headways");
  cmd->add_option("--first-saturated", args->config.signal_options.first_saturated,
                  "Queue position of the first saturation headway (HCM); default 5");
  cmd->add_option("--reaction", args->config.signal_options.reaction_s,
                  "Taken from the queue's first start of motion to give the green start (s); default 0");
  cmd->add_flag("--no-figures", args->no_figures,
                "Do not draw the figures (queues, discharge headways, OD matrix, fundamental diagram, conflict "
                "map; gnuplot); default: drawn with --out");
  cmd->add_flag("--svg", args->config.figure_options.svg, "Also write the figures as SVG; default off");
  cmd->add_flag("--no-delay", args->no_delay, "Skip the control delay and level of service; default off");
  static const char* const controls[] = {"signalized", "unsignalized"};
  cli::add_enum_option(cmd, "--control", args->config.delays.control, controls,
                       "Intersection control, for the HCM level-of-service thresholds; default signalized");
  cmd->add_option("--upstream", args->config.delays.upstream_m,
                  "The delay counts from this far before the entry line (m; per approach at most what 90 % of "
                  "its vehicles were seen over); default 100");
  cmd->add_option("--free-flow-percentile", args->config.delays.free_flow_percentile,
                  "Free-flow pace of each 5-m piece of a movement: this percentile of its vehicles' paces; "
                  "default 5");
  cmd->add_option("--gap-zone", args->config.gaps.conflict_gate,
                  "Gap acceptance at this gate of --gates (a zone: a passage is an entry into it; or a line): "
                  "gaps.csv and the critical gap and follow-up time in summary.json; default none");
  cmd->add_option("--major", args->config.gaps.major_entries,
                  "Entry gates of the major stream, for --gap-zone (names, comma-separated); default none")
      ->delimiter(',');
  cmd->add_option("--minor", args->config.gaps.minor_entries,
                  "Entry gates of the minor stream, for --gap-zone (names, comma-separated); default none")
      ->delimiter(',');
  cmd->add_flag_function(
      "--no-lags", [args](std::int64_t) { args->config.gaps.lags = false; },
      "Gap acceptance without lags (the time from a driver's arrival to the first major passage); "
      "default: lags count as gaps offered");
  cmd->add_flag_function(
      "--rejecters-only", [args](std::int64_t) { args->config.gaps.include_unrejected = false; },
      "Estimate the critical gap from the drivers who rejected a gap only (biased up); default: every "
      "driver, those who took the first gap with F(a)");
  cmd->add_flag("--no-conflicts", args->no_conflicts, "Skip the traffic conflicts; default off");
  cmd->add_option("--ttc", args->config.conflict_options.ttc_s,
                  "A two-dimensional time to collision (the vehicles' rectangles at their current velocities) at "
                  "or below this is a conflict (s); default 1.5");
  cmd->add_option("--pet", args->config.conflict_options.pet_s,
                  "A post-encroachment time at the crossing of two paths at or below this is a conflict (s); "
                  "default 1.5");
  cmd->add_option("--min-closing", args->config.conflict_options.min_closing_mps,
                  "TTC only where the gap between the two vehicles closes faster than this on average until "
                  "their predicted contact (the current distance over the TTC; m/s); default 2");
  cmd->add_option("--rear-end-angle", args->config.conflict_options.rear_end_deg,
                  "Below this angle between the headings a conflict is a rear end, and paths this parallel get no "
                  "PET (deg); default 30 (SSAM)");
  cmd->add_option("--crossing-angle", args->config.conflict_options.crossing_deg,
                  "Above this angle a conflict is a crossing, between the two a lane change (deg); default 85 (SSAM)");
  cmd->add_option("--severe", args->config.conflict_options.high_s,
                  "Severity high at or below this TTC or PET (s); default 0.5");
  cmd->add_option("--moderate", args->config.conflict_options.medium_s,
                  "Severity medium at or below this TTC or PET (s), low above up to the thresholds; default 1");
  cmd->add_option("--min-vehicles", args->config.lanes.min_vehicles,
                  "Distinct vehicles a derived lane needs (count lines without --gates, Edie's lanes); default 10");
  cmd->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("measures", setup);

}  // namespace cmd_measures
