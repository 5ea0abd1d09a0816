// SPDX-License-Identifier: MIT
/// @file A SUMO scenario of a site from its trajectories (docs/layouts.md, "A SUMO scenario"): the
/// derived lanes (traffic::derive_lanes) as a SUMO plain-XML network (nodes, edges with one lane
/// per derived lane, connections from the observed turning movements) for netconvert, a
/// fixed-time signal programme from the observed green starts (measures::signal_timings) written
/// against the compiled network's link indices, and a demand of one vehicle per observed vehicle
/// (its class, entry lane, position, speed and time, its route through the intersection). Also the
/// readers of what `sumo` writes (statistics, TLS switch times, vehicle routes) and the comparison
/// of the simulation with the observation (green starts, counts per movement).
///
/// Coordinates: the network's are Local_X / Local_Y minus an offset (SUMO keeps coordinates
/// small), the same offset as the FCD export's (exports/sumo_fcd.hpp), so the observed vehicles'
/// FCD lies on the network. Times: s from frame 0 (Frame_Number / fps).
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "geotrack/core/affine.hpp"
#include "geotrack/core/dataset.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/exports/sumo_fcd.hpp"
#include "geotrack/exports/sumo_net.hpp"
#include "geotrack/measures/capacity.hpp"
#include "geotrack/measures/gates.hpp"
#include "geotrack/measures/signals.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::exports {

/// The signal control of the scenario's intersection.
enum class SumoSignals : std::uint8_t {
  automatic,   ///< fixed_time where at least two approaches have measured greens, none otherwise
  fixed_time,  ///< a fixed-time programme fitted to the observed green starts (error without greens)
  none,        ///< an unsignalised (priority) junction
};
/// The names of the program's --signals and of Python's SumoSignals: auto, fixed, none.
[[nodiscard]] constexpr const char* to_string(SumoSignals s) noexcept {
  return s == SumoSignals::fixed_time ? "fixed" : s == SumoSignals::none ? "none" : "auto";
}

struct SumoScenarioOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0
  SumoSignals signals = SumoSignals::automatic;
  double yellow_s = 3;       ///< yellow at the end of every green (s), >= 0; default 3
  double all_red_s = 2;      ///< all red after the yellow (s), >= 0; default 2
  double phase_group_s = 3;  ///< approaches whose greens start within this share a phase (s), >= 0; default 3
  /// A section's speed limit: this quantile of the speeds of the moving rows on its lanes, in (0, 1];
  /// default 0.95 (the vehicles' own desired speeds are their speed factors on it).
  double speed_quantile = 0.95;
  double min_speed_limit_kmh = 20;  ///< speed limits are at least this (km/h), > 0; default 20
  double moving_kmh = 5;            ///< rows at or above this speed are moving (km/h); default 5
  bool right_hand_traffic = true;   ///< the lane numbering of derive_lanes (and netconvert's --lefthand); default true
  /// Subtracted from (Local_X, Local_Y) (m); default: the floor of the dataset's minimum easting
  /// and northing (the FCD export's default).
  std::optional<Vec2> offset_m;
  double drain_s = 120;  ///< the simulation runs this long after the recording's end (s), >= 0; default 120
  /// The drivers' desired time headway (SUMO's tau, s), >= 0; 0 = SUMO's default (1 s).
  /// app::sumo_scenario sets it from the measured saturation headways (saturation_tau_s).
  double tau_s = 0;
  double min_gap_m = 2.0;  ///< gap to the leader at standstill (SUMO's minGap, m), > 0; default 2
};

inline void validate(const SumoScenarioOptions& o) {
  const auto nonneg = [](double v, const char* f) {
    if (!(v >= 0) || !std::isfinite(v)) throw make_error({"", 0, f}, "must be >= 0", value_text(v));
  };
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  nonneg(o.yellow_s, "yellow_s"), nonneg(o.all_red_s, "all_red_s"), nonneg(o.phase_group_s, "phase_group_s");
  nonneg(o.drain_s, "drain_s"), nonneg(o.moving_kmh, "moving_kmh"), nonneg(o.tau_s, "tau_s");
  if (!(o.min_gap_m > 0)) throw make_error({"", 0, "min_gap_m"}, "must be > 0", value_text(o.min_gap_m));
  if (!(o.speed_quantile > 0 && o.speed_quantile <= 1))
    throw make_error({"", 0, "speed_quantile"}, "must be in (0, 1]", value_text(o.speed_quantile));
  if (!(o.min_speed_limit_kmh > 0))
    throw make_error({"", 0, "min_speed_limit_kmh"}, "must be > 0", value_text(o.min_speed_limit_kmh));
}

/// One node of the plain network.
struct SumoNodePlan {
  std::string id;
  Vec2 p{0, 0};           ///< net coordinates (m)
  bool junction = false;  ///< the intersection (else a dead end)
};

/// One edge: a section of derived lanes.
struct SumoEdgePlan {
  std::string id;  ///< the section's name (W_in, EB, ...)
  std::string from, to;
  std::string arm;                 ///< the section's arm (W for W_in and W_in_2)
  bool inbound = false;            ///< ends at the intersection
  std::vector<Vec2> shape;         ///< the middle of its lanes (spreadType center), net coordinates
  std::vector<double> widths_m;    ///< lane widths by SUMO lane index (0 = the kerbside lane)
  std::vector<std::size_t> lanes;  ///< the derived lane of each SUMO lane index
  double speed_mps = 0;
};

/// One connection: a derived turning movement between two lanes.
struct SumoConnectionPlan {
  std::string from, to;
  int from_lane = 0, to_lane = 0;
  std::size_t movement = 0;  ///< index into LaneDerivation::movements
};

/// The plain network (what netconvert reads).
struct SumoNetworkPlan {
  std::vector<SumoNodePlan> nodes;
  std::vector<SumoEdgePlan> edges;
  std::vector<SumoConnectionPlan> connections;
  std::vector<std::string> dead_end_edges;  ///< inbound edges without a movement (no connection)
  std::string junction;                     ///< the intersection node's id ('' = a road without one)
  bool signalised = false;                  ///< the junction is a traffic light (its programme: SumoSignalPlan)
  Vec2 offset_m{0, 0};                      ///< net = local - offset
  AffineFit to_local;                       ///< orthophoto px -> Local (m)
  std::vector<std::int32_t> edge_of;        ///< per derived lane: index into edges
  std::vector<int> sumo_index;              ///< per derived lane: its SUMO lane index
  std::vector<std::int32_t> row_lane;       ///< per row of the dataset planned from: its derived lane (-1 = none)
  [[nodiscard]] std::string lane_id(std::size_t derived) const {
    return edges[static_cast<std::size_t>(edge_of[derived])].id + "_" + std::to_string(sumo_index[derived]);
  }
  [[nodiscard]] const SumoEdgePlan* edge(const std::string& id) const {
    for (const auto& e : edges)
      if (e.id == id) return &e;
    return nullptr;
  }
};

