// SPDX-License-Identifier: MIT
/// @file The measures as CSV tables (docs/measures.md): gate crossings, journeys, counts in long
/// form, the turning-movement count table in a count report's layout, the OD matrix, stops,
/// Edie's cells, queues, signal timings, delays, conflicts and gap acceptance.
#pragma once

#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "geotrack/measures/capacity.hpp"
#include "geotrack/measures/conflicts.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/delay.hpp"
#include "geotrack/measures/edie.hpp"
#include "geotrack/measures/gaps.hpp"
#include "geotrack/measures/queues.hpp"
#include "geotrack/measures/signals.hpp"
#include "geotrack/measures/stops.hpp"

namespace geotrack::measures {

/// The dataset's class names (geo-trax: 0 car, 1 bus, 2 truck, 3 motorcycle), `class<N>` beyond.
[[nodiscard]] inline std::string class_name(ClassId c) {
  static const char* names[] = {"car", "bus", "truck", "motorcycle"};
  return c >= 0 && c < 4 ? names[c] : "class" + std::to_string(c);
}

namespace detail {
[[nodiscard]] inline std::string num(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}
[[nodiscard]] inline std::string gate_name(const std::vector<Gate>& g, int k) {
  return k < 0 ? "" : g[static_cast<std::size_t>(k)].name;
}
[[nodiscard]] inline std::string approach_name(const std::vector<Gate>& g, int k) {
  if (k < 0) return "";
  const Gate& gate = g[static_cast<std::size_t>(k)];
  return gate.approach.empty() ? gate.name : gate.approach;
}
}  // namespace detail

/// `Vehicle_ID,Gate,Frame,Time_s,Direction,Speed_kmh,Heading_deg,Class`, one row per crossing.
[[nodiscard]] inline std::string format_crossings(const std::vector<GateCrossing>& cs, const std::vector<Gate>& gates) {
  std::string s = "Vehicle_ID,Gate,Frame,Time_s,Direction,Speed_kmh,Heading_deg,Class\n";
  for (const GateCrossing& c : cs)
    s += std::to_string(c.vehicle) + ',' + gates[c.gate].name + ',' + detail::num(c.frame, 3) + ',' +
         detail::num(c.time_s, 3) + ',' + to_string(c.direction) + ',' + detail::num(c.speed_kmh, 2) + ',' +
         detail::num(c.heading_deg, 1) + ',' + class_name(c.vehicle_class) + '\n';
  return s;
}

/// One row per journey: `Vehicle_ID,Pieces,Class,Status,Entry_Gate,Exit_Gate,Approach,Movement,
/// Turn_deg,Entry_s,Exit_s,Travel_Time_s,First_s,Last_s,Stops,Stopped_s` (Pieces: the joined
/// Vehicle_IDs, `;`).
[[nodiscard]] inline std::string format_journeys(const JourneySet& js, const std::vector<Gate>& gates) {
  std::string s =
      "Vehicle_ID,Pieces,Class,Status,Entry_Gate,Exit_Gate,Approach,Movement,Turn_deg,Entry_s,Exit_s,Travel_Time_s,"
      "First_s,Last_s,Stops,Stopped_s\n";
  for (const Journey& j : js.journeys) {
    std::string pieces;
    for (std::size_t k = 0; k < j.pieces.size(); ++k) pieces += (k ? ";" : "") + std::to_string(j.pieces[k]);
    s += std::to_string(j.pieces.front()) + ',' + pieces + ',' + class_name(j.vehicle_class) + ',' +
         to_string(j.status) + ',' + detail::gate_name(gates, j.entry_gate) + ',' +
         detail::gate_name(gates, j.exit_gate) + ',' + detail::approach_name(gates, j.entry_gate) + ',' +
         (j.status == JourneyStatus::complete ? to_string(j.movement) : "") + ',' + detail::num(j.turn_deg, 1) + ',' +
         detail::num(j.entry_s, 3) + ',' + detail::num(j.exit_s, 3) + ',' + detail::num(j.travel_time_s(), 3) + ',' +
         detail::num(j.first_s, 3) + ',' + detail::num(j.last_s, 3) + ',' + std::to_string(j.stops) + ',' +
         detail::num(j.stopped_s, 3) + '\n';
  }
  return s;
}

/// Counts in long form: `Interval,Start_s,End_s,Entry_Gate,Exit_Gate,Approach,Movement,Class,
/// Vehicles,PCU,Peak_Hour` (partial journeys with an empty entry or exit, Movement empty).
[[nodiscard]] inline std::string format_counts(const Counts& c, const std::vector<Gate>& gates) {
  std::string s = "Interval,Start_s,End_s,Entry_Gate,Exit_Gate,Approach,Movement,Class,Vehicles,PCU,Peak_Hour\n";
  for (const CountCell& k : c.cells) {
    const bool peak =
        c.peak.found && k.interval >= c.peak.first_interval && k.interval < c.peak.first_interval + c.peak.intervals;
    const double t0 = c.origin_s + static_cast<double>(k.interval) * c.bin_s;
    const bool complete = k.entry_gate >= 0 && k.exit_gate >= 0;
    s += std::to_string(k.interval) + ',' + detail::num(t0, 3) + ',' + detail::num(t0 + c.bin_s, 3) + ',' +
         detail::gate_name(gates, k.entry_gate) + ',' + detail::gate_name(gates, k.exit_gate) + ',' +
         detail::approach_name(gates, k.entry_gate) + ',' + (complete ? to_string(k.movement) : "") + ',' +
         class_name(k.vehicle_class) + ',' + std::to_string(k.vehicles) + ',' + detail::num(k.pcu, 2) + ',' +
         (peak ? "1" : "0") + '\n';
  }
  return s;
}

/// Edie's measures: `Region,Interval,Start_s,End_s,Length_m,Duration_s,Vehicles,Distance_m,Time_s,
/// Flow_veh_h,Density_veh_km,Speed_kmh` (Speed empty without vehicle time).
[[nodiscard]] inline std::string format_edie(const std::vector<EdieCell>& cells, double bin_s) {
  std::string s =
      "Region,Interval,Start_s,End_s,Length_m,Duration_s,Vehicles,Distance_m,Time_s,Flow_veh_h,Density_veh_km,"
      "Speed_kmh\n";
  for (const EdieCell& c : cells) {
    const double t0 = static_cast<double>(c.interval) * bin_s;
    s += c.name + ',' + std::to_string(c.interval) + ',' + detail::num(t0, 3) + ',' +
         detail::num(t0 + c.duration_s, 3) + ',' + detail::num(c.length_m, 2) + ',' + detail::num(c.duration_s, 3) +
         ',' + std::to_string(c.vehicles) + ',' + detail::num(c.distance_m, 2) + ',' + detail::num(c.time_s, 3) + ',' +
         detail::num(c.flow_veh_h(), 1) + ',' + detail::num(c.density_veh_km(), 2) + ',' +
         detail::num(c.speed_kmh(), 2) + '\n';
  }
  return s;
}

/// Standstills: `Vehicle_ID,Start_s,End_s,Duration_s,X_m,Y_m,At_Start,At_End` (local CRS).
[[nodiscard]] inline std::string format_stops(const std::vector<VehicleStop>& stops) {
  std::string s = "Vehicle_ID,Start_s,End_s,Duration_s,X_m,Y_m,At_Start,At_End\n";
  for (const VehicleStop& v : stops)
    s += std::to_string(v.vehicle) + ',' + detail::num(v.start_s, 3) + ',' + detail::num(v.end_s, 3) + ',' +
         detail::num(v.duration_s(), 3) + ',' + detail::num(v.position_m.x(), 3) + ',' +
         detail::num(v.position_m.y(), 3) + ',' + (v.at_start ? "1" : "0") + ',' + (v.at_end ? "1" : "0") + '\n';
  return s;
}

/// One row per conflict: `Conflict,Type,Severity,Vehicle_A,Class_A,Vehicle_B,Class_B,Time_s,
/// Start_s,End_s,Min_TTC_s,Max_DRAC_mps2,PET_s,Angle_deg,Speed_A_kmh,Speed_B_kmh,X_m,Y_m` (empty
/// Min_TTC_s / Max_DRAC_mps2 / PET_s: not at or below its threshold; X/Y local CRS).
[[nodiscard]] inline std::string format_conflicts(const Conflicts& cs) {
  std::string s =
      "Conflict,Type,Severity,Vehicle_A,Class_A,Vehicle_B,Class_B,Time_s,Start_s,End_s,Min_TTC_s,Max_DRAC_mps2,PET_s,"
      "Angle_deg,Speed_A_kmh,Speed_B_kmh,X_m,Y_m\n";
  for (std::size_t k = 0; k < cs.list.size(); ++k) {
    const Conflict& c = cs.list[k];
    s += std::to_string(k + 1) + ',' + to_string(c.type) + ',' + to_string(c.severity) + ',' +
         std::to_string(c.vehicle_a) + ',' + class_name(c.class_a) + ',' + std::to_string(c.vehicle_b) + ',' +
         class_name(c.class_b) + ',' + detail::num(c.time_s, 3) + ',' + detail::num(c.start_s, 3) + ',' +
         detail::num(c.end_s, 3) + ',' + detail::num(c.min_ttc_s, 3) + ',' + detail::num(c.max_drac_mps2, 2) + ',' +
         detail::num(c.pet_s, 3) + ',' + detail::num(c.angle_deg, 1) + ',' + detail::num(c.speed_a_kmh, 1) + ',' +
         detail::num(c.speed_b_kmh, 1) + ',' + detail::num(c.position_m.x(), 3) + ',' +
         detail::num(c.position_m.y(), 3) + '\n';
  }
  return s;
}

/// `gaps.csv`: one row per minor-stream driver that stopped before the conflict gate:
/// `Vehicle_ID,Arrival_s,Passage_s,Rejected_s,Largest_Rejected_s,Accepted_s,Accepted_Lag,Queued,Used`
/// (Rejected_s: the gaps and lag it let pass, `;`-separated; empty Accepted_s: the gap it went
/// in was still open when the recording ended).
[[nodiscard]] inline std::string format_gaps(const GapAcceptance& g) {
  std::string s = "Vehicle_ID,Arrival_s,Passage_s,Rejected_s,Largest_Rejected_s,Accepted_s,Accepted_Lag,Queued,Used\n";
  for (const GapDriver& x : g.drivers) {
    std::string rej;
    for (const double r : x.rejected_s) rej += (rej.empty() ? "" : ";") + detail::num(r, 3);
    s += std::to_string(x.vehicle) + ',' + detail::num(x.arrival_s, 3) + ',' + detail::num(x.passage_s, 3) + ',' + rej +
         ',' + detail::num(x.largest_rejected_s(), 3) + ',' + detail::num(x.accepted_s, 3) + ',' +
         (x.accepted_lag ? '1' : '0') + ',' + (x.queued ? '1' : '0') + ',' + (x.used ? '1' : '0') + '\n';
  }
  return s;
}

/// The turning-movement count table of a count report: one row per interval, one column per
/// approach x movement seen (complete journeys, all classes; `pcu` = weighted), then `Total` and
/// `Peak_Hour` (1 in the peak hour's intervals); a last row `Total`.
[[nodiscard]] inline std::string format_turning_table(const Counts& c, const std::vector<Gate>& gates,
                                                      bool pcu = false) {
  std::set<std::pair<std::string, int>> columns;
  for (const CountCell& k : c.cells)
    if (k.entry_gate >= 0 && k.exit_gate >= 0)
      columns.insert({detail::approach_name(gates, k.entry_gate), static_cast<int>(k.movement)});
  std::vector<std::pair<std::string, int>> cols(columns.begin(), columns.end());
  std::vector<std::vector<double>> v(c.intervals, std::vector<double>(cols.size(), 0));
  for (const CountCell& k : c.cells) {
    if (k.entry_gate < 0 || k.exit_gate < 0) continue;
    const auto it = std::find(cols.begin(), cols.end(),
                              std::pair(detail::approach_name(gates, k.entry_gate), static_cast<int>(k.movement)));
    v[k.interval][static_cast<std::size_t>(it - cols.begin())] += pcu ? k.pcu : static_cast<double>(k.vehicles);
  }
  const int dec = pcu ? 2 : 0;
  std::string s = "Start_s,End_s";
  for (const auto& [a, m] : cols) s += ',' + a + ' ' + to_string(static_cast<Movement>(m));
  s += ",Total,Peak_Hour\n";
  std::vector<double> col_total(cols.size(), 0);
  double all = 0;
  for (std::size_t i = 0; i < c.intervals; ++i) {
    const double t0 = c.origin_s + static_cast<double>(i) * c.bin_s;
    s += detail::num(t0, 3) + ',' + detail::num(t0 + c.bin_s, 3);
    double row = 0;
    for (std::size_t k = 0; k < cols.size(); ++k)
      s += ',' + detail::num(v[i][k], dec), row += v[i][k], col_total[k] += v[i][k];
    all += row;
    const bool peak = c.peak.found && i >= c.peak.first_interval && i < c.peak.first_interval + c.peak.intervals;
    s += ',' + detail::num(row, dec) + ',' + (peak ? "1" : "0") + '\n';
  }
  s += "Total,";
  for (double t : col_total) s += ',' + detail::num(t, dec);
  s += ',' + detail::num(all, dec) + ",\n";
  return s;
}

/// The OD matrix over the whole count with its totals: `columns` the exit gates, then
/// `(not seen leaving)` and `Total`; `rows` the entry gates, then `(not seen entering)` and `Total`;
/// `vehicles[row][column]` of all classes.
struct OdTable {
  std::vector<std::string> rows, columns;
  std::vector<std::vector<std::size_t>> vehicles;
};

[[nodiscard]] inline OdTable od_table(const Counts& c, const std::vector<Gate>& gates) {
  const std::size_t n = gates.size();
  OdTable t;
  for (const Gate& g : gates) t.rows.push_back(g.name), t.columns.push_back(g.name);
  t.rows.insert(t.rows.end(), {"(not seen entering)", "Total"});
  t.columns.insert(t.columns.end(), {"(not seen leaving)", "Total"});
  t.vehicles.assign(n + 2, std::vector<std::size_t>(n + 2, 0));
  for (const CountCell& k : c.cells) {
    const std::size_t r = k.entry_gate < 0 ? n : static_cast<std::size_t>(k.entry_gate);
    const std::size_t col = k.exit_gate < 0 ? n : static_cast<std::size_t>(k.exit_gate);
    for (const std::size_t rr : {r, n + 1})
      for (const std::size_t cc : {col, n + 1}) t.vehicles[rr][cc] += k.vehicles;
  }
  return t;
}

/// The OD matrix (od_table) as CSV: `Entry\Exit,<exit gates>,(not seen leaving),Total`, a row per
/// entry gate, `(not seen entering)`, `Total`.
[[nodiscard]] inline std::string format_od_matrix(const Counts& c, const std::vector<Gate>& gates) {
  const OdTable t = od_table(c, gates);
  std::string s = "Entry\\Exit";
  for (const std::string& col : t.columns) s += ',' + col;
  s += '\n';
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    s += t.rows[r];
    for (const std::size_t v : t.vehicles[r]) s += ',' + std::to_string(v);
    s += '\n';
  }
  return s;
}

