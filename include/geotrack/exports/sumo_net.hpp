// SPDX-License-Identifier: MIT
/// @file What geotrack reads back from SUMO (docs/layouts.md, "A SUMO scenario"): the lanes and
/// connections of a `.net.xml` that netconvert wrote, the matching of observed positions onto
/// its lanes, and the XML elements of SUMO's outputs (statistics, TLS switch times, vehicle
/// routes). The reader is a tag scanner for the regular XML that SUMO's own tools write (elements,
/// attributes, the five predefined entities, comments and declarations skipped), not a general
/// XML parser.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/exports/sumo_fcd.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::exports {

/// One XML start tag: its name, its attributes in order, its line (1-based).
struct XmlTag {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  std::int64_t line = 0;
  bool closing = false;  ///< `</name>`
  [[nodiscard]] const std::string* find(std::string_view key) const noexcept {
    for (const auto& [k, v] : attributes)
      if (k == key) return &v;
    return nullptr;
  }
  [[nodiscard]] std::string get(std::string_view key, std::string_view fallback = {}) const {
    const std::string* v = find(key);
    return v ? *v : std::string(fallback);
  }
};

namespace detail {

[[nodiscard]] inline std::string xml_unescape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    static constexpr std::pair<std::string_view, char> kEntities[] = {
        {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
    bool done = false;
    for (const auto& [e, c] : kEntities)
      if (s.substr(i, e.size()) == e) {
        out += c, i += e.size() - 1, done = true;
        break;
      }
    if (!done) out += '&';
  }
  return out;
}

}  // namespace detail

/// Calls `f(const XmlTag&)` for every start, empty-element and end tag of `text`, in order.
/// @throws Error naming `file` and the line of an unterminated tag or attribute.
template <class F>
void scan_xml(std::string_view text, const std::string& file, F&& f) {
  std::int64_t line = 1;
  std::size_t i = 0;
  const auto advance_to = [&](std::size_t j) {
    line += static_cast<std::int64_t>(
        std::count(text.begin() + static_cast<std::ptrdiff_t>(i), text.begin() + static_cast<std::ptrdiff_t>(j), '\n'));
    i = j;
  };
  while (true) {
    const std::size_t lt = text.find('<', i);
    if (lt == std::string_view::npos) return;
    advance_to(lt);
    if (text.substr(i, 4) == "<!--") {
      const std::size_t e = text.find("-->", i);
      if (e == std::string_view::npos) throw make_error({file, line}, "unterminated comment");
      advance_to(e + 3);
      continue;
    }
    if (text.substr(i, 2) == "<?" || text.substr(i, 2) == "<!") {
      const std::size_t e = text.find('>', i);
      if (e == std::string_view::npos) throw make_error({file, line}, "unterminated declaration");
      advance_to(e + 1);
      continue;
    }
    XmlTag tag;
    tag.line = line;
    std::size_t j = i + 1;
    if (j < text.size() && text[j] == '/') tag.closing = true, ++j;
    const std::size_t name_end = text.find_first_of(" \t\r\n/>", j);
    if (name_end == std::string_view::npos) throw make_error({file, line}, "unterminated tag");
    tag.name = std::string(text.substr(j, name_end - j));
    j = name_end;
    while (true) {
      j = text.find_first_not_of(" \t\r\n", j);
      if (j == std::string_view::npos) throw make_error({file, line}, "unterminated tag <" + tag.name + ">");
      if (text[j] == '>' || text[j] == '/') break;
      const std::size_t eq = text.find('=', j);
      if (eq == std::string_view::npos)
        throw make_error({file, line}, "attribute without a value in <" + tag.name + ">");
      std::string key(text.substr(j, eq - j));
      while (!key.empty() && (key.back() == ' ' || key.back() == '\t')) key.pop_back();
      const std::size_t q = text.find_first_of("\"'", eq);
      if (q == std::string_view::npos) throw make_error({file, line}, "unquoted attribute " + key);
      const std::size_t qe = text.find(text[q], q + 1);
      if (qe == std::string_view::npos) throw make_error({file, line}, "unterminated attribute " + key);
      tag.attributes.emplace_back(std::move(key), detail::xml_unescape(text.substr(q + 1, qe - q - 1)));
      j = qe + 1;
    }
    const std::size_t close = text.find('>', j);
    if (close == std::string_view::npos) throw make_error({file, line}, "unterminated tag <" + tag.name + ">");
    f(static_cast<const XmlTag&>(tag));
    advance_to(close + 1);
  }
}