namespace detail {

/// The polyline cut to its first `s` units.
[[nodiscard]] inline std::vector<Vec2> cut_at(const std::vector<Vec2>& line, double s) {
  std::vector<Vec2> out;
  if (line.empty()) return out;
  out.push_back(line.front());
  double acc = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const double seg = (line[i] - line[i - 1]).norm();
    if (acc + seg >= s) {
      if (s - acc > 1e-9) out.push_back(line[i - 1] + (line[i] - line[i - 1]) * ((s - acc) / seg));
      return out;
    }
    acc += seg;
    out.push_back(line[i]);
  }
  return out;
}

/// Every k-th point of a polyline, ends kept.
[[nodiscard]] inline std::vector<Vec2> thin(const std::vector<Vec2>& line, std::size_t k) {
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < line.size(); i += k) out.push_back(line[i]);
  if (!line.empty() && (line.size() - 1) % k != 0) out.push_back(line.back());
  return out;
}

inline void append_shape(std::string& s, const std::vector<Vec2>& line) {
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (i) s += ' ';
    append_fixed(s, line[i].x(), 2);
    s += ',';
    append_fixed(s, line[i].y(), 2);
  }
}

[[nodiscard]] inline std::string arm_of(const std::string& section) { return section.substr(0, section.find('_')); }

/// Per dataset row: the derived lane it lies on (traffic::LaneLocator without a direction), -1 on none.
[[nodiscard]] inline std::vector<std::int32_t> row_lanes(const DatasetTable& d, const traffic::LaneDerivation& lanes) {
  std::vector<std::int32_t> out(d.size(), -1);
  const traffic::LaneLocator lane_of(lanes.lanes);
  for (std::size_t i = 0; i < d.size(); ++i)
    if (const Vec2 p(d.ortho_x[i], d.ortho_y[i]); std::isfinite(p.x()) && std::isfinite(p.y()))
      out[i] = static_cast<std::int32_t>(lane_of(p));
  return out;
}

[[nodiscard]] inline Vec2 default_offset(const DatasetTable& d) {
  double ex = std::numeric_limits<double>::infinity(), ny = ex;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (std::isfinite(d.local_x[i]) && std::isfinite(d.local_y[i]))
      ex = std::min(ex, d.local_x[i]), ny = std::min(ny, d.local_y[i]);
  return std::isfinite(ex) ? Vec2(std::floor(ex), std::floor(ny)) : Vec2(0, 0);
}

}  // namespace detail

/// The plain network of the derived lanes: one edge per section (its lanes side by side, SUMO lane
/// 0 the kerbside one; the edge's shape the middle of its lanes, shifted so that the lanes' centres
/// fall on the derived centre lines in the least-squares sense; an inbound section ends at its
/// lanes' mean stop line, or at their ends where none was found), a dead-end node at each edge's
/// outer end and one junction node at the intersection's centre; one connection per turning
/// movement. A road without an intersection gets one edge per section between two dead ends.
/// @throws Error when the dataset has no Local_X/Y (the orthophoto -> local map) or for invalid options.
[[nodiscard]] inline SumoNetworkPlan plan_sumo_network(const DatasetTable& d, const traffic::LaneDerivation& lanes,
                                                       const SumoScenarioOptions& o) {
  validate(o);
  SumoNetworkPlan plan;
  plan.to_local = fit_affine(d.ortho_x, d.ortho_y, d.local_x, d.local_y);
  if (!plan.to_local.ok) throw make_error({"", 0, "Local_X"}, "the dataset has no Local_X/Y to place the network");
  plan.offset_m = o.offset_m ? *o.offset_m : detail::default_offset(d);
  const double scale = plan.to_local.scale();
  const auto net_of = [&](const Vec2& px) { return Vec2(plan.to_local(px) - plan.offset_m); };
  plan.row_lane = detail::row_lanes(d, lanes);
  const auto speeds = [&] {  // per derived lane, its moving rows' speeds (km/h)
    std::vector<std::vector<double>> v(lanes.lanes.size());
    const auto& rl = plan.row_lane;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (rl[i] >= 0 && d.speed_kmh[i] >= o.moving_kmh) v[static_cast<std::size_t>(rl[i])].push_back(d.speed_kmh[i]);
    return v;
  }();
  const bool has_x = !lanes.intersection_px.empty();
  if (has_x) {
    Vec2 c(0, 0);
    for (const Vec2& p : lanes.intersection_px) c += p;
    plan.junction = "C";
    plan.nodes.push_back({plan.junction, net_of(c / static_cast<double>(lanes.intersection_px.size())), true});
  }
  plan.edge_of.assign(lanes.lanes.size(), -1), plan.sumo_index.assign(lanes.lanes.size(), 0);
  std::map<std::string, std::vector<std::size_t>> sections;  // name -> its lanes (by lane number below)
  for (std::size_t l = 0; l < lanes.lanes.size(); ++l) sections[lanes.lanes[l].section].push_back(l);
  for (auto& [name, members] : sections) {
    std::sort(members.begin(), members.end(),
              [&](std::size_t a, std::size_t b) { return lanes.lanes[a].number < lanes.lanes[b].number; });
    SumoEdgePlan e;
    e.id = name, e.arm = detail::arm_of(name), e.inbound = lanes.lanes[members.front()].inbound;
    const std::size_t n = members.size();
    // lane 1 (next to the centre line) is the highest SUMO index on both sides of the road
    std::vector<std::vector<Vec2>> lines(n);  // by SUMO index, net coordinates, cut at the stop line
    e.widths_m.resize(n), e.lanes.resize(n);
    for (std::size_t r = 0; r < n; ++r) {
      const std::size_t l = members[r];
      const int idx = static_cast<int>(n - 1 - r);
      plan.edge_of[l] = static_cast<std::int32_t>(plan.edges.size()), plan.sumo_index[l] = idx;
      e.lanes[static_cast<std::size_t>(idx)] = l;
      e.widths_m[static_cast<std::size_t>(idx)] = lanes.lanes[l].width_px * scale;
      std::vector<Vec2> line;
      for (const Vec2& p : lanes.lanes[l].centre_px) line.push_back(net_of(p));
      lines[static_cast<std::size_t>(idx)] = std::move(line);
    }
    // the reference: the longest lane; an inbound section ends at its lanes' mean stop line
    std::size_t ref = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (traffic::detail::polyline_length(lines[i]) > traffic::detail::polyline_length(lines[ref])) ref = i;
    std::vector<Vec2> base = lines[ref];
    Vec2 stop(0, 0);  // the mean of the lanes' stop points, projected onto the reference
    std::size_t stops = 0;
    for (std::size_t r = 0; r < n; ++r)
      if (const double st = lanes.lanes[members[r]].stop_s_px; e.inbound && std::isfinite(st))
        stop += traffic::detail::point_at(lines[n - 1 - r], st * scale), ++stops;
    if (stops)
      base =
          detail::cut_at(base, std::max(1.0, traffic::detail::project_onto(base, stop / static_cast<double>(stops)).s));
    // lateral offsets (left of travel positive) of the lanes from the reference
    double total = 0;
    for (const double w : e.widths_m) total += w;
    double delta = 0, cum = 0;
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> off;
      for (const Vec2& p : lines[i]) {
        const auto f = traffic::detail::project_onto(base, p);
        if (!f.interior) continue;
        const Vec2 u = traffic::detail::direction_at(base, f.s), left(-u.y(), u.x());
        off.push_back((p - traffic::detail::point_at(base, f.s)).dot(left));
      }
      // the lane's centre in the edge: SUMO's lane 0 is the kerbside one (on the left in --lefthand networks)
      const double target = (o.right_hand_traffic ? 1 : -1) * (-total / 2 + cum + e.widths_m[i] / 2);
      cum += e.widths_m[i];
      delta += (off.empty() ? target : percentile_linear(off, 50)) - target;
    }
    delta /= static_cast<double>(n);
    base = detail::thin(base, 2);
    for (std::size_t k = 0; k < base.size(); ++k) {
      const Vec2 a = base[k > 0 ? k - 1 : k], b = base[k + 1 < base.size() ? k + 1 : k];
      const Vec2 u = (b - a).norm() > 0 ? Vec2((b - a).normalized()) : Vec2(1, 0);
      e.shape.push_back(base[k] + delta * Vec2(-u.y(), u.x()));
    }
    std::vector<double> v;
    for (const std::size_t l : members) v.insert(v.end(), speeds[l].begin(), speeds[l].end());
    const double q = v.empty() ? o.min_speed_limit_kmh : percentile_linear(v, 100 * o.speed_quantile);
    e.speed_mps = std::max(o.min_speed_limit_kmh, q) / 3.6;
    if (has_x) {
      const std::string outer = e.id + (e.inbound ? ".start" : ".end");
      plan.nodes.push_back({outer, e.inbound ? e.shape.front() : e.shape.back(), false});
      e.from = e.inbound ? outer : plan.junction, e.to = e.inbound ? plan.junction : outer;
    } else {
      e.from = e.id + ".start", e.to = e.id + ".end";
      plan.nodes.push_back({e.from, e.shape.front(), false}), plan.nodes.push_back({e.to, e.shape.back(), false});
    }
    plan.edges.push_back(std::move(e));
  }
  std::set<std::string> connected;
  for (std::size_t m = 0; m < lanes.movements.size(); ++m) {
    const auto& mv = lanes.movements[m];
    SumoConnectionPlan c;
    c.from = plan.edges[static_cast<std::size_t>(plan.edge_of[mv.from])].id;
    c.to = plan.edges[static_cast<std::size_t>(plan.edge_of[mv.to])].id;
    c.from_lane = plan.sumo_index[mv.from], c.to_lane = plan.sumo_index[mv.to], c.movement = m;
    connected.insert(c.from);
    plan.connections.push_back(std::move(c));
  }
  for (const auto& e : plan.edges)
    if (has_x && e.inbound && !connected.count(e.id)) plan.dead_end_edges.push_back(e.id);
  return plan;
}