/// `queues.csv`: `Time_s,Approach,Gate,Vehicles,Back_Of_Queue_m,Spillback`, one row per sample and
/// approach.
[[nodiscard]] inline std::string format_queues(const Queues& q, const std::vector<Gate>& gates) {
  std::string s = "Time_s,Approach,Gate,Vehicles,Back_Of_Queue_m,Spillback\n";
  for (const QueueSample& x : q.samples)
    s += detail::num(x.time_s, 3) + ',' + detail::approach_name(gates, x.gate) + ',' +
         detail::gate_name(gates, x.gate) + ',' + std::to_string(x.vehicles) + ',' + detail::num(x.back_m, 2) + ',' +
         (x.spillback ? '1' : '0') + '\n';
  return s;
}

/// `queue_summary.csv`: per approach `Approach,Gate,Max_Vehicles,Mean_Vehicles,Max_Back_Of_Queue_m,
/// P95_Back_Of_Queue_m,Queued_Vehicle_s,Observed_m,Spillback_Limit_m,Spillback_s`.
[[nodiscard]] inline std::string format_queue_summary(const Queues& q, const std::vector<Gate>& gates) {
  std::string s =
      "Approach,Gate,Max_Vehicles,Mean_Vehicles,Max_Back_Of_Queue_m,P95_Back_Of_Queue_m,Queued_Vehicle_s,Observed_m,"
      "Spillback_Limit_m,Spillback_s\n";
  for (const ApproachQueue& a : q.approaches)
    s += detail::approach_name(gates, a.gate) + ',' + detail::gate_name(gates, a.gate) + ',' +
         std::to_string(a.max_vehicles) + ',' + detail::num(a.mean_vehicles, 3) + ',' + detail::num(a.max_back_m, 2) +
         ',' + detail::num(a.p95_back_m, 2) + ',' + detail::num(a.queued_vehicle_s, 1) + ',' +
         detail::num(a.observed_m, 2) + ',' + detail::num(a.spillback_limit_m, 2) + ',' +
         detail::num(a.spillback_s, 1) + '\n';
  return s;
}

