// SPDX-License-Identifier: MIT
/// @file geotrack.measures over the application layer's typed call (app::run_measures): the
/// gates, crossings, journeys, counts, stops, queues, signal timings, delays, Edie's cells and conflicts as plain
/// data (pandas DataFrames on the Python side).
#include <filesystem>
#include <limits>
#include <string>

#include "common.hpp"
#include "config_class.hpp"
#include "geotrack/app/measures.hpp"

namespace geotrack::python {

namespace {

py::dict to_python(const app::MeasuresResult& r) {
  const auto gate = [&](int k) { return k < 0 ? std::string() : r.gates[static_cast<std::size_t>(k)].name; };
  py::list gates, crossings, journeys, counts;
  for (const auto& g : r.gates) {
    py::dict x;
    py::list pts;
    for (const auto& p : g.points) pts.append(py::make_tuple(p.x(), p.y()));
    x["name"] = g.name, x["kind"] = measures::to_string(g.kind), x["role"] = measures::to_string(g.role);
    x["approach"] = g.approach, x["points_m"] = pts, x["inward"] = py::make_tuple(g.inward.x(), g.inward.y());
    gates.append(x);
  }
  for (const auto& c : r.crossings) {
    py::dict x;
    x["Vehicle_ID"] = c.vehicle, x["Gate"] = r.gates[c.gate].name, x["Frame"] = c.frame, x["Time_s"] = c.time_s;
    x["Direction"] = measures::to_string(c.direction), x["Speed_kmh"] = c.speed_kmh;
    x["Heading_deg"] = c.heading_deg, x["Class"] = measures::class_name(c.vehicle_class);
    crossings.append(x);
  }
  for (const auto& j : r.journeys.journeys) {
    py::dict x;
    x["Vehicle_ID"] = j.pieces.front(), x["Pieces"] = j.pieces, x["Class"] = measures::class_name(j.vehicle_class);
    x["Status"] = measures::to_string(j.status), x["Entry_Gate"] = gate(j.entry_gate);
    x["Exit_Gate"] = gate(j.exit_gate);
    x["Approach"] = j.entry_gate < 0 ? std::string() : r.gates[static_cast<std::size_t>(j.entry_gate)].approach;
    x["Movement"] = j.status == measures::JourneyStatus::complete ? measures::to_string(j.movement) : "";
    x["Turn_deg"] = j.turn_deg, x["Entry_s"] = j.entry_s, x["Exit_s"] = j.exit_s;
    x["Travel_Time_s"] = j.travel_time_s(), x["First_s"] = j.first_s, x["Last_s"] = j.last_s;
    x["Stops"] = j.stops, x["Stopped_s"] = j.stopped_s;
    journeys.append(x);
  }
  const auto& k = r.counts;
  for (const auto& c : k.cells) {
    py::dict x;
    const double t0 = k.origin_s + static_cast<double>(c.interval) * k.bin_s;
    x["Interval"] = c.interval, x["Start_s"] = t0, x["End_s"] = t0 + k.bin_s;
    x["Entry_Gate"] = gate(c.entry_gate), x["Exit_Gate"] = gate(c.exit_gate);
    x["Approach"] = c.entry_gate < 0 ? std::string() : r.gates[static_cast<std::size_t>(c.entry_gate)].approach;
    x["Movement"] = c.entry_gate >= 0 && c.exit_gate >= 0 ? measures::to_string(c.movement) : "";
    x["Class"] = measures::class_name(c.vehicle_class), x["Vehicles"] = c.vehicles, x["PCU"] = c.pcu;
    x["Peak_Hour"] =
        k.peak.found && c.interval >= k.peak.first_interval && c.interval < k.peak.first_interval + k.peak.intervals;
    counts.append(x);
  }
  py::list stops;
  for (const auto& v : r.stops) {
    py::dict x;
    x["Vehicle_ID"] = v.vehicle, x["Start_s"] = v.start_s, x["End_s"] = v.end_s, x["Duration_s"] = v.duration_s();
    x["X_m"] = v.position_m.x(), x["Y_m"] = v.position_m.y(), x["At_Start"] = v.at_start, x["At_End"] = v.at_end;
    stops.append(x);
  }
  const auto edie = [&](const std::vector<measures::EdieCell>& cells) {
    py::list l;
    for (const auto& e : cells) {
      py::dict x;
      const double t0 = static_cast<double>(e.interval) * r.edie_bin_s;
      x["Region"] = e.name, x["Interval"] = e.interval, x["Start_s"] = t0, x["End_s"] = t0 + e.duration_s;
      x["Length_m"] = e.length_m, x["Duration_s"] = e.duration_s, x["Vehicles"] = e.vehicles;
      x["Distance_m"] = e.distance_m, x["Time_s"] = e.time_s, x["Flow_veh_h"] = e.flow_veh_h();
      x["Density_veh_km"] = e.density_veh_km(), x["Speed_kmh"] = e.speed_kmh();
      l.append(x);
    }
    return l;
  };
  const auto approach = [&](int g) { return measures::detail::approach_name(r.gates, g); };
  py::list queues, queue_summary, greens, discharges, saturation;
  for (const auto& q : r.queues.samples) {
    py::dict x;
    x["Time_s"] = q.time_s, x["Approach"] = approach(q.gate), x["Gate"] = gate(q.gate);
    x["Vehicles"] = q.vehicles, x["Back_Of_Queue_m"] = q.back_m, x["Spillback"] = q.spillback ? 1 : 0;
    queues.append(x);
  }
  for (const auto& a : r.queues.approaches) {
    py::dict x;
    x["Approach"] = approach(a.gate), x["Gate"] = gate(a.gate), x["Max_Vehicles"] = a.max_vehicles;
    x["Mean_Vehicles"] = a.mean_vehicles, x["Max_Back_Of_Queue_m"] = a.max_back_m;
    x["P95_Back_Of_Queue_m"] = a.p95_back_m, x["Queued_Vehicle_s"] = a.queued_vehicle_s;
    x["Observed_m"] = a.observed_m, x["Spillback_Limit_m"] = a.spillback_limit_m, x["Spillback_s"] = a.spillback_s;
    queue_summary.append(x);
  }
  for (std::size_t k = 0; k < r.signals.greens.size(); ++k) {
    const auto& g = r.signals.greens[k];
    py::dict x;
    x["Approach"] = approach(g.gate), x["Gate"] = gate(g.gate), x["Green"] = k, x["Start_s"] = g.start_s;
    x["Queued"] = g.queued, x["Last_Crossing_s"] = g.last_crossing_s;
    greens.append(x);
  }
  for (const auto& d : r.signals.discharges) {
    py::dict x;
    x["Vehicle_ID"] = d.vehicle, x["Class"] = measures::class_name(d.vehicle_class), x["Approach"] = approach(d.gate);
    x["Green"] = d.green, x["Lane"] = d.lane, x["Position"] = d.position;
    x["Start_Of_Motion_s"] = d.start_of_motion_s, x["Crossing_s"] = d.crossing_s, x["Headway_s"] = d.headway_s;
    discharges.append(x);
  }
  for (const auto& l : r.signals.lanes) {
    py::dict x;
    x["Approach"] = approach(l.gate), x["Gate"] = gate(l.gate), x["Lane"] = l.lane, x["Offset_m"] = l.offset_m;
    x["Greens"] = l.greens, x["Saturated_Headways"] = l.saturated_headways;
    x["Saturation_Headway_s"] = l.saturation_headway_s, x["Saturation_Headway_SE_s"] = l.saturation_headway_se_s;
    x["Saturation_Flow_vph"] = l.saturation_flow_vph, x["Startup_Lost_Time_s"] = l.startup_lost_time_s;
    saturation.append(x);
  }
  py::list capacity;
  for (const auto& a : r.capacities) {
    py::dict x;
    x["Approach"] = approach(a.gate), x["Gate"] = gate(a.gate), x["Entries"] = a.entries;
    x["Volume_vph"] = a.volume_vph, x["Lanes"] = a.lanes, x["Saturation_Flow_vph"] = a.saturation_flow_vph;
    x["Saturation_Given"] = a.saturation_given, x["Cycles"] = a.cycles, x["Cycle_s"] = a.cycle_s;
    x["Cycle_Given"] = a.cycle_given, x["Effective_Green_s"] = a.effective_green_s;
    x["Capacity_vph"] = a.capacity_vph, x["V_C"] = a.v_c;
    capacity.append(x);
  }
  py::list delays, delay_summary;
  for (const auto& x : r.delays.journeys) {
    const auto& j = r.journeys.journeys[x.journey];
    py::dict e;
    e["Vehicle_ID"] = j.pieces.front(), e["Class"] = measures::class_name(j.vehicle_class);
    e["Approach"] = approach(j.entry_gate), e["Entry_Gate"] = gate(j.entry_gate), e["Exit_Gate"] = gate(j.exit_gate);
    e["Movement"] = measures::to_string(j.movement), e["Entry_s"] = j.entry_s, e["Travel_Time_s"] = x.travel_time_s;
    e["Free_Flow_s"] = x.free_flow_s, e["Delay_s"] = x.delay_s;
    delays.append(e);
  }
  const auto group_row = [&](const char* level, int entry, int exit, const std::string& movement, std::size_t n,
                             double length, double ff, double mean, double p95, char los) {
    py::dict e;
    e["Level"] = level, e["Approach"] = approach(entry), e["Entry_Gate"] = gate(entry), e["Exit_Gate"] = gate(exit);
    e["Movement"] = movement, e["Vehicles"] = n, e["Length_m"] = length, e["Free_Flow_s"] = ff;
    e["Mean_Delay_s"] = mean, e["P95_Delay_s"] = p95, e["LOS"] = std::string(1, los);
    delay_summary.append(e);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& m : r.delays.movements)
    group_row("movement", m.entry_gate, m.exit_gate, measures::to_string(m.movement), m.vehicles, m.length_m,
              m.free_flow_s, m.mean_delay_s, m.p95_delay_s, m.los);
  for (const auto& a : r.delays.approaches)
    group_row("approach", a.gate, -1, "", a.vehicles, a.upstream_m, nan, a.mean_delay_s, nan, a.los);
  group_row("intersection", -1, -1, "", r.delays.intersection.vehicles, nan, nan, r.delays.intersection.mean_delay_s,
            nan, r.delays.intersection.los);
  py::list conflicts;
  for (std::size_t k = 0; k < r.conflicts.list.size(); ++k) {
    const auto& c = r.conflicts.list[k];
    py::dict e;
    e["Conflict"] = k + 1, e["Type"] = measures::to_string(c.type), e["Severity"] = measures::to_string(c.severity);
    e["Vehicle_A"] = c.vehicle_a, e["Class_A"] = measures::class_name(c.class_a), e["Vehicle_B"] = c.vehicle_b;
    e["Class_B"] = measures::class_name(c.class_b), e["Time_s"] = c.time_s, e["Start_s"] = c.start_s;
    e["End_s"] = c.end_s, e["Min_TTC_s"] = c.min_ttc_s, e["Max_DRAC_mps2"] = c.max_drac_mps2, e["PET_s"] = c.pet_s;
    e["Angle_deg"] = c.angle_deg, e["Speed_A_kmh"] = c.speed_a_kmh, e["Speed_B_kmh"] = c.speed_b_kmh;
    e["X_m"] = c.position_m.x(), e["Y_m"] = c.position_m.y();
    conflicts.append(e);
  }
  py::list gaps;
  for (const auto& x : r.gaps.drivers) {
    py::dict e;
    e["Vehicle_ID"] = x.vehicle, e["Arrival_s"] = x.arrival_s, e["Passage_s"] = x.passage_s;
    e["Rejected_s"] = x.rejected_s;
    e["Largest_Rejected_s"] = x.largest_rejected_s();
    e["Accepted_s"] = x.accepted_s, e["Accepted_Lag"] = x.accepted_lag, e["Queued"] = x.queued, e["Used"] = x.used;
    gaps.append(e);
  }
  py::dict out;
  out["conflicts"] = conflicts, out["gaps"] = gaps;
  out["delays"] = delays, out["delay_summary"] = delay_summary;
  out["queues"] = queues, out["queue_summary"] = queue_summary, out["greens"] = greens;
  out["discharges"] = discharges, out["saturation"] = saturation, out["capacity"] = capacity;
  out["stops"] = stops, out["edie_lanes"] = edie(r.edie_lanes), out["edie_sections"] = edie(r.edie_sections);
  out["gates"] = gates, out["crossings"] = crossings, out["journeys"] = journeys, out["counts"] = counts;
  out["summary"] = py::module_::import("json").attr("loads")(app::measures_summary(r).dump());
  py::list written;
  for (const auto& p : r.written) written.append(p.string());
  out["written"] = written;
  return out;
}

}  // namespace

void bind_measures(py::module_& m) {
  bind_enum<measures::GateCoordinates>(m, "GateCoordinates",
                                       {measures::GateCoordinates::automatic, measures::GateCoordinates::wgs84,
                                        measures::GateCoordinates::local, measures::GateCoordinates::ortho_px},
                                       "Coordinates of a gate file: auto, wgs84 (lon/lat), local (m) or ortho (px).");
  bind_enum<measures::MovementRule>(m, "MovementRule",
                                    {measures::MovementRule::gates, measures::MovementRule::headings},
                                    "What decides a journey's movement: gates (the entry and exit lines' directions) "
                                    "or headings (the vehicle's own change of heading).");
  bind_enum<measures::IntersectionControl>(
      m, "IntersectionControl",
      {measures::IntersectionControl::signalized, measures::IntersectionControl::unsignalized},
      "How the intersection is controlled (the HCM level-of-service thresholds): signalized or unsignalized.");
  m.def(
      "_measures",
      [](const py::object& dataset, const py::object& gates, const py::object& out, const py::object& coords,
         double fps, double interval_min, const std::vector<double>& pcu, double debounce_s, bool join,
         double join_gap_s, double join_distance_m, double straight_deg, const py::object& movement_rule,
         double stop_kmh, double go_kmh, bool signals, double queue_step_s, const py::object& spillback_m,
         double cycle_gap_s, double lane_split_m, int first_saturated, double reaction_s, const py::dict& signal_timing,
         const py::object& saturation_flow_vph, bool delay, const py::object& control, double upstream_m,
         double free_flow_percentile, const py::object& gap_zone, const std::vector<std::string>& major,
         const std::vector<std::string>& minor, bool lags, bool rejecters_only, bool conflicts, double ttc_s,
         double pet_s, double min_closing_mps, double rear_end_deg, double crossing_deg, double severe_s,
         double moderate_s, bool figures, bool edie, double edie_interval_s, std::size_t min_vehicles) {
        app::MeasuresConfig c;
        c.dataset = path_text(dataset, "dataset");
        if (!gates.is_none()) c.gates = path_text(gates, "gates");
        if (!out.is_none()) c.output_dir = path_text(out, "out");
        c.gate_coordinates = enum_argument<measures::GateCoordinates>(coords, "gate_coordinates");
        c.fps = fps, c.counts.bin_s = interval_min * 60;
        if (pcu.size() != 4) throw py::value_error("pcu: 4 weights (car, bus, truck, motorcycle)");
        for (std::size_t i = 0; i < 4; ++i) c.counts.pcu.weight[i] = pcu[i];
        c.crossings.debounce_s = debounce_s;
        c.journeys.join_pieces = join, c.journeys.join_gap_s = join_gap_s;
        c.journeys.join_distance_m = join_distance_m, c.journeys.straight_deg = straight_deg;
        c.journeys.movement_rule = enum_argument<measures::MovementRule>(movement_rule, "movement_rule");
        c.stops.stop_kmh = stop_kmh, c.stops.go_kmh = go_kmh;
        c.signals = signals, c.queues.step_s = queue_step_s;
        if (!spillback_m.is_none()) c.queues.spillback_m = spillback_m.cast<double>();
        c.signal_options.cycle_gap_s = cycle_gap_s, c.signal_options.lane_split_m = lane_split_m;
        c.signal_options.first_saturated = first_saturated, c.signal_options.reaction_s = reaction_s;
        for (const auto& [name, value] : signal_timing) {
          measures::ApproachTiming t;
          t.approach = py::str(name);
          if (py::isinstance<py::tuple>(value) || py::isinstance<py::list>(value)) {
            const auto v = value.cast<std::vector<double>>();
            if (v.size() != 2) throw py::value_error("signal_timing[" + t.approach + "]: green or (green, cycle) in s");
            t.effective_green_s = v[0], t.cycle_s = v[1];
          } else {
            t.effective_green_s = value.cast<double>();
          }
          c.capacity.timings.push_back(t);
        }
        if (!saturation_flow_vph.is_none()) c.capacity.saturation_flow_vph = saturation_flow_vph.cast<double>();
        c.delay = delay, c.delays.control = enum_argument<measures::IntersectionControl>(control, "control");
        c.delays.upstream_m = upstream_m, c.delays.free_flow_percentile = free_flow_percentile;
        if (!gap_zone.is_none()) c.gaps.conflict_gate = gap_zone.cast<std::string>();
        c.gaps.major_entries = major, c.gaps.minor_entries = minor, c.gaps.lags = lags;
        c.gaps.include_unrejected = !rejecters_only;
        c.conflicts = conflicts, c.conflict_options.ttc_s = ttc_s, c.conflict_options.pet_s = pet_s;
        c.conflict_options.min_closing_mps = min_closing_mps;
        c.conflict_options.rear_end_deg = rear_end_deg, c.conflict_options.crossing_deg = crossing_deg;
        c.conflict_options.high_s = severe_s, c.conflict_options.medium_s = moderate_s;
        c.figures = figures;
        c.edie = edie, c.edie_options.bin_s = edie_interval_s;
        c.lanes.min_vehicles = min_vehicles;
        app::MeasuresResult r;
        {
          py::gil_scoped_release nogil;
          r = app::run_measures(c);
        }
        return to_python(r);
      },
      py::arg("dataset"), py::arg("gates") = py::none(), py::arg("out") = py::none(),
      py::arg("gate_coordinates") = "auto", py::arg("fps") = 30000.0 / 1001.0, py::arg("interval_min") = 15.0,
      py::arg("pcu") = std::vector<double>{1, 2, 2, 1}, py::arg("debounce_s") = 1.0, py::arg("join") = true,
      py::arg("join_gap_s") = 2.0, py::arg("join_distance_m") = 4.0, py::arg("straight_deg") = 45.0,
      py::arg("movement_rule") = "gates", py::arg("stop_kmh") = 5.0, py::arg("go_kmh") = 10.0,
      py::arg("signals") = true, py::arg("queue_step_s") = 1.0, py::arg("spillback_m") = py::none(),
      py::arg("cycle_gap_s") = 20.0, py::arg("lane_split_m") = 1.5, py::arg("first_saturated") = 5,
      py::arg("reaction_s") = 0.0, py::arg("signal_timing") = py::dict(), py::arg("saturation_flow_vph") = py::none(),
      py::arg("delay") = true, py::arg("control") = "signalized", py::arg("upstream_m") = 100.0,
      py::arg("free_flow_percentile") = 5.0, py::arg("gap_zone") = py::none(),
      py::arg("major") = std::vector<std::string>{}, py::arg("minor") = std::vector<std::string>{},
      py::arg("lags") = true, py::arg("rejecters_only") = false, py::arg("conflicts") = true, py::arg("ttc_s") = 1.5,
      py::arg("pet_s") = 1.5, py::arg("min_closing_mps") = 2.0, py::arg("rear_end_deg") = 30.0,
      py::arg("crossing_deg") = 85.0, py::arg("severe_s") = 0.5, py::arg("moderate_s") = 1.0, py::arg("figures") = true,
      py::arg("edie") = true, py::arg("edie_interval_s") = 60.0, py::arg("min_vehicles") = 10);
}

}  // namespace geotrack::python