/// The plain network's node file (`.nod.xml`). `signalised` makes the junction a traffic light.
[[nodiscard]] inline std::string sumo_nodes_xml(const SumoNetworkPlan& p) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<nodes>\n";
  for (const auto& n : p.nodes) {
    s += "    <node id=\"" + markup_escape(n.id) + "\" x=\"";
    append_fixed(s, n.p.x(), 2);
    s += "\" y=\"";
    append_fixed(s, n.p.y(), 2);
    s += n.junction ? (p.signalised ? "\" type=\"traffic_light\" tl=\"" + markup_escape(n.id) + "\"/>\n"
                                    : std::string("\" type=\"priority\"/>\n"))
                    : std::string("\" type=\"dead_end\"/>\n");
  }
  return s + "</nodes>\n";
}

/// The edge file (`.edg.xml`): every edge with its lanes' widths, spreadType center.
[[nodiscard]] inline std::string sumo_edges_xml(const SumoNetworkPlan& p) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<edges>\n";
  for (const auto& e : p.edges) {
    s += "    <edge id=\"" + markup_escape(e.id) + "\" from=\"" + markup_escape(e.from) + "\" to=\"" +
         markup_escape(e.to) + "\" numLanes=\"" + std::to_string(e.widths_m.size()) + "\" speed=\"";
    append_fixed(s, e.speed_mps, 2);
    s += "\" spreadType=\"center\" shape=\"";
    detail::append_shape(s, e.shape);
    s += "\">\n";
    for (std::size_t i = 0; i < e.widths_m.size(); ++i) {
      s += "        <lane index=\"" + std::to_string(i) + "\" width=\"";
      append_fixed(s, e.widths_m[i], 2);
      s += "\"/>\n";
    }
    s += "    </edge>\n";
  }
  return s + "</edges>\n";
}

/// The connection file (`.con.xml`): the movements, and no connection from an inbound edge that
/// had none (netconvert would guess some).
[[nodiscard]] inline std::string sumo_connections_xml(const SumoNetworkPlan& p) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<connections>\n";
  for (const auto& c : p.connections)
    s += "    <connection from=\"" + markup_escape(c.from) + "\" to=\"" + markup_escape(c.to) + "\" fromLane=\"" +
         std::to_string(c.from_lane) + "\" toLane=\"" + std::to_string(c.to_lane) + "\"/>\n";
  for (const auto& e : p.dead_end_edges) s += "    <connection from=\"" + markup_escape(e) + "\"/>\n";
  return s + "</connections>\n";
}

/// One phase of a programme.
struct SumoPhase {
  double duration_s = 0;
  std::string state;  ///< one character per link index (G, g, y, r)
};

/// A fixed-time programme fitted to the observed green starts.
struct SumoSignalPlan {
  double cycle_s = 0;
  double offset_s = 0;     ///< SUMO's offset: phase 0 begins at offset + k cycle (s from frame 0)
  double fit_rms_s = 0;    ///< RMS of the observed green starts about the fitted ones (s)
  std::size_t greens = 0;  ///< observed green starts the fit kept
  /// Observed green starts the fit dropped (approach, s): off the plan by more than max(2 s, 3 robust sds).
  std::vector<std::pair<std::string, double>> off_plan;
  /// Per approach (arm): its green's start within the cycle, relative to phase 0 (s).
  std::vector<std::pair<std::string, double>> arm_start_s;
  std::vector<SumoPhase> phases;
  std::vector<std::string> notes;  ///< approaches without measured greens and where they were placed
  /// The green start of `arm` nearest to time t (s from frame 0); NaN for an arm not in the plan.
  [[nodiscard]] double nearest_start(const std::string& arm, double t) const {
    for (const auto& [a, s] : arm_start_s)
      if (a == arm) {
        const double base = offset_s + s;
        return base + std::round((t - base) / cycle_s) * cycle_s;
      }
    return std::numeric_limits<double>::quiet_NaN();
  }
};