/// `greens.csv`: `Approach,Gate,Green,Start_s,Queued,Last_Crossing_s` (Green: 0-based per table).
[[nodiscard]] inline std::string format_greens(const SignalTimings& t, const std::vector<Gate>& gates) {
  std::string s = "Approach,Gate,Green,Start_s,Queued,Last_Crossing_s\n";
  for (std::size_t k = 0; k < t.greens.size(); ++k) {
    const GreenStart& g = t.greens[k];
    s += detail::approach_name(gates, g.gate) + ',' + detail::gate_name(gates, g.gate) + ',' + std::to_string(k) + ',' +
         detail::num(g.start_s, 3) + ',' + std::to_string(g.queued) + ',' + detail::num(g.last_crossing_s, 3) + '\n';
  }
  return s;
}

/// `discharges.csv`: `Vehicle_ID,Class,Approach,Green,Lane,Position,Start_Of_Motion_s,Crossing_s,Headway_s`.
[[nodiscard]] inline std::string format_discharges(const SignalTimings& t, const std::vector<Gate>& gates) {
  std::string s = "Vehicle_ID,Class,Approach,Green,Lane,Position,Start_Of_Motion_s,Crossing_s,Headway_s\n";
  for (const Discharge& x : t.discharges)
    s += std::to_string(x.vehicle) + ',' + class_name(x.vehicle_class) + ',' + detail::approach_name(gates, x.gate) +
         ',' + std::to_string(x.green) + ',' + std::to_string(x.lane) + ',' + std::to_string(x.position) + ',' +
         detail::num(x.start_of_motion_s, 3) + ',' + detail::num(x.crossing_s, 3) + ',' + detail::num(x.headway_s, 3) +
         '\n';
  return s;
}

