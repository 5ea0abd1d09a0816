// SPDX-License-Identifier: MIT
/// @file Lane layout files of synthetic flights (docs/synthetic.md, "Layout files"): lanes as
/// polylines with widths in the direction of travel, routes (turning relations: entry lane -> exit
/// lane, movement, signal group, flow) and parking spots, in scene pixels; the reader, writer and
/// checks; the built-in layout of scene 00003 as such a file; and a layout derived from a geo-trax
/// road segmentation (lane quadrilaterals) and, where one exists, a dataset that drove on it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/lanes.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/sim/lanes.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::sim {

/// One lane: a polyline in the direction of travel (scene px) and its width.
struct LaneSpec {
  std::string name;
  std::vector<Vec2> points;  ///< >= 2 distinct points
  double width_px = 60;      ///< > 0
  std::int64_t line = 0;     ///< line in the file (messages)
};

/// One turning relation: vehicles enter on `from`, stop at its end when their group is red, cross
/// the intersection on a cubic Bezier tangent to both lanes and leave on `to`.
struct RouteSpec {
  std::string name;
  std::string from;  ///< entry lane
  std::string to;    ///< exit lane; "" = none (the route is the entry lane alone)
  Movement movement = Movement::straight;
  int signal_group = 0;         ///< green phase index; < 0 = no signal
  double flow_veh_per_h = 400;  ///< arrivals at the entry lane's start (vehicles per hour), >= 0
  std::int64_t line = 0;
};

/// A layout as written in a file.
struct LayoutSpec {
  std::string scene;                         ///< scene name (e.g. "00972")
  double width_px = 3840, height_px = 2160;  ///< the scene image the coordinates refer to (px)
  double gsd_m_per_px = 0;                   ///< the ground sampling distance the widths assume (m/px), 0 = not stated
  int signal_groups = 0;                     ///< green phases (split phasing); 0 = max group + 1
  std::vector<LaneSpec> lanes;
  std::vector<RouteSpec> routes;
  std::vector<ParkingSpot> parking;
};

/// @throws Error naming the file, line and field: a lane with fewer than 2 distinct points or a
/// width <= 0, a duplicate lane or route name, a route naming an unknown lane, a negative flow, a
/// group beyond signal_groups, no route at all.
inline void validate(const LayoutSpec& s, const std::string& file = {}) {
  std::set<std::string> names;
  for (const auto& l : s.lanes) {
    if (!names.insert(l.name).second) throw make_error({file, l.line, "lane"}, "duplicate lane name", l.name);
    if (!(l.width_px > 0)) throw make_error({file, l.line, "width_px"}, "must be > 0", value_text(l.width_px));
    double len = 0;
    for (std::size_t i = 1; i < l.points.size(); ++i) len += (l.points[i] - l.points[i - 1]).norm();
    if (l.points.size() < 2 || !(len > 0))
      throw make_error({file, l.line, "points"}, "a lane needs two distinct points", l.name);
  }
  if (s.routes.empty()) throw make_error({file, 0, "route"}, "the layout has no route");
  std::set<std::string> routes;
  int max_group = -1;
  for (const auto& r : s.routes) {
    if (!routes.insert(r.name).second) throw make_error({file, r.line, "route"}, "duplicate route name", r.name);
    if (!names.count(r.from)) throw make_error({file, r.line, "from"}, "unknown lane", r.from);
    if (!r.to.empty() && !names.count(r.to)) throw make_error({file, r.line, "to"}, "unknown lane", r.to);
    if (!(r.flow_veh_per_h >= 0))
      throw make_error({file, r.line, "flow"}, "must be >= 0", value_text(r.flow_veh_per_h));
    max_group = std::max(max_group, r.signal_group);
  }
  if (s.signal_groups > 0 && max_group >= s.signal_groups)
    throw make_error({file, 0, "signal_groups"}, "a route's group is beyond signal_groups - 1", value_text(max_group));
}