/// The fixed-time programme of the observed greens (`greens`: signal_timings' GreenStart, gate
/// index into `gates`, the gate's name its arm).
///
/// The cycle and each approach's green start are one least-squares fit of every observed start
/// s = phi_arm + n C (n from a first cycle estimate, measures::cycle_from_greens' median over the
/// approaches; a cycle without a queue is skipped, not a shorter cycle). Approaches whose starts
/// lie within phase_group_s share a phase; each phase is green until the next phase's start less
/// the yellow and the all-red. A link is G, or g (yields) for a left or U turn whose phase holds
/// another approach. An inbound arm of the network without measured greens gets a phase of its
/// own in the longest green (noted). States are written against the compiled network's link
/// indices (`net`, the network netconvert built from `plan`).
/// @throws Error when fewer than two approaches have greens or none has two (no cycle), or when
/// two phases start closer than the yellow and all-red allow.
[[nodiscard]] inline SumoSignalPlan fixed_time_programme(const std::vector<measures::Gate>& gates,
                                                         const std::vector<measures::GreenStart>& greens,
                                                         const traffic::LaneDerivation& lanes,
                                                         const SumoNetworkPlan& plan, const SumoNet& net,
                                                         const SumoScenarioOptions& o) {
  validate(o);
  SumoSignalPlan sp;
  std::map<std::string, std::vector<double>> by_arm;
  for (const auto& g : greens)
    if (g.gate >= 0 && static_cast<std::size_t>(g.gate) < gates.size())
      by_arm[gates[static_cast<std::size_t>(g.gate)].name].push_back(g.start_s);
  std::vector<double> cycles;
  for (auto& [arm, s] : by_arm) {
    std::sort(s.begin(), s.end());
    if (const double c = measures::cycle_from_greens(s); std::isfinite(c)) cycles.push_back(c);
  }
  if (by_arm.size() < 2)
    throw make_error({"", 0, "signals"}, "fewer than two approaches have measured greens (" +
                                             std::to_string(by_arm.size()) +
                                             "): no signal programme to build (signals none: a priority junction)");
  if (cycles.empty())
    throw make_error({"", 0, "signals"},
                     "no approach has two measured greens: no cycle to build a fixed-time programme from");
  const double c0 = percentile_linear(cycles, 50);
  // least squares of s = phi_a + n C over the kept starts: phi_a = (S_a - C N_a) / K_a, C from the
  // pooled residual; starts off the fit by more than max(2 s, 3 robust sds) are dropped and the
  // fit repeated (a queue that started late, a single vehicle stopping for another reason)
  struct Arm {
    std::vector<double> n, s, r;
    std::vector<bool> keep;
  };
  std::map<std::string, Arm> arms;
  for (const auto& [arm, s] : by_arm) {
    Arm a;
    for (const double t : s) a.n.push_back(std::round((t - s.front()) / c0)), a.s.push_back(t);
    a.keep.assign(a.s.size(), true), a.r.assign(a.s.size(), 0);
    arms[arm] = std::move(a);
  }
  std::map<std::string, double> phi;
  for (int iter = 0; iter < 5; ++iter) {
    double num = 0, den = 0;
    for (const auto& [arm, a] : arms) {
      double k = 0, sn = 0, ss = 0, snn = 0, sns = 0;
      for (std::size_t i = 0; i < a.s.size(); ++i)
        if (a.keep[i]) k += 1, sn += a.n[i], ss += a.s[i], snn += a.n[i] * a.n[i], sns += a.n[i] * a.s[i];
      if (k > 0) num += sns - sn * ss / k, den += snn - sn * sn / k;
    }
    sp.cycle_s = den > 0 ? num / den : c0;
    std::vector<double> kept_r;
    for (auto& [arm, a] : arms) {
      double m = 0, k = 0;
      for (std::size_t i = 0; i < a.s.size(); ++i)
        if (a.keep[i]) m += a.s[i] - a.n[i] * sp.cycle_s, k += 1;
      phi[arm] = m / k;
      for (std::size_t i = 0; i < a.s.size(); ++i) {
        a.r[i] = a.s[i] - phi[arm] - a.n[i] * sp.cycle_s;
        if (a.keep[i]) kept_r.push_back(std::abs(a.r[i]));
      }
    }
    const double tol = std::max(2.0, 3 * 1.4826 * percentile_linear(kept_r, 50));
    bool changed = false;
    for (auto& [arm, a] : arms) {
      std::vector<bool> keep(a.s.size());
      for (std::size_t i = 0; i < a.s.size(); ++i) keep[i] = std::abs(a.r[i]) <= tol;
      if (std::none_of(keep.begin(), keep.end(), [](bool x) { return x; })) continue;  // an arm keeps its best
      changed = changed || keep != a.keep;
      a.keep = std::move(keep);
    }
    if (!changed) break;
  }
  double sq = 0;
  for (const auto& [arm, a] : arms)
    for (std::size_t i = 0; i < a.s.size(); ++i)
      if (a.keep[i])
        sq += a.r[i] * a.r[i], ++sp.greens;
      else
        sp.off_plan.push_back({arm, a.s[i]});
  sp.fit_rms_s = std::sqrt(sq / static_cast<double>(std::max<std::size_t>(1, sp.greens)));
  const double C = sp.cycle_s;
  const double ref = phi.begin()->second;
  std::vector<std::pair<double, std::string>> order;  // start within the cycle, arm
  for (const auto& [arm, p] : phi) order.push_back({std::fmod(std::fmod(p - ref, C) + C, C), arm});
  std::sort(order.begin(), order.end());
  // the cycle begins after the longest gap between starts, so that no phase straddles its end
  std::size_t first = 0;
  double gap = -1;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double g = k == 0 ? order[0].first + C - order.back().first : order[k].first - order[k - 1].first;
    if (g > gap) gap = g, first = k;
  }
  std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(first), order.end());
  const double t0 = order.front().first;
  for (auto& x : order) x.first = std::fmod(x.first - t0 + C, C);
  struct Phase {
    double start;  ///< the mean of its approaches' starts
    std::vector<std::string> arms;
    std::vector<double> starts;
  };
  std::vector<Phase> phases;
  for (const auto& [t, arm] : order) {
    if (!phases.empty() && t - phases.back().starts.front() <= o.phase_group_s)
      phases.back().arms.push_back(arm), phases.back().starts.push_back(t);
    else
      phases.push_back({t, {arm}, {t}});
  }
  for (auto& ph : phases)
    ph.start = std::accumulate(ph.starts.begin(), ph.starts.end(), 0.0) / static_cast<double>(ph.starts.size());
  const double base = phi.at(order.front().second);  // the first approach's start (s from frame 0)
  // inbound arms of the network without measured greens: a phase in the middle of the longest green
  std::set<std::string> inbound_arms;
  for (const auto& c : plan.connections) inbound_arms.insert(detail::arm_of(c.from));
  for (const std::string& arm : inbound_arms) {
    if (phi.count(arm)) continue;
    std::size_t best = 0;
    double len = -1;
    for (std::size_t k = 0; k < phases.size(); ++k) {
      const double next = k + 1 < phases.size() ? phases[k + 1].start : phases.front().start + C;
      if (next - phases[k].start > len) len = next - phases[k].start, best = k;
    }
    const double t = phases[best].start + len / 2;
    phases.insert(phases.begin() + static_cast<std::ptrdiff_t>(best) + 1, Phase{t, {arm}, {t}});
    sp.notes.push_back("approach " + arm +
                       " has no measured green: its phase is placed in the middle of the longest one");
  }
  const double shift = phases.front().start;
  for (auto& ph : phases) ph.start -= shift;
  sp.offset_s = std::fmod(std::fmod(base + shift, C) + C, C);
  for (const auto& ph : phases)
    for (const auto& arm : ph.arms) sp.arm_start_s.push_back({arm, ph.start});
  // link states
  const int links = net.links(plan.junction);
  std::vector<std::string> link_arm(static_cast<std::size_t>(links));
  std::vector<bool> yields(static_cast<std::size_t>(links), false);
  for (const auto& c : net.connections) {
    if (c.tl != plan.junction || c.link_index < 0) continue;
    link_arm[static_cast<std::size_t>(c.link_index)] = detail::arm_of(c.from);
    bool left = c.direction == "l" || c.direction == "t" || c.direction == "L";
    for (const auto& pc : plan.connections)
      if (pc.from == c.from && pc.to == c.to && pc.from_lane == c.from_lane && pc.to_lane == c.to_lane) {
        const auto t = lanes.movements[pc.movement].turn;
        left = t == traffic::Turn::left || t == traffic::Turn::u_turn;
      }
    yields[static_cast<std::size_t>(c.link_index)] = left;
  }
  const double inter = o.yellow_s + o.all_red_s;
  for (std::size_t k = 0; k < phases.size(); ++k) {
    const double next = k + 1 < phases.size() ? phases[k + 1].start : C;
    const double green = next - phases[k].start - inter;
    if (!(green >= 1)) {
      std::string names;
      for (const auto& a : phases[k].arms) names += (names.empty() ? "" : ", ") + a;
      throw make_error({"", 0, "signals"}, "the green of approach " + names + " would last " + value_text(green) +
                                               " s: its next phase starts " + value_text(next - phases[k].start) +
                                               " s later, less than the yellow and all-red (" + value_text(inter) +
                                               " s) and 1 s");
    }
    const auto in_phase = [&](const std::string& arm) {
      return std::find(phases[k].arms.begin(), phases[k].arms.end(), arm) != phases[k].arms.end();
    };
    std::string g(static_cast<std::size_t>(links), 'r'), y = g, r = g;
    for (std::size_t i = 0; i < static_cast<std::size_t>(links); ++i)
      if (in_phase(link_arm[i])) g[i] = yields[i] && phases[k].arms.size() > 1 ? 'g' : 'G', y[i] = 'y';
    sp.phases.push_back({green, g});
    if (o.yellow_s > 0) sp.phases.push_back({o.yellow_s, y});
    if (o.all_red_s > 0) sp.phases.push_back({o.all_red_s, r});
  }
  return sp;
}