/// `saturation.csv`: per approach and lane `Approach,Gate,Lane,Offset_m,Greens,Saturated_Headways,
/// Saturation_Headway_s,Saturation_Headway_SE_s,Saturation_Flow_vph,Startup_Lost_Time_s`.
[[nodiscard]] inline std::string format_saturation(const SignalTimings& t, const std::vector<Gate>& gates) {
  std::string s =
      "Approach,Gate,Lane,Offset_m,Greens,Saturated_Headways,Saturation_Headway_s,Saturation_Headway_SE_s,"
      "Saturation_Flow_vph,Startup_Lost_Time_s\n";
  for (const LaneSaturation& l : t.lanes)
    s += detail::approach_name(gates, l.gate) + ',' + detail::gate_name(gates, l.gate) + ',' + std::to_string(l.lane) +
         ',' + detail::num(l.offset_m, 2) + ',' + std::to_string(l.greens) + ',' +
         std::to_string(l.saturated_headways) + ',' + detail::num(l.saturation_headway_s, 3) + ',' +
         detail::num(l.saturation_headway_se_s, 3) + ',' + detail::num(l.saturation_flow_vph, 0) + ',' +
         detail::num(l.startup_lost_time_s, 3) + '\n';
  return s;
}

/// `capacity.csv`: per signalised approach `Approach,Gate,Entries,Volume_vph,Lanes,
/// Saturation_Flow_vph,Saturation_Given,Cycles,Cycle_s,Cycle_Given,Effective_Green_s,Capacity_vph,V_C`
/// (empty: not known; the Given columns 0/1).
[[nodiscard]] inline std::string format_capacity(const std::vector<ApproachCapacity>& cs,
                                                 const std::vector<Gate>& gates) {
  std::string s =
      "Approach,Gate,Entries,Volume_vph,Lanes,Saturation_Flow_vph,Saturation_Given,Cycles,Cycle_s,Cycle_Given,"
      "Effective_Green_s,Capacity_vph,V_C\n";
  for (const ApproachCapacity& a : cs)
    s += detail::approach_name(gates, a.gate) + ',' + detail::gate_name(gates, a.gate) + ',' +
         std::to_string(a.entries) + ',' + detail::num(a.volume_vph, 1) + ',' + std::to_string(a.lanes) + ',' +
         detail::num(a.saturation_flow_vph, 0) + ',' + (a.saturation_given ? "1" : "0") + ',' +
         std::to_string(a.cycles) + ',' + detail::num(a.cycle_s, 2) + ',' + (a.cycle_given ? "1" : "0") + ',' +
         detail::num(a.effective_green_s, 2) + ',' + detail::num(a.capacity_vph, 1) + ',' + detail::num(a.v_c, 3) +
         '\n';
  return s;
}