/// The layout the simulator runs: each route is its entry lane, the Bezier connector and its exit
/// lane (the entry lane's end is the stop line).
/// @throws Error when the spec is invalid (validate()).
[[nodiscard]] inline Layout build_layout(const LayoutSpec& s) {
  validate(s);
  std::map<std::string, const LaneSpec*> lane;
  for (const auto& l : s.lanes) lane[l.name] = &l;
  Layout out;
  out.scene = s.scene;
  int max_group = 0;
  for (const auto& r : s.routes) {
    const LaneSpec& a = *lane.at(r.from);
    std::vector<Vec2> pts(a.points.begin(), a.points.end() - (r.to.empty() ? 0 : 1));
    double stop = 0;
    for (std::size_t i = 1; i < a.points.size(); ++i) stop += (a.points[i] - a.points[i - 1]).norm();
    if (!r.to.empty()) {
      const LaneSpec& b = *lane.at(r.to);
      const Vec2 a1 = a.points.back(), b0 = b.points.front();
      const Vec2 ta = (a1 - a.points[a.points.size() - 2]).normalized(), tb = (b.points[1] - b0).normalized();
      const auto mid = detail::bezier(a1, ta, b0, tb);
      pts.insert(pts.end(), mid.begin(), mid.end());
      pts.insert(pts.end(), b.points.begin() + 1, b.points.end());
    }
    Route rt;
    rt.path = Path(r.name, pts);
    rt.movement = r.movement;
    rt.signal_group = r.signal_group;
    rt.stop_s_px = r.to.empty() && r.signal_group < 0 ? 0 : stop;
    rt.flow_veh_per_h = r.flow_veh_per_h;
    out.routes.push_back(std::move(rt));
    max_group = std::max(max_group, r.signal_group + 1);
  }
  out.parking = s.parking;
  out.signal_groups = s.signal_groups > 0 ? s.signal_groups : std::max(1, max_group);
  return out;
}