/// The programme as a tlLogic file (`.tll.xml`) for netconvert.
[[nodiscard]] inline std::string sumo_tllogic_xml(const SumoNetworkPlan& p, const SumoSignalPlan& sp) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- cycle ";
  append_fixed(s, sp.cycle_s, 3);
  s += " s fitted to " + std::to_string(sp.greens) + " observed green starts (RMS ";
  append_fixed(s, sp.fit_rms_s, 3);
  s += " s) -->\n<tlLogics>\n    <tlLogic id=\"" + markup_escape(p.junction) +
       "\" type=\"static\" programID=\"0\" offset=\"";
  append_fixed(s, sp.offset_s, 2);
  s += "\">\n";
  for (const auto& ph : sp.phases) {
    s += "        <phase duration=\"";
    append_fixed(s, ph.duration_s, 2);
    s += "\" state=\"" + ph.state + "\"/>\n";
  }
  return s + "    </tlLogic>\n</tlLogics>\n";
}

/// SUMO's tau that gives a lane of queued cars the measured saturation headway h: a discharging
/// queue at speed v keeps gaps of v tau + minGap, so h = (L + minGap) / v + tau, with L the median
/// car length. h: the median over the lanes of their saturation headways; v: the median entry
/// crossing speed of the discharges at queue positions >= first_saturated. NaN without either.
[[nodiscard]] inline double saturation_tau_s(const DatasetTable& d, const measures::SignalTimings& st,
                                             const std::vector<measures::GateCrossing>& crossings, int first_saturated,
                                             double min_gap_m) {
  std::vector<double> h, v, len;
  for (const auto& l : st.lanes)
    if (std::isfinite(l.saturation_headway_s)) h.push_back(l.saturation_headway_s);
  std::map<std::pair<TrackId, int>, double> speed;
  for (const auto& c : crossings)
    if (c.direction == measures::CrossingDirection::in)
      speed.emplace(std::pair{c.vehicle, static_cast<int>(c.gate)}, c.speed_kmh);
  for (const auto& x : st.discharges)
    if (x.position >= first_saturated)
      if (const auto it = speed.find({x.vehicle, x.gate}); it != speed.end() && it->second > 0)
        v.push_back(it->second / 3.6);
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.vehicle_class[i] == 0 && std::isfinite(d.length_m[i])) len.push_back(d.length_m[i]);
  if (h.empty() || v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double L = len.empty() ? 4.5 : percentile_linear(len, 50);
  return percentile_linear(h, 50) - (L + min_gap_m) / percentile_linear(v, 50);
}

/// One vehicle type (a class present in the dataset).
struct SumoVType {
  std::string id;  ///< SUMO's vehicle class name (passenger, bus, truck, motorcycle)
  double length_m = 0, width_m = 0;
};