/// `delays.csv`: per complete journey with a free-flow time `Vehicle_ID,Class,Approach,Entry_Gate,
/// Exit_Gate,Movement,Entry_s,Travel_Time_s,Free_Flow_s,Delay_s`.
[[nodiscard]] inline std::string format_delays(const Delays& x, const JourneySet& js, const std::vector<Gate>& gates) {
  std::string s = "Vehicle_ID,Class,Approach,Entry_Gate,Exit_Gate,Movement,Entry_s,Travel_Time_s,Free_Flow_s,Delay_s\n";
  for (const JourneyDelay& d : x.journeys) {
    const Journey& j = js.journeys[d.journey];
    s += std::to_string(j.pieces.front()) + ',' + class_name(j.vehicle_class) + ',' +
         detail::approach_name(gates, j.entry_gate) + ',' + detail::gate_name(gates, j.entry_gate) + ',' +
         detail::gate_name(gates, j.exit_gate) + ',' + to_string(j.movement) + ',' + detail::num(j.entry_s, 3) + ',' +
         detail::num(d.travel_time_s, 3) + ',' + detail::num(d.free_flow_s, 3) + ',' + detail::num(d.delay_s, 3) + '\n';
  }
  return s;
}

/// `delay_summary.csv`: `Level,Approach,Entry_Gate,Exit_Gate,Movement,Vehicles,Length_m,
/// Free_Flow_s,Mean_Delay_s,P95_Delay_s,LOS` with Level movement, approach (its Length_m: the
/// upstream stretch) or intersection.
[[nodiscard]] inline std::string format_delay_summary(const Delays& x, const std::vector<Gate>& gates) {
  std::string s =
      "Level,Approach,Entry_Gate,Exit_Gate,Movement,Vehicles,Length_m,Free_Flow_s,Mean_Delay_s,P95_Delay_s,"
      "LOS\n";
  for (const MovementDelay& m : x.movements)
    s += "movement," + detail::approach_name(gates, m.entry_gate) + ',' + detail::gate_name(gates, m.entry_gate) + ',' +
         detail::gate_name(gates, m.exit_gate) + ',' + to_string(m.movement) + ',' + std::to_string(m.vehicles) + ',' +
         detail::num(m.length_m, 2) + ',' + detail::num(m.free_flow_s, 3) + ',' + detail::num(m.mean_delay_s, 3) + ',' +
         detail::num(m.p95_delay_s, 3) + ',' + m.los + '\n';
  for (const GroupDelay& a : x.approaches)
    s += "approach," + detail::approach_name(gates, a.gate) + ',' + detail::gate_name(gates, a.gate) + ",,," +
         std::to_string(a.vehicles) + ',' + detail::num(a.upstream_m, 2) + ",," + detail::num(a.mean_delay_s, 3) +
         ",," + a.los + '\n';
  s += "intersection,,,,," + std::to_string(x.intersection.vehicles) + ",,," +
       detail::num(x.intersection.mean_delay_s, 3) + ",," + x.intersection.los + '\n';
  return s;
}

}  // namespace geotrack::measures