namespace detail {
inline std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace detail

/// The layout file's text (docs/synthetic.md, "Layout files").
[[nodiscard]] inline std::string format_layout(const LayoutSpec& s) {
  using detail::num;
  std::string o = "geotrack-layout 1\n";
  o += "scene " + s.scene + " " + num(s.width_px) + " " + num(s.height_px) + "\n";
  if (s.gsd_m_per_px > 0) o += "gsd " + num(s.gsd_m_per_px) + "\n";
  if (s.signal_groups > 0) o += "signal_groups " + std::to_string(s.signal_groups) + "\n";
  o += "# lane NAME WIDTH_PX X,Y X,Y ...   (scene px, in the direction of travel)\n";
  for (const auto& l : s.lanes) {
    o += "lane " + l.name + " " + num(l.width_px);
    for (const auto& p : l.points) o += " " + num(p.x()) + "," + num(p.y());
    o += "\n";
  }
  o += "# route NAME FROM_LANE TO_LANE|- straight|left|right GROUP FLOW_VEH_PER_H\n";
  for (const auto& r : s.routes)
    o += "route " + r.name + " " + r.from + " " + (r.to.empty() ? "-" : r.to) + " " + to_string(r.movement) + " " +
         std::to_string(r.signal_group) + " " + num(r.flow_veh_per_h) + "\n";
  if (!s.parking.empty()) o += "# parking X,Y HEADING_DEG   (heading in image axes, atan2(dy, dx))\n";
  for (const auto& p : s.parking)
    o += "parking " + num(p.centre.x()) + "," + num(p.centre.y()) + " " + num(p.heading_rad * 180 / std::numbers::pi) +
         "\n";
  return o;
}

/// Writes the file atomically.
inline void write_layout(const std::filesystem::path& path, const LayoutSpec& s) {
  io::write_file_atomic(path, format_layout(s));
}

/// Reads a layout file. @throws Error naming the file, line and field for an unknown keyword, a
/// missing or malformed value, and everything validate() refuses.
[[nodiscard]] inline LayoutSpec read_layout(const std::filesystem::path& path) {
  io::LineReader r(path);
  LayoutSpec s;
  std::string_view line;
  bool magic = false;
  auto point = [&](std::string_view t, const char* field) {
    const auto c = t.find(',');
    if (c == std::string_view::npos) throw make_error(r.where(field), "expected a point X,Y", t);
    return Vec2(io::parse_double(t.substr(0, c), r.where(field)), io::parse_double(t.substr(c + 1), r.where(field)));
  };
  while (r.next(line)) {
    std::string_view t = io::trim(line);
    if (const auto h = t.find('#'); h != std::string_view::npos) t = io::trim(t.substr(0, h));
    if (t.empty()) continue;
    const auto f = split_blanks(t);  // blanks only: points are `X,Y`, split_fields would split them
    const std::string key(f[0]);
    auto need = [&](std::size_t n, const char* what) {
      if (f.size() < n) throw make_error(r.where(key), std::string("expected ") + what, t);
    };
    if (!magic) {
      if (key != "geotrack-layout" || f.size() < 2 || f[1] != "1")
        throw make_error(r.where("header"), "not a geotrack layout file (first line must be 'geotrack-layout 1')", t);
      magic = true;
      continue;
    }
    if (key == "scene") {
      need(4, "scene NAME WIDTH_PX HEIGHT_PX");
      s.scene = std::string(f[1]);
      s.width_px = io::parse_double(f[2], r.where("width_px")),
      s.height_px = io::parse_double(f[3], r.where("height_px"));
      if (!(s.width_px > 0 && s.height_px > 0)) throw make_error(r.where("scene"), "the image size must be > 0 px", t);
    } else if (key == "gsd") {
      need(2, "gsd M_PER_PX");
      s.gsd_m_per_px = io::parse_double(f[1], r.where("gsd"));
      if (!(s.gsd_m_per_px > 0)) throw make_error(r.where("gsd"), "must be > 0", f[1]);
    } else if (key == "signal_groups") {
      need(2, "signal_groups N");
      s.signal_groups = static_cast<int>(io::parse_int(f[1], r.where("signal_groups")));
      if (s.signal_groups < 1) throw make_error(r.where("signal_groups"), "must be >= 1", f[1]);
    } else if (key == "lane") {
      need(5, "lane NAME WIDTH_PX X,Y X,Y ...");
      LaneSpec l{std::string(f[1]), {}, io::parse_double(f[2], r.where("width_px")), r.where().line};
      for (std::size_t i = 3; i < f.size(); ++i) l.points.push_back(point(f[i], "points"));
      s.lanes.push_back(std::move(l));
    } else if (key == "route") {
      need(7, "route NAME FROM_LANE TO_LANE|- straight|left|right GROUP FLOW_VEH_PER_H");
      RouteSpec rt{std::string(f[1]),
                   std::string(f[2]),
                   f[3] == "-" ? std::string() : std::string(f[3]),
                   Movement::straight,
                   0,
                   0,
                   r.where().line};
      if (f[4] == "left")
        rt.movement = Movement::left;
      else if (f[4] == "right")
        rt.movement = Movement::right;
      else if (f[4] != "straight")
        throw make_error(r.where("movement"), "expected straight, left or right", f[4]);
      rt.signal_group = static_cast<int>(io::parse_int(f[5], r.where("group")));
      rt.flow_veh_per_h = io::parse_double(f[6], r.where("flow"));
      s.routes.push_back(std::move(rt));
    } else if (key == "parking") {
      need(3, "parking X,Y HEADING_DEG");
      s.parking.push_back(
          {point(f[1], "parking"), io::parse_double(f[2], r.where("heading_deg")) * std::numbers::pi / 180});
    } else {
      throw make_error(r.where("keyword"), "unknown keyword (scene, gsd, signal_groups, lane, route, parking)", key);
    }
  }
  if (!magic) throw make_error({path.string()}, "empty layout file");
  validate(s, path.string());
  return s;
}

/// The built-in layout of scene 00003 (songdo_00003_layout) as lanes and routes: build_layout of
/// it gives the same paths.
[[nodiscard]] inline LayoutSpec songdo_00003_spec(double through_flow = 400, double turn_flow = 160) {
  using detail::Arm;
  const double w = 60;
  const Arm west{{-300, 1331}, {1550, 1277}, w}, east{{4140, 1239}, {2590, 1289}, w};
  const Arm north{{2681, -300}, {2270, 850}, w}, south{{1989, 2460}, {1989, 1705}, w};
  LayoutSpec s;
  s.scene = "00003", s.gsd_m_per_px = 0.05, s.signal_groups = 4;
  std::set<std::string> have;
  auto in = [&](const Arm& a, const std::string& arm, int i) {
    const std::string n = arm + "-in-" + std::to_string(i);
    if (have.insert(n).second) {
      const auto [p0, p1] = a.in_lane(i);
      s.lanes.push_back({n, {p0, p1}, w, 0});
    }
    return n;
  };
  auto out = [&](const Arm& a, const std::string& arm, int j) {
    const std::string n = arm + "-out-" + std::to_string(j);
    if (have.insert(n).second) {
      const auto [p0, p1] = a.out_lane(j);
      s.lanes.push_back({n, {p0, p1}, w, 0});
    }
    return n;
  };
  using M = Movement;
  auto route = [&](const char* name, const Arm& a, const char* an, int i, const Arm& b, const char* bn, int j, M m,
                   int g, double f) {
    s.routes.push_back({name, in(a, an, i), out(b, bn, j), m, g, f, 0});
  };
  route("EB-left", west, "W", 1, north, "N", 1, M::left, 0, turn_flow);
  route("EB-straight-2", west, "W", 2, east, "E", 2, M::straight, 0, through_flow);
  route("EB-straight-3", west, "W", 3, east, "E", 3, M::straight, 0, through_flow);
  route("EB-right", west, "W", 4, south, "S", 3, M::right, 0, turn_flow);
  route("WB-left", east, "E", 1, south, "S", 1, M::left, 1, turn_flow);
  route("WB-straight-2", east, "E", 2, west, "W", 2, M::straight, 1, through_flow);
  route("WB-right", east, "E", 3, north, "N", 4, M::right, 1, turn_flow);
  route("SB-left", north, "N", 1, east, "E", 1, M::left, 2, turn_flow);
  route("SB-straight-2", north, "N", 2, south, "S", 2, M::straight, 2, through_flow);
  route("SB-straight-3", north, "N", 3, south, "S", 3, M::straight, 2, through_flow);
  route("SB-right", north, "N", 5, west, "W", 3, M::right, 2, turn_flow);
  route("NB-left", south, "S", 1, west, "W", 1, M::left, 3, turn_flow);
  route("NB-straight-2", south, "S", 2, north, "N", 2, M::straight, 3, through_flow);
  route("NB-straight-3", south, "S", 3, north, "N", 3, M::straight, 3, through_flow);
  route("NB-right", south, "S", 5, east, "E", 3, M::right, 3, turn_flow);
  s.parking = songdo_00003_layout(through_flow, turn_flow).parking;
  return s;
}

/// The lanes as road-segmentation quadrilaterals (section = lane name, lane 1; one per polyline
/// segment, corners tl, bl, br, tr = left-start, left-end, right-end, right-start of the travel
/// direction), e.g. to look up Road_Section/Lane_Number on a synthetic flight.
[[nodiscard]] inline traffic::RoadSegmentation layout_to_segmentation(const LayoutSpec& s) {
  traffic::RoadSegmentation seg;
  for (const auto& l : s.lanes)
    for (std::size_t i = 1; i < l.points.size(); ++i) {
      const Vec2 a = l.points[i - 1], b = l.points[i];
      const Vec2 u = (b - a).normalized(), left(u.y(), -u.x());  // image axes: left of travel = (dy, -dx)
      const double h = l.width_px / 2;
      seg.lanes.push_back({l.name, 1, {a + h * left, b + h * left, b - h * left, a - h * left}});
    }
  return seg;
}

/// How a layout is derived from a segmentation.
struct DeriveOptions {
  double fps = 30000.0 / 1001.0;  ///< frame rate of the dataset (frames/s), > 0
  std::size_t min_run_rows = 5;   ///< a lane counts in a vehicle's sequence after this many rows in it
  std::size_t min_vehicles = 2;   ///< a route needs this many vehicles
  double default_flow = 300;      ///< flow of each lane without a dataset (veh/h)
  double straight_deg = 30;       ///< |heading change| below this is straight (deg)
};

/// What the derivation found.
struct DerivedLayout {
  Status status = Status::ok;  ///< ok; empty_input without lanes
  LayoutSpec spec;
  std::size_t vehicles_used = 0;        ///< dataset vehicles that gave a route
  std::size_t directions_observed = 0;  ///< lanes whose direction the dataset decided
};

namespace detail {
/// The entry direction sector of a heading (image axes, rad): 0..3 = E, S, W, N.
[[nodiscard]] inline int entry_sector(double heading_rad) {
  return static_cast<int>(std::lround(heading_rad / (std::numbers::pi / 2))) & 3;
}
/// Split phasing, one group per entry direction: routes whose signal_group holds their entry
/// sector get the sectors' ranks (in sector order) as groups; `signal_groups` = max(1, sectors).
inline void number_sector_groups(LayoutSpec& s) {
  std::map<int, int> sector_group;
  for (const auto& r : s.routes) sector_group[r.signal_group] = 0;
  int g = 0;
  for (auto& [sector, group] : sector_group) group = g++;
  for (auto& r : s.routes) r.signal_group = sector_group[r.signal_group];
  s.signal_groups = std::max(1, g);
}
}  // namespace detail

/// A layout from lane quadrilaterals (orthophoto px = scene px when the scene is the orthophoto
/// cut-out). Each (section, lane) is one lane: its centre line joins the midpoints of the
/// quadrilateral's short edges, its width is their mean length. With a dataset (Ortho_X/Y), the
/// vehicles decide each lane's direction (the sign of their motion along it) and the routes (each
/// vehicle's first and last lane, by their frequency; flows = vehicles per hour observed; the
/// movement from the heading change; one signal group per entry direction, split phasing).
/// Without one, each lane runs from its first listed short edge to its second and is an
/// unsignalised route of `default_flow` on its own.
[[nodiscard]] inline DerivedLayout layout_from_segmentation(const traffic::RoadSegmentation& seg,
                                                            const traffic::DatasetTable* observed,
                                                            const DeriveOptions& o = {}) {
  DerivedLayout out;
  auto& s = out.spec;
  s.scene = "segmentation";
  if (seg.lanes.empty()) {
    out.status = Status::empty_input;
    return out;
  }
  // one lane per (section, lane): quads in file order, centre segments chained
  std::map<std::pair<std::string, std::int64_t>, std::vector<std::size_t>> groups;
  std::vector<std::pair<std::string, std::int64_t>> order;
  for (std::size_t i = 0; i < seg.lanes.size(); ++i) {
    const auto k = std::make_pair(seg.lanes[i].section, seg.lanes[i].lane);
    if (!groups.count(k)) order.push_back(k);
    groups[k].push_back(i);
  }
  double max_x = 0, max_y = 0;
  for (const auto& k : order) {
    LaneSpec l;
    l.name = k.first + ":" + std::to_string(k.second);
    double wsum = 0;
    for (const std::size_t i : groups[k]) {
      const auto& c = seg.lanes[i].corners;  // tl, bl, br, tr
      for (const auto& p : c) max_x = std::max(max_x, p.x()), max_y = std::max(max_y, p.y());
      const double e01 = (c[0] - c[1]).norm() + (c[3] - c[2]).norm(), e03 = (c[0] - c[3]).norm() + (c[1] - c[2]).norm();
      Vec2 a, b;
      if (e01 >= e03)
        a = (c[0] + c[3]) / 2, b = (c[1] + c[2]) / 2, wsum += e03 / 2;  // long sides tl-bl, tr-br
      else
        a = (c[0] + c[1]) / 2, b = (c[3] + c[2]) / 2, wsum += e01 / 2;
      if (l.points.empty())
        l.points = {a, b};
      else if ((a - l.points.back()).norm() <= (b - l.points.back()).norm())
        l.points.push_back(b);
      else
        l.points.push_back(a);
    }
    l.width_px = wsum / static_cast<double>(groups[k].size());
    s.lanes.push_back(std::move(l));
  }
  s.width_px = std::ceil(max_x), s.height_px = std::ceil(max_y);
  const std::size_t nl = s.lanes.size();
  auto lane_of = [&](const Vec2& p) -> std::int64_t {
    const std::int64_t q = seg.find(p);
    if (q < 0) return -1;
    const auto k =
        std::make_pair(seg.lanes[static_cast<std::size_t>(q)].section, seg.lanes[static_cast<std::size_t>(q)].lane);
    return std::find(order.begin(), order.end(), k) - order.begin();
  };
  if (observed == nullptr || observed->empty()) {
    for (const auto& l : s.lanes) s.routes.push_back({l.name, l.name, "", Movement::straight, -1, o.default_flow, 0});
    return out;
  }
  // per vehicle: rows in frame order with their lane
  std::map<TrackId, std::vector<std::size_t>> by_id;
  FrameIndex f_lo = std::numeric_limits<FrameIndex>::max(), f_hi = std::numeric_limits<FrameIndex>::min();
  for (std::size_t i = 0; i < observed->size(); ++i) {
    by_id[observed->vehicle_id[i]].push_back(i);
    f_lo = std::min(f_lo, observed->frame[i]), f_hi = std::max(f_hi, observed->frame[i]);
  }
  std::vector<double> along(nl, 0.0);
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> pairs;
  for (auto& [id, rows] : by_id) {
    std::sort(rows.begin(), rows.end(), [&](auto a, auto b) { return observed->frame[a] < observed->frame[b]; });
    std::vector<std::pair<std::int64_t, std::size_t>> runs;  // (lane, rows)
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Vec2 p(observed->ortho_x[rows[k]], observed->ortho_y[rows[k]]);
      if (!p.allFinite()) continue;
      const std::int64_t l = lane_of(p);
      if (l >= 0 && k + 1 < rows.size()) {
        const Vec2 q(observed->ortho_x[rows[k + 1]], observed->ortho_y[rows[k + 1]]);
        const auto& pts = s.lanes[static_cast<std::size_t>(l)].points;
        if (q.allFinite()) along[static_cast<std::size_t>(l)] += (q - p).dot((pts.back() - pts.front()).normalized());
      }
      if (l < 0) continue;
      if (!runs.empty() && runs.back().first == l)
        ++runs.back().second;
      else
        runs.push_back({l, 1});
    }
    std::erase_if(runs, [&](const auto& r) { return r.second < o.min_run_rows; });
    if (runs.empty()) continue;
    pairs[{static_cast<std::size_t>(runs.front().first), static_cast<std::size_t>(runs.back().first)}]++;
  }
  for (std::size_t l = 0; l < nl; ++l)
    if (along[l] != 0) {
      ++out.directions_observed;
      if (along[l] < 0) std::reverse(s.lanes[l].points.begin(), s.lanes[l].points.end());
    }
  const double hours = static_cast<double>(f_hi - f_lo + 1) / o.fps / 3600.0;
  auto heading = [](const Vec2& d) { return std::atan2(d.y(), d.x()); };
  for (const auto& [pr, count] : pairs) {
    if (count < o.min_vehicles) continue;
    const LaneSpec& a = s.lanes[pr.first];
    const LaneSpec& b = s.lanes[pr.second];
    const double h_in = heading(a.points.back() - a.points[a.points.size() - 2]);
    RouteSpec r;
    r.from = a.name;
    r.to = pr.first == pr.second ? std::string() : b.name;
    r.name = a.name + ">" + (r.to.empty() ? std::string("end") : b.name);
    const double dh = r.to.empty() ? 0.0
                                   : std::remainder(heading(b.points[1] - b.points[0]) - h_in, 2 * std::numbers::pi) *
                                         180 / std::numbers::pi;
    r.movement = std::abs(dh) < o.straight_deg ? Movement::straight : dh < 0 ? Movement::left : Movement::right;
    r.signal_group = detail::entry_sector(h_in);  // numbered below
    r.flow_veh_per_h = hours > 0 ? static_cast<double>(count) / hours : o.default_flow;
    s.routes.push_back(r);
    out.vehicles_used += count;
  }
  detail::number_sector_groups(s);
  if (s.routes.empty()) {  // no vehicle crossed: every lane on its own
    for (const auto& l : s.lanes) s.routes.push_back({l.name, l.name, "", Movement::straight, -1, o.default_flow, 0});
    s.signal_groups = 0;
  }
  return out;
}