/// One simulated vehicle: an observed one, inserted where and when it was first seen on a lane.
struct SumoTrip {
  TrackId vehicle = 0;
  std::string type;
  double depart_s = 0;
  std::vector<std::string> route;  ///< edges: [entry] or [inbound, outbound]
  int depart_lane = 0;
  double depart_pos_m = 0, depart_speed_mps = 0;
  double speed_factor = 1;  ///< its 90th-percentile speed over the entry edge's limit
  /// When it crossed the end of its departure lane (the stop line; s, linear between its rows);
  /// NaN for a one-edge route or a vehicle not seen crossing it.
  double observed_exit_s = std::numeric_limits<double>::quiet_NaN();
};

struct SumoDemand {
  std::vector<SumoVType> types;
  double tau_s = 0, min_gap_m = 2;  ///< the types' car-following headway (0 = SUMO's default) and standstill gap
  std::vector<SumoTrip> trips;      ///< by departure time
  std::size_t without_lane = 0;     ///< vehicles on no derived lane (parked, out of the lanes): not simulated
  double recording_s = 0;           ///< the dataset's last frame / fps
};

/// The demand: one trip per observed vehicle with at least one lane run (derive_lanes'
/// vehicle_lanes). Its route is its entry section and, when it made a turning movement, the
/// movement's exit section; it departs at its first row on its first lane, at that row's position
/// along the compiled lane (`net`) and speed (capped at the limit), with a speed factor from its
/// own speeds; its type is its class's, with the class's median length and width. `plan` is
/// plan_sumo_network's of the same dataset (its rows' lanes). @throws Error for a plan of another
/// dataset.
[[nodiscard]] inline SumoDemand plan_sumo_demand(const DatasetTable& d, const traffic::LaneDerivation& lanes,
                                                 const SumoNetworkPlan& plan, const SumoNet& net,
                                                 const SumoScenarioOptions& o) {
  validate(o);
  SumoDemand dem;
  if (plan.row_lane.size() != d.size())
    throw make_error({"", 0, "plan"},
                     "the network was planned from another dataset (rows: " + std::to_string(plan.row_lane.size()) +
                         " against " + std::to_string(d.size()) + ")");
  const auto& rl = plan.row_lane;
  std::map<TrackId, std::vector<std::size_t>> rows;  // by frame
  FrameIndex last = 0;
  for (std::size_t i = 0; i < d.size(); ++i) rows[d.vehicle_id[i]].push_back(i), last = std::max(last, d.frame[i]);
  dem.recording_s = static_cast<double>(last) / o.fps;
  for (auto& [id, r] : rows) std::sort(r.begin(), r.end(), [&](auto a, auto b) { return d.frame[a] < d.frame[b]; });
  std::map<ClassId, std::pair<std::vector<double>, std::vector<double>>> dims;
  std::set<std::pair<std::string, std::string>> pairs;
  for (const auto& c : plan.connections) pairs.insert({c.from, c.to});
  std::set<TrackId> on_lanes;
  for (const auto& vl : lanes.vehicle_lanes) {
    if (vl.lanes.empty() || !rows.count(vl.vehicle)) continue;
    const auto& r = rows.at(vl.vehicle);
    const std::size_t first = vl.lanes.front();
    const SumoEdgePlan& e0 = plan.edges[static_cast<std::size_t>(plan.edge_of[first])];
    SumoTrip t;
    t.vehicle = vl.vehicle, t.route = {e0.id};
    if (e0.inbound)
      for (std::size_t k = 1; k < vl.lanes.size(); ++k) {
        const SumoEdgePlan& e = plan.edges[static_cast<std::size_t>(plan.edge_of[vl.lanes[k]])];
        if (e.inbound || !pairs.count({e0.id, e.id})) continue;
        t.route.push_back(e.id);
        break;
      }
    // it departs at its first row on the entry lane
    const auto on = [&](std::size_t i) { return rl[i] >= 0 && static_cast<std::size_t>(rl[i]) == first; };
    const auto it = std::find_if(r.begin(), r.end(), on);
    if (it == r.end()) continue;
    const std::size_t i0 = *it;
    t.depart_s = static_cast<double>(d.frame[i0]) / o.fps;
    t.depart_lane = plan.sumo_index[first];
    const SumoNetLane* L = net.lane(plan.lane_id(first));
    const auto net_at = [&](std::size_t i) { return Vec2(Vec2(d.local_x[i], d.local_y[i]) - plan.offset_m); };
    const Vec2 p = net_at(i0);
    // the observed crossing of the entry lane's end (the stop line) by the front bumper (the row's
    // centre half the vehicle's length behind it), linear between rows: SUMO's exit time is the front's
    std::vector<double> lens;
    for (const std::size_t i : r)
      if (std::isfinite(d.length_m[i])) lens.push_back(d.length_m[i]);
    const double half = lens.empty() ? 0.0 : percentile_linear(lens, 50) / 2;
    if (t.route.size() == 2 && L && L->shape.size() >= 2) {
      double prev_s = std::numeric_limits<double>::quiet_NaN(), prev_t = 0;
      for (auto j = it; j != r.end(); ++j) {
        if (!std::isfinite(d.local_x[*j]) || !std::isfinite(d.local_y[*j])) continue;
        const double s = traffic::detail::project_onto(L->shape, net_at(*j)).s + half;
        const double tj = static_cast<double>(d.frame[*j]) / o.fps;
        if (s >= L->length_m) {
          t.observed_exit_s =
              std::isfinite(prev_s) && s > prev_s ? prev_t + (tj - prev_t) * (L->length_m - prev_s) / (s - prev_s) : tj;
          break;
        }
        prev_s = s, prev_t = tj;
      }
    }
    if (L && L->shape.size() >= 2)
      t.depart_pos_m = std::clamp(traffic::detail::project_onto(L->shape, p).s, 0.0, std::max(0.0, L->length_m - 0.1));
    const double limit = L ? L->speed_mps : e0.speed_mps;
    std::vector<double> v;
    for (const std::size_t i : r)
      if (std::isfinite(d.speed_kmh[i]) && d.speed_kmh[i] >= o.moving_kmh) v.push_back(d.speed_kmh[i] / 3.6);
    t.speed_factor = v.empty() || !(limit > 0) ? 1.0 : std::clamp(percentile_linear(v, 90) / limit, 0.5, 1.5);
    // SUMO refuses a departure faster than the vehicle's own limit on the lane
    const double v0 = std::isfinite(d.speed_kmh[i0]) ? d.speed_kmh[i0] / 3.6 : 0;
    t.depart_speed_mps = std::clamp(v0, 0.0, std::floor(100 * limit * t.speed_factor) / 100 - 0.01);
    const ClassId c = d.vehicle_class[i0];
    t.type = sumo_type(c);
    for (const std::size_t i : r) {
      if (std::isfinite(d.length_m[i])) dims[c].first.push_back(d.length_m[i]);
      if (std::isfinite(d.width_m[i])) dims[c].second.push_back(d.width_m[i]);
    }
    on_lanes.insert(vl.vehicle);
    dem.trips.push_back(std::move(t));
  }
  dem.without_lane = rows.size() - on_lanes.size();
  dem.tau_s = o.tau_s, dem.min_gap_m = o.min_gap_m;
  std::stable_sort(dem.trips.begin(), dem.trips.end(),
                   [](const SumoTrip& a, const SumoTrip& b) { return a.depart_s < b.depart_s; });
  static constexpr std::pair<double, double> kDefault[] = {{4.5, 1.8}, {12, 2.5}, {10, 2.5}, {2.2, 0.9}};
  for (auto& [c, lw] : dims) {
    const auto& def = kDefault[std::min<std::size_t>(c, 3)];
    SumoVType vt;
    vt.id = sumo_type(c);
    vt.length_m = lw.first.empty() ? def.first : percentile_linear(lw.first, 50);
    vt.width_m = lw.second.empty() ? def.second : percentile_linear(lw.second, 50);
    if (std::none_of(dem.types.begin(), dem.types.end(), [&](const SumoVType& x) { return x.id == vt.id; }))
      dem.types.push_back(vt);
  }
  return dem;
}