/// A SUMO shape attribute ("x,y x,y ..."). @throws Error naming `where` for a malformed point.
[[nodiscard]] inline std::vector<Vec2> parse_sumo_shape(std::string_view s, const SourceLocation& where) {
  std::vector<Vec2> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const std::size_t e = std::min(s.find(' ', i), s.size());
    if (e > i) {
      const std::string_view p = s.substr(i, e - i);
      const std::size_t c = p.find(',');
      if (c == std::string_view::npos) throw make_error(where, "a shape point needs x,y", std::string(p));
      const std::size_t c2 = p.find(',', c + 1);  // x,y,z: the height is dropped
      out.emplace_back(parse_double(p.substr(0, c), where),
                       parse_double(p.substr(c + 1, c2 == std::string_view::npos ? p.npos : c2 - c - 1), where));
    }
    i = e + 1;
  }
  return out;
}

/// One lane of a SUMO network.
struct SumoNetLane {
  std::string id;    ///< e.g. "W_in_0"; internal lanes start with ':'
  std::string edge;  ///< its edge
  int index = 0;     ///< 0 = the rightmost lane (right-hand traffic)
  bool internal = false;
  double length_m = 0, width_m = 3.2, speed_mps = 0;
  std::vector<Vec2> shape;  ///< net coordinates (m)
};

/// One connection of a SUMO network.
struct SumoNetConnection {
  std::string from, to;
  int from_lane = 0, to_lane = 0;
  std::string via;        ///< the internal lane ('' = none)
  std::string tl;         ///< its traffic light ('' = none)
  int link_index = -1;    ///< its index in the traffic light's states (-1 = none)
  std::string direction;  ///< SUMO's dir: s, l, r, t, L, R
};

/// The parts of a `.net.xml` that geotrack uses.
struct SumoNet {
  std::vector<SumoNetLane> lanes;
  std::vector<SumoNetConnection> connections;     ///< those between normal edges (from internal lanes omitted)
  std::map<std::string, std::size_t> lane_index;  ///< id -> index into lanes
  [[nodiscard]] const SumoNetLane* lane(const std::string& id) const {
    const auto it = lane_index.find(id);
    return it == lane_index.end() ? nullptr : &lanes[it->second];
  }
  /// Links of traffic light `tl`: the number of states its programme needs (max link index + 1).
  [[nodiscard]] int links(const std::string& tl) const noexcept {
    int n = 0;
    for (const auto& c : connections)
      if (c.tl == tl) n = std::max(n, c.link_index + 1);
    return n;
  }
};

/// Parses the text of a `.net.xml`. @throws Error naming `file`, the line and the attribute of a
/// malformed shape or number.
[[nodiscard]] inline SumoNet parse_sumo_net(std::string_view text, const std::string& file) {
  SumoNet net;
  std::string edge;
  bool internal = false;
  scan_xml(text, file, [&](const XmlTag& t) {
    if (t.closing) {
      if (t.name == "edge") edge.clear();
      return;
    }
    if (t.name == "edge") {
      edge = t.get("id"), internal = t.get("function") == "internal";
    } else if (t.name == "lane" && !edge.empty()) {
      SumoNetLane l;
      l.id = t.get("id"), l.edge = edge, l.internal = internal;
      const SourceLocation at{file, t.line, "lane " + l.id};
      l.index = static_cast<int>(parse_double(t.get("index", "0"), at));
      l.length_m = parse_double(t.get("length", "0"), at);
      l.speed_mps = parse_double(t.get("speed", "0"), at);
      if (const std::string* w = t.find("width")) l.width_m = parse_double(*w, at);
      l.shape = parse_sumo_shape(t.get("shape"), at);
      net.lane_index[l.id] = net.lanes.size();
      net.lanes.push_back(std::move(l));
    } else if (t.name == "connection") {
      const std::string from = t.get("from");
      if (from.empty() || from.front() == ':') return;
      SumoNetConnection c;
      const SourceLocation at{file, t.line, "connection"};
      c.from = from, c.to = t.get("to"), c.via = t.get("via"), c.tl = t.get("tl"), c.direction = t.get("dir");
      c.from_lane = static_cast<int>(parse_double(t.get("fromLane", "0"), at));
      c.to_lane = static_cast<int>(parse_double(t.get("toLane", "0"), at));
      c.link_index = static_cast<int>(parse_double(t.get("linkIndex", "-1"), at));
      net.connections.push_back(std::move(c));
    }
  });
  return net;
}