/// How a layout is made of lanes derived from trajectories.
struct LanesToLayoutOptions {
  double fps = 30000.0 / 1001.0;             ///< frame rate of the dataset the lanes came from (frames/s), > 0
  double piece_m = 5;                        ///< the lanes' polylines keep a point about every piece_m (m), > 0
  double width_px = 3840, height_px = 2160;  ///< the scene image the coordinates refer to (px)
};

/// A layout file of lanes derived from trajectories (traffic::derive_lanes), so that `synth` flies
/// over the derived site: one lane per derived lane (name `<section>:<number>`, its centre line
/// every ~piece_m, an inbound lane ending at its stop line where it has one), one route per turning
/// movement (flow = its vehicles per hour observed, signal group per entry direction as
/// layout_from_segmentation, split phasing), and an unsignalised route of its own for an inbound
/// lane without a movement. A U-turn becomes a left turn (the file has no U-turn).
/// @throws Error for invalid options.
[[nodiscard]] inline DerivedLayout layout_from_lanes(const traffic::LaneDerivation& d,
                                                     const LanesToLayoutOptions& o = {}) {
  if (!(o.fps > 0)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
  if (!(o.piece_m > 0)) throw make_error({"", 0, "piece_m"}, "must be > 0", value_text(o.piece_m));
  DerivedLayout out;
  auto& s = out.spec;
  s.scene = "derived";
  s.width_px = o.width_px, s.height_px = o.height_px, s.gsd_m_per_px = d.gsd_m_per_px;
  if (d.lanes.empty()) {
    out.status = Status::empty_input;
    return out;
  }
  const double piece = o.piece_m / d.gsd_m_per_px;
  for (const auto& l : d.lanes) {
    LaneSpec ls;
    ls.name = l.section + ":" + std::to_string(l.number);
    ls.width_px = l.width_px;
    double len = l.length_px();
    if (l.inbound && std::isfinite(l.stop_s_px)) len = l.stop_s_px;
    const auto n = static_cast<std::size_t>(std::max(1.0, std::round(len / piece)));
    for (std::size_t k = 0; k <= n; ++k)
      ls.points.push_back(
          traffic::detail::point_at(l.centre_px, len * static_cast<double>(k) / static_cast<double>(n)));
    s.lanes.push_back(std::move(ls));
  }
  const double hours = d.frames / o.fps / 3600.0;
  std::set<std::size_t> entries;
  for (const auto& m : d.movements) {
    const auto& a = d.lanes[m.from];
    const Vec2 u = traffic::detail::mean_direction(a.centre_px);
    RouteSpec r;
    r.from = s.lanes[m.from].name, r.to = s.lanes[m.to].name;
    r.name = r.from + ">" + r.to;
    r.movement = m.turn == traffic::Turn::straight ? Movement::straight
                 : m.turn == traffic::Turn::right  ? Movement::right
                                                   : Movement::left;
    r.signal_group = detail::entry_sector(std::atan2(u.y(), u.x()));  // numbered below
    r.flow_veh_per_h = hours > 0 ? static_cast<double>(m.vehicles) / hours : 0;
    s.routes.push_back(r);
    entries.insert(m.from);
    out.vehicles_used += m.vehicles;
  }
  detail::number_sector_groups(s);
  for (std::size_t i = 0; i < d.lanes.size(); ++i) {
    if (entries.count(i) || (!d.lanes[i].inbound && !d.intersection_px.empty())) continue;
    const std::string& name = s.lanes[i].name;
    s.routes.push_back(
        {name, name, "", Movement::straight, -1, hours > 0 ? static_cast<double>(d.lanes[i].vehicles) / hours : 0, 0});
  }
  out.directions_observed = d.lanes.size();
  return out;
}

}  // namespace geotrack::sim