/// The demand as a route file (`.rou.xml`).
[[nodiscard]] inline std::string sumo_routes_xml(const SumoDemand& dem) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<routes>\n";
  for (const auto& t : dem.types) {
    s += "    <vType id=\"" + t.id + "\" vClass=\"" + t.id + "\" length=\"";
    append_fixed(s, t.length_m, 2);
    s += "\" width=\"";
    append_fixed(s, t.width_m, 2);
    s += "\" minGap=\"";
    append_fixed(s, dem.min_gap_m, 2);
    if (dem.tau_s > 0) {
      s += "\" tau=\"";
      append_fixed(s, dem.tau_s, 2);
    }
    s += "\"/>\n";
  }
  for (const auto& t : dem.trips) {
    s += "    <vehicle id=\"" + std::to_string(t.vehicle) + "\" type=\"" + t.type + "\" depart=\"";
    append_fixed(s, t.depart_s, 2);
    s += "\" departLane=\"" + std::to_string(t.depart_lane) + "\" departPos=\"";
    append_fixed(s, t.depart_pos_m, 2);
    s += "\" departSpeed=\"";
    append_fixed(s, t.depart_speed_mps, 2);
    s += "\" speedFactor=\"";
    append_fixed(s, t.speed_factor, 3);
    s += "\">\n        <route edges=\"";
    for (std::size_t k = 0; k < t.route.size(); ++k) {
      if (k) s += ' ';
      s += markup_escape(t.route[k]);
    }
    s += "\"/>\n    </vehicle>\n";
  }
  return s + "</routes>\n";
}

/// The file names of a scenario in a folder.
struct SumoScenarioFiles {
  std::filesystem::path nodes, edges, connections, tllogic, net, routes, additional, config;
  std::filesystem::path statistics, switches, vehroutes, observed_fcd;
  [[nodiscard]] static SumoScenarioFiles in(const std::filesystem::path& dir, const std::string& stem) {
    const auto f = [&](const char* ext) { return dir / (stem + ext); };
    return {f(".nod.xml"),   f(".edg.xml"),      f(".con.xml"),       f(".tll.xml"),
            f(".net.xml"),   f(".rou.xml"),      f(".add.xml"),       f(".sumocfg"),
            f(".stats.xml"), f(".switches.xml"), f(".vehroutes.xml"), f(".observed.fcd.xml")};
  }
};

/// The additional file: the TLS switch times of the junction when it is signalised.
[[nodiscard]] inline std::string sumo_additional_xml(const SumoNetworkPlan& p, const SumoScenarioFiles& f) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<additional>\n";
  if (p.signalised)
    s += "    <timedEvent type=\"SaveTLSSwitchTimes\" source=\"" + markup_escape(p.junction) + "\" dest=\"" +
         markup_escape(f.switches.filename().string()) + "\"/>\n";
  return s + "</additional>\n";
}

/// The SUMO configuration (`.sumocfg`): the network, the demand and the additional file; 0.1-s
/// steps from 0 to the recording's end plus drain_s; statistics and vehicle routes with exit
/// times (unfinished ones too); junction collisions checked. File names relative to its folder.
[[nodiscard]] inline std::string sumo_config_xml(const SumoScenarioFiles& f, double end_s) {
  const auto name = [](const std::filesystem::path& p) { return markup_escape(p.filename().string()); };
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<configuration>\n    <input>\n";
  s += "        <net-file value=\"" + name(f.net) + "\"/>\n        <route-files value=\"" + name(f.routes) +
       "\"/>\n        <additional-files value=\"" + name(f.additional) + "\"/>\n    </input>\n";
  s += "    <time>\n        <begin value=\"0\"/>\n        <end value=\"";
  append_fixed(s, end_s, 1);
  s += "\"/>\n        <step-length value=\"0.1\"/>\n    </time>\n    <output>\n";
  s += "        <statistic-output value=\"" + name(f.statistics) + "\"/>\n        <vehroute-output value=\"" +
       name(f.vehroutes) +
       "\"/>\n        <vehroute-output.exit-times value=\"true\"/>\n"
       "        <vehroute-output.write-unfinished value=\"true\"/>\n    </output>\n";
  s += "    <processing>\n        <collision.check-junctions value=\"true\"/>\n    </processing>\n";
  s += "    <report>\n        <no-step-log value=\"true\"/>\n        <duration-log.statistics value=\"true\"/>\n"
       "    </report>\n</configuration>\n";
  return s;
}

/// What `--statistic-output` says.
struct SumoStatistics {
  std::size_t loaded = 0, inserted = 0, running = 0, waiting = 0;
  std::size_t teleports = 0, collisions = 0, emergency_stops = 0;
};

[[nodiscard]] inline SumoStatistics read_sumo_statistics(const std::filesystem::path& path) {
  SumoStatistics st;
  const std::string file = path.string();
  const auto count = [&](const XmlTag& t, const char* key) {
    return static_cast<std::size_t>(parse_double(t.get(key, "0"), {file, t.line, key}));
  };
  scan_xml(read_file(path), file, [&](const XmlTag& t) {
    if (t.closing) return;
    if (t.name == "vehicles")
      st.loaded = count(t, "loaded"), st.inserted = count(t, "inserted"), st.running = count(t, "running"),
      st.waiting = count(t, "waiting");
    else if (t.name == "teleports")
      st.teleports = count(t, "total");
    else if (t.name == "safety")
      st.collisions = count(t, "collisions"), st.emergency_stops = count(t, "emergencyStops");
  });
  return st;
}