/// Reads a `.net.xml`. @throws Error naming the file when it cannot be read or is malformed.
[[nodiscard]] inline SumoNet read_sumo_net(const std::filesystem::path& path) {
  return parse_sumo_net(read_file(path), path.string());
}

/// Where positions lie on a network's lanes, row-aligned with the positions given.
struct SumoLanePositions {
  std::vector<std::int32_t> lane;  ///< index into SumoNet::lanes, -1 = on none
  std::vector<double> pos_m;       ///< distance along the lane's shape from its start (m)
  std::size_t matched = 0;         ///< positions on a lane
};

struct SumoMatchOptions {
  double lateral_tolerance_m = 0.5;   ///< beyond the lane's half width (m), >= 0; default 0.5
  double heading_tolerance_deg = 60;  ///< of the lane's direction at the foot (deg); default 60
};

/// Matches positions (net coordinates, m) with headings (radians, counter-clockwise from +x; NaN =
/// unknown: no heading test) onto the network's lanes: the nearest lane whose shape is within half
/// its width plus the tolerance and whose direction at the foot is within the heading tolerance.
[[nodiscard]] inline SumoLanePositions match_sumo_lanes(const SumoNet& net, std::span<const Vec2> p,
                                                        std::span<const double> heading_rad,
                                                        const SumoMatchOptions& o = {}) {
  SumoLanePositions out;
  out.lane.assign(p.size(), -1), out.pos_m.assign(p.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<Eigen::AlignedBox2d> box;
  for (const auto& l : net.lanes)
    box.push_back(traffic::detail::grown_box(l.shape, l.width_m / 2 + o.lateral_tolerance_m));
  const double cos_tol = std::cos(o.heading_tolerance_deg * std::numbers::pi / 180);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i].x()) || !std::isfinite(p[i].y())) continue;
    const bool has_heading = i < heading_rad.size() && std::isfinite(heading_rad[i]);
    const Vec2 u = has_heading ? Vec2(std::cos(heading_rad[i]), std::sin(heading_rad[i])) : Vec2(0, 0);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t l = 0; l < net.lanes.size(); ++l) {
      const SumoNetLane& L = net.lanes[l];
      if (L.shape.size() < 2 || !box[l].contains(p[i])) continue;
      const auto f = traffic::detail::project_onto(L.shape, p[i]);
      if (f.distance > L.width_m / 2 + o.lateral_tolerance_m || f.distance >= best) continue;
      if (has_heading) {
        if (traffic::detail::direction_at(L.shape, f.s, u).dot(u) < cos_tol) continue;  // none on a 0-length lane
      }
      best = f.distance, out.lane[i] = static_cast<std::int32_t>(l), out.pos_m[i] = std::max(0.0, f.s);
    }
    if (out.lane[i] >= 0) ++out.matched;
  }
  return out;
}

/// The matched positions as the FCD's lanes (the network's lane IDs).
[[nodiscard]] inline FcdLanes fcd_lanes(const SumoNet& net, const SumoLanePositions& p) {
  FcdLanes f;
  for (const auto& l : net.lanes) f.names.push_back(l.id);
  f.lane = p.lane, f.pos_m = p.pos_m;
  return f;
}

}  // namespace geotrack::exports