/// One green of one link (SaveTLSSwitchTimes).
struct SumoSwitch {
  std::string from_lane, to_lane;
  double begin_s = 0, end_s = 0;
};

[[nodiscard]] inline std::vector<SumoSwitch> read_sumo_switches(const std::filesystem::path& path) {
  std::vector<SumoSwitch> out;
  const std::string file = path.string();
  scan_xml(read_file(path), file, [&](const XmlTag& t) {
    if (t.closing || t.name != "tlsSwitch") return;
    out.push_back({t.get("fromLane"), t.get("toLane"), parse_double(t.get("begin"), {file, t.line, "begin"}),
                   parse_double(t.get("end"), {file, t.line, "end"})});
  });
  return out;
}

/// One vehicle's route with its edges' exit times (vehroute output).
struct SumoVehicleRoute {
  std::vector<std::string> edges;
  std::vector<double> exit_s;  ///< per edge; shorter than edges for an unfinished vehicle
};

[[nodiscard]] inline std::map<std::string, SumoVehicleRoute> read_sumo_vehroutes(const std::filesystem::path& path) {
  std::map<std::string, SumoVehicleRoute> out;
  const std::string file = path.string();
  std::string current;
  scan_xml(read_file(path), file, [&](const XmlTag& t) {
    if (t.closing) {
      if (t.name == "vehicle") current.clear();
      return;
    }
    if (t.name == "vehicle") current = t.get("id");
    if (t.name != "route" || current.empty()) return;
    SumoVehicleRoute r;
    const std::string edges = t.get("edges"), exits = t.get("exitTimes");
    for (const auto& e : split(edges, ' '))
      if (!e.empty()) r.edges.emplace_back(e);
    for (const auto& x : split(exits, ' '))
      if (!x.empty()) r.exit_s.push_back(parse_double(x, {file, t.line, "exitTimes"}));
    out[current] = std::move(r);  // the last route element is the one driven
  });
  return out;
}

/// The simulated greens of one approach against the observed ones.
struct SumoGreenCheck {
  std::string arm;
  std::size_t observed = 0;     ///< observed green starts inside the simulated time
  std::size_t off_plan = 0;     ///< of them, dropped by the programme's fit (SumoSignalPlan::off_plan)
  std::size_t within_1s = 0;    ///< of the others, with a simulated green start of the arm within 1 s
  double max_abs_error_s = 0;   ///< largest |simulated - observed| of the others (s)
  double mean_abs_error_s = 0;  ///< their mean
};

/// Counts of one movement (entry edge -> exit edge) within the recording.
struct SumoMovementCount {
  std::string from, to;
  std::size_t observed = 0;   ///< observed vehicles that left the entry edge into it before the recording's end
  std::size_t simulated = 0;  ///< the same vehicles that did so in the simulation
  double median_delay_s = std::numeric_limits<double>::quiet_NaN();  ///< simulated minus observed exit, median
};

/// The simulation against the observation.
struct SumoRunCheck {
  SumoStatistics statistics;
  std::vector<SumoGreenCheck> greens;  ///< by arm
  std::vector<SumoMovementCount> movements;
  std::size_t trips = 0, arrived = 0;  ///< vehicles simulated, of them arrived by the end
};

/// Compares a run with the observation: every observed green start inside [0, end] that the
/// programme's fit kept (`signals`; all of them without one) with the nearest simulated green start
/// of a link of its arm; per movement, the observed vehicles that crossed its entry edge's end
/// before the recording's end against those of them that did in the simulation, and the median
/// of simulated minus observed crossing times.
[[nodiscard]] inline SumoRunCheck check_sumo_run(const SumoNetworkPlan& plan, const SumoDemand& dem,
                                                 const std::vector<measures::Gate>& gates,
                                                 const std::vector<measures::GreenStart>& greens,
                                                 const SumoSignalPlan* signals, const SumoStatistics& stats,
                                                 const std::vector<SumoSwitch>& switches,
                                                 const std::map<std::string, SumoVehicleRoute>& routes, double end_s) {
  SumoRunCheck chk;
  chk.statistics = stats, chk.trips = dem.trips.size();
  std::map<std::string, std::vector<double>> sim;  // arm -> green begins
  for (const auto& s : switches) {
    const std::string edge = s.from_lane.substr(0, s.from_lane.rfind('_'));
    sim[detail::arm_of(edge)].push_back(s.begin_s);
  }
  for (auto& [arm, v] : sim) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  std::map<std::string, SumoGreenCheck> by_arm;
  for (const auto& g : greens) {
    if (g.gate < 0 || static_cast<std::size_t>(g.gate) >= gates.size() || g.start_s > end_s) continue;
    const std::string arm = gates[static_cast<std::size_t>(g.gate)].name;
    SumoGreenCheck& c = by_arm[arm];
    c.arm = arm, ++c.observed;
    if (signals && std::find(signals->off_plan.begin(), signals->off_plan.end(), std::pair{arm, g.start_s}) !=
                       signals->off_plan.end()) {
      ++c.off_plan;
      continue;
    }
    double err = std::numeric_limits<double>::infinity();
    if (const auto it = sim.find(arm); it != sim.end())
      for (const double b : it->second) err = std::min(err, std::abs(b - g.start_s));
    if (err <= 1) ++c.within_1s;
    c.max_abs_error_s = std::max(c.max_abs_error_s, err), c.mean_abs_error_s += err;
  }
  for (auto& [arm, c] : by_arm) {
    if (c.observed > c.off_plan) c.mean_abs_error_s /= static_cast<double>(c.observed - c.off_plan);
    chk.greens.push_back(c);
  }
  std::map<std::pair<std::string, std::string>, std::pair<SumoMovementCount, std::vector<double>>> mv;
  for (const auto& c : plan.connections) {
    auto& m = mv[{c.from, c.to}].first;
    m.from = c.from, m.to = c.to;
  }
  for (const auto& t : dem.trips) {
    const auto it = routes.find(std::to_string(t.vehicle));
    if (it != routes.end() && it->second.exit_s.size() == it->second.edges.size()) ++chk.arrived;
    if (t.route.size() != 2 || !(t.observed_exit_s <= dem.recording_s)) continue;
    auto& [m, delays] = mv[{t.route[0], t.route[1]}];
    ++m.observed;
    if (it == routes.end() || it->second.exit_s.empty() || it->second.edges.empty() ||
        it->second.edges[0] != t.route[0])
      continue;
    const double exit = it->second.exit_s[0];
    if (exit <= dem.recording_s) ++m.simulated;
    delays.push_back(exit - t.observed_exit_s);
  }
  for (auto& [k, v] : mv) {
    if (!v.second.empty()) v.first.median_delay_s = percentile_linear(v.second, 50);
    chk.movements.push_back(v.first);
  }
  return chk;
}

}  // namespace geotrack::exports
