// SPDX-License-Identifier: MIT
/// @file Gates from a GeoJSON file (a user draws them in QGIS) or from lanes derived from the
/// trajectories, in the dataset's local CRS; gates written back as GeoJSON in WGS84.
///
/// The file is a FeatureCollection of LineString (a count line) and Polygon (a zone: its outer
/// ring) features. Properties, all optional: `name` (default `gate<N>`, 1-based), `role`
/// (`both` | `entry` | `exit` | `none`, default `both`), `approach` (default the name), `inward`
/// (`left` | `right`: the side of the line, looking along its drawing direction, that is inside the
/// site; default the side of the centroid of all gates' midpoints). Coordinates are WGS84
/// longitude / latitude (RFC 7946), or the dataset's local CRS (m) or orthophoto px when the
/// options say so; WGS84 and orthophoto px become local through the affine maps fitted to the
/// dataset's own columns (exact for a site to well under a centimetre).
#pragma once

#include <cstdio>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geotrack/core/affine.hpp"
#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/measures/conflicts.hpp"
#include "geotrack/measures/gates.hpp"
#include "geotrack/traffic/lane_derivation.hpp"

namespace geotrack::measures {

/// The coordinates of a gate file.
enum class GateCoordinates : std::uint8_t {
  automatic,  ///< WGS84 when every point lies within 0.01 deg of the dataset's Longitude/Latitude, else local
  wgs84,      ///< longitude, latitude (deg)
  local,      ///< the dataset's Local_X, Local_Y (m)
  ortho_px,   ///< the dataset's Ortho_X, Ortho_Y (orthophoto px)
};

[[nodiscard]] constexpr const char* to_string(GateCoordinates c) noexcept {
  return c == GateCoordinates::wgs84      ? "wgs84"
         : c == GateCoordinates::local    ? "local"
         : c == GateCoordinates::ortho_px ? "ortho"
                                          : "auto";
}

/// The dataset's maps between its coordinate columns, fitted to its rows.
struct SiteFrame {
  AffineFit local_from_lonlat, lonlat_from_local, local_from_ortho;
  double lon_min = 0, lon_max = 0, lat_min = 0, lat_max = 0;  ///< extent of Longitude/Latitude (deg)
};

[[nodiscard]] inline SiteFrame site_frame(const DatasetTable& d) {
  SiteFrame f;
  f.local_from_lonlat = fit_affine(d.longitude, d.latitude, d.local_x, d.local_y);
  f.lonlat_from_local = f.local_from_lonlat.inverse();
  f.local_from_ortho = fit_affine(d.ortho_x, d.ortho_y, d.local_x, d.local_y);
  bool any = false;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double lon = d.longitude[i], lat = d.latitude[i];
    if (!std::isfinite(lon) || !std::isfinite(lat)) continue;
    if (!any) f.lon_min = f.lon_max = lon, f.lat_min = f.lat_max = lat, any = true;
    f.lon_min = std::min(f.lon_min, lon), f.lon_max = std::max(f.lon_max, lon);
    f.lat_min = std::min(f.lat_min, lat), f.lat_max = std::max(f.lat_max, lat);
  }
  return f;
}

/// Parses gates from GeoJSON text into the local CRS. `file` names the source in messages.
/// @throws Error naming the file, the feature (1-based) and the field for malformed input, an
/// unsupported geometry, an unknown role, coordinates the dataset cannot place, or invalid
/// geometry (validate(Gate)).
[[nodiscard]] inline std::vector<Gate> parse_gates(std::string_view text, const DatasetTable& d,
                                                   GateCoordinates coords = GateCoordinates::automatic,
                                                   const std::string& file = "") {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw make_error({file}, std::string("not valid JSON: ") + e.what());
  }
  // a member's text ('' when missing or not a string: nlohmann's value() would throw for another type)
  const auto text_of = [](const nlohmann::json& o, const char* key) {
    const auto it = o.find(key);
    return it != o.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  if (!j.is_object() || text_of(j, "type") != "FeatureCollection" || !j.contains("features") ||
      !j["features"].is_array())
    throw make_error({file, 0, "type"}, "a gate file is a GeoJSON FeatureCollection with a features array");
  const SiteFrame frame = site_frame(d);
  std::vector<Gate> gates;
  std::vector<int> inward_side;  // +1 left, -1 right, 0 = from the centroid
  std::size_t n = 0;
  try {
    for (const auto& f : j["features"]) {
      ++n;
      const std::string where = "feature " + std::to_string(n);
      const auto fail = [&](const std::string& field, const std::string& why, const std::string& value = "") {
        return make_error({file, 0, where + " " + field}, why, value);
      };
      if (!f.is_object() || !f.contains("geometry") || !f["geometry"].is_object())
        throw fail("geometry", "a feature needs a geometry object");
      const auto& g = f["geometry"];
      const std::string type = text_of(g, "type");
      Gate gate;
      nlohmann::json pts;
      if (type == "LineString") {
        gate.kind = GateKind::line;
        pts = g.value("coordinates", nlohmann::json::array());
      } else if (type == "Polygon") {
        gate.kind = GateKind::zone;
        const auto rings = g.value("coordinates", nlohmann::json::array());
        if (!rings.is_array() || rings.empty()) throw fail("coordinates", "a Polygon needs an outer ring");
        pts = rings[0];
      } else {
        throw fail("geometry.type", "unsupported geometry (LineString or Polygon)", type);
      }
      if (!pts.is_array()) throw fail("coordinates", "must be an array of positions");
      for (const auto& p : pts) {
        if (!p.is_array() || p.size() < 2 || !p[0].is_number() || !p[1].is_number())
          throw fail("coordinates", "a position is [x, y] numbers", p.dump());
        gate.points.emplace_back(p[0].get<double>(), p[1].get<double>());
      }
      if (gate.kind == GateKind::zone && gate.points.size() > 1 && gate.points.front() == gate.points.back())
        gate.points.pop_back();
      if (gate.points.size() < (gate.kind == GateKind::line ? 2u : 3u))
        throw fail("coordinates", gate.kind == GateKind::line ? "a LineString needs at least 2 positions"
                                                              : "a Polygon's ring needs at least 3 distinct positions");
      const auto props =
          f.contains("properties") && f["properties"].is_object() ? f["properties"] : nlohmann::json::object();
      const auto text_prop = [&](const char* key, const std::string& dflt) {
        if (!props.contains(key) || props[key].is_null()) return dflt;
        if (!props[key].is_string())
          throw fail(std::string("properties.") + key, "must be a string", props[key].dump());
        return props[key].get<std::string>();
      };
      gate.name = text_prop("name", "gate" + std::to_string(n));
      gate.approach = text_prop("approach", gate.name);
      const std::string role = text_prop("role", "both");
      if (role == "both")
        gate.role = GateRole::both;
      else if (role == "entry")
        gate.role = GateRole::entry;
      else if (role == "exit")
        gate.role = GateRole::exit;
      else if (role == "none")
        gate.role = GateRole::none;
      else
        throw fail("properties.role", "must be both, entry, exit or none", role);
      const std::string side = text_prop("inward", "");
      if (side != "" && side != "left" && side != "right")
        throw fail("properties.inward", "must be left or right", side);
      inward_side.push_back(side == "left" ? 1 : side == "right" ? -1 : 0);
      // coordinates into the local CRS
      GateCoordinates c = coords;
      if (c == GateCoordinates::automatic) {
        const bool ll =
            frame.local_from_lonlat.ok && std::all_of(gate.points.begin(), gate.points.end(), [&](const Vec2& p) {
              return p.x() >= frame.lon_min - 0.01 && p.x() <= frame.lon_max + 0.01 && p.y() >= frame.lat_min - 0.01 &&
                     p.y() <= frame.lat_max + 0.01;
            });
        c = ll ? GateCoordinates::wgs84 : GateCoordinates::local;
      }
      const AffineFit* map = c == GateCoordinates::wgs84      ? &frame.local_from_lonlat
                             : c == GateCoordinates::ortho_px ? &frame.local_from_ortho
                                                              : nullptr;
      if (map && !map->ok)
        throw fail("coordinates", c == GateCoordinates::wgs84
                                      ? "the dataset has no Longitude/Latitude to place WGS84 gates"
                                      : "the dataset has no Ortho_X/Y to place orthophoto gates");
      if (map)
        for (Vec2& p : gate.points) p = (*map)(p);
      try {
        if (gate.kind == GateKind::line && inward_side.back() != 0) {
          const Vec2 chord = gate.points.back() - gate.points.front();
          if (chord.norm() > 0) gate.inward = Vec2(-chord.y(), chord.x()).normalized() * inward_side.back();
        }
        if (gate.kind == GateKind::zone) validate(gate);
      } catch (const Error& e) {
        throw fail("geometry", e.what());
      }
      gates.push_back(std::move(gate));
    }
  } catch (const nlohmann::json::exception& e) {  // a value of an unexpected type
    throw make_error({file}, std::string("malformed gate file: ") + e.what());
  }
  if (gates.empty()) throw make_error({file, 0, "features"}, "no gate in the file");
  resolve_inward(gates);
  for (std::size_t i = 0; i < gates.size(); ++i) try {
      validate(gates[i]);
    } catch (const Error& e) {
      throw make_error({file, 0, "feature " + std::to_string(i + 1) + " geometry"}, e.what());
    }
  return gates;
}

/// Reads a gate file (parse_gates). @throws Error naming the file for an unreadable file.
[[nodiscard]] inline std::vector<Gate> read_gates(const std::filesystem::path& path, const DatasetTable& d,
                                                  GateCoordinates coords = GateCoordinates::automatic) {
  return parse_gates(read_file(path), d, coords, path.string());
}

/// Closes a cordon of straight line gates around a site: each line is extended at both ends to
/// where it meets its neighbours' lines (neighbours by angle around the gates' centroid), so that a
/// vehicle cutting a corner (a tight right turn) still crosses a gate. An end moves only outwards
/// (a line that already reaches past its neighbour is kept: the arms' lanes decide its extent) and
/// at most `max_extension_m`.
inline void close_cordon(std::vector<Gate>& gates, double max_extension_m = 60) {
  if (gates.size() < 3 || std::any_of(gates.begin(), gates.end(), [](const Gate& g) { return g.points.size() < 2; }))
    return;
  Vec2 c(0, 0);
  for (const Gate& g : gates) c += (g.points.front() + g.points.back()) / 2;
  c /= static_cast<double>(gates.size());
  std::vector<std::size_t> order(gates.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto angle = [&](std::size_t i) {
    const Vec2 m = (gates[i].points.front() + gates[i].points.back()) / 2 - c;
    return std::atan2(m.y(), m.x());
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return angle(a) < angle(b); });
  const std::vector<Gate> orig = gates;
  for (std::size_t k = 0; k < order.size(); ++k) {
    Gate& g = gates[order[k]];
    if (g.kind != GateKind::line || g.points.size() != 2) continue;
    for (const std::size_t nb : {order[(k + 1) % order.size()], order[(k + order.size() - 1) % order.size()]}) {
      const Gate& h = orig[nb];
      if (h.kind != GateKind::line || h.points.size() != 2) continue;
      const Vec2 p = g.points[0], r = g.points[1] - g.points[0], q = h.points[0], s = h.points[1] - h.points[0];
      const double den = detail::cross2(r, s);
      if (std::abs(den) < 1e-9 * r.norm() * s.norm()) continue;  // parallel
      const double t = detail::cross2(q - p, s) / den;
      const Vec2 x = p + t * r;
      const Vec2 hm = (h.points[0] + h.points[1]) / 2;
      // the end of g nearer the neighbour moves to the meeting point when that lies beyond it
      const std::size_t e = (g.points[0] - hm).norm() < (g.points[1] - hm).norm() ? 0 : 1;
      const bool outward = e == 0 ? t < 0 : t > 1;
      if (outward && (x - g.points[e]).norm() <= max_extension_m) g.points[e] = x;
    }
  }
}

struct LaneGateOptions {
  double margin_m = 1.5;  ///< the line reaches this far beyond the arm's outer lane edges (m), >= 0; default 1.5
};

/// Count lines from derived lanes (traffic::derive_lanes on the same dataset): one cordon line
/// per arm of the intersection (the sections `W_in`, `W_in_2`, `W_out` ... make arm `W`), across
/// all its lanes in both directions, at the mean position of its inbound lanes' stop lines (their
/// ends where a lane has none; the outbound lanes' starts on an arm without inbound lanes), role
/// `both`, inward towards the intersection: an inward crossing is an arrival from that arm, an
/// outward one a departure into it. The lines are then extended to meet (close_cordon). Without an
/// intersection area (a road link), each direction gets an entry line (`NB_entry`, role entry) a
/// tenth of its lanes' extent in from their upstream end and an exit line (`NB_exit`) a tenth in
/// from their downstream end: a complete journey drove the stretch between them.
/// @throws Error when the dataset has no Local_X/Y to place the lanes.
[[nodiscard]] inline std::vector<Gate> gates_from_lanes(const traffic::LaneDerivation& lanes, const DatasetTable& d,
                                                        const LaneGateOptions& o = {}) {
  if (!(o.margin_m >= 0)) throw make_error({"", 0, "margin_m"}, "must be >= 0", value_text(o.margin_m));
  const AffineFit to_local = fit_affine(d.ortho_x, d.ortho_y, d.local_x, d.local_y);
  if (!to_local.ok) throw make_error({"", 0, "Local_X"}, "the dataset has no Local_X/Y to place the gates");
  const double scale = to_local.scale();
  std::vector<std::string> arms;
  for (const auto& l : lanes.lanes) {
    const std::string arm = l.section.substr(0, l.section.find('_'));
    if (std::find(arms.begin(), arms.end(), arm) == arms.end()) arms.push_back(arm);
  }
  std::vector<Gate> gates;
  for (const std::string& arm : arms) {
    struct LaneLine {
      std::vector<Vec2> c;  // centre line (local m), travel direction
      double half_w = 0;
      bool inbound = false;
      Vec2 base{0, 0}, dir{0, 0};  // the stop point (inbound) or start (outbound) and the direction there
    };
    std::vector<LaneLine> ls;
    for (const auto& l : lanes.lanes) {
      if (l.section.substr(0, l.section.find('_')) != arm || l.centre_px.size() < 2) continue;
      LaneLine x;
      for (const Vec2& p : l.centre_px) x.c.push_back(to_local(p));
      x.half_w = l.width_px * scale / 2, x.inbound = l.inbound;
      double s = x.inbound ? (std::isfinite(l.stop_s_px) ? l.stop_s_px * scale : 1e300) : 0;
      x.base = x.c.back(), x.dir = (x.c.back() - x.c[x.c.size() - 2]).normalized();
      for (std::size_t i = 1; i < x.c.size(); ++i) {
        const double seg = (x.c[i] - x.c[i - 1]).norm();
        if (s <= seg) {
          x.dir = (x.c[i] - x.c[i - 1]) / std::max(seg, 1e-12);
          x.base = x.c[i - 1] + x.dir * s;
          break;
        }
        s -= seg;
      }
      ls.push_back(std::move(x));
    }
    if (ls.empty()) continue;
    // the lateral extent of the arm's lanes across direction u at the line through b
    const auto line_across = [&](const Vec2& b, const Vec2& u) {
      const Vec2 nrm(-u.y(), u.x());
      double lo = 1e300, hi = -1e300;
      for (const LaneLine& x : ls) {  // each lane's offset where it comes nearest the line
        const auto nearest = std::min_element(x.c.begin(), x.c.end(), [&](const Vec2& p, const Vec2& q) {
          return std::abs(u.dot(p - b)) < std::abs(u.dot(q - b));
        });
        const double off = nrm.dot(*nearest - b);
        lo = std::min(lo, off - x.half_w - o.margin_m), hi = std::max(hi, off + x.half_w + o.margin_m);
      }
      return std::vector<Vec2>{b + nrm * lo, b + nrm * hi};
    };
    if (lanes.intersection_px.empty()) {
      // a road without an intersection: per direction an entry line a tenth of the lanes' extent
      // in from their upstream end and an exit line a tenth in from their downstream end
      Vec2 u(0, 0), b(0, 0);
      std::size_t n = 0;
      for (const LaneLine& x : ls) {
        u += (x.c.back() - x.c.front()).normalized();
        for (const Vec2& p : x.c) b += p, ++n;
      }
      if (!(u.norm() > 0)) continue;
      u.normalize(), b /= static_cast<double>(n);
      double a0 = 1e300, a1 = -1e300;
      for (const LaneLine& x : ls)
        for (const Vec2& p : x.c) a0 = std::min(a0, u.dot(p - b)), a1 = std::max(a1, u.dot(p - b));
      const double len = a1 - a0;
      for (const bool entry : {true, false}) {
        Gate g;
        g.name = arm + (entry ? "_entry" : "_exit"), g.approach = arm, g.kind = GateKind::line;
        g.role = entry ? GateRole::entry : GateRole::exit;
        g.points = line_across(b + u * (entry ? a0 + 0.1 * len : a1 - 0.1 * len), u);
        g.inward = entry ? u : Vec2(-u);  // into the stretch between the two lines
        gates.push_back(std::move(g));
      }
      continue;
    }
    const bool any_in = std::any_of(ls.begin(), ls.end(), [](const LaneLine& x) { return x.inbound; });
    Vec2 b(0, 0), u(0, 0);
    std::size_t n = 0;
    for (const LaneLine& x : ls)
      if (x.inbound == any_in) b += x.base, u += any_in ? x.dir : Vec2(-x.dir), ++n;
    if (!(u.norm() > 0)) continue;
    b /= static_cast<double>(n), u.normalize();  // u points into the intersection
    Gate g;
    g.name = arm, g.approach = arm, g.kind = GateKind::line, g.role = GateRole::both;
    g.points = line_across(b, u);
    g.inward = u;
    gates.push_back(std::move(g));
  }
  if (!lanes.intersection_px.empty()) close_cordon(gates);
  return gates;
}

struct GatesGeoJsonOptions {
  int coordinate_decimals = 8;  ///< decimals of lon / lat (deg), 0..15; default 8 (~1 mm)
};

namespace detail {
/// What a GeoJSON of `what` in WGS84 needs: decimals in 0..15 and the dataset's lon/lat.
inline void check_geojson_output(const SiteFrame& f, const GatesGeoJsonOptions& o, const char* what) {
  if (o.coordinate_decimals < 0 || o.coordinate_decimals > 15)
    throw make_error({"", 0, "coordinate_decimals"}, "must be in 0..15", value_text(o.coordinate_decimals));
  if (!f.lonlat_from_local.ok)
    throw make_error({"", 0, "Longitude"}, std::string("the dataset has no Longitude/Latitude to place the ") + what);
}
}  // namespace detail

/// Gates as a GeoJSON FeatureCollection in WGS84 (through the dataset's Local -> lon/lat map),
/// with the properties parse_gates reads (`inward` written explicitly), so the file reads back to
/// the same gates. `f` is the dataset's site_frame. @throws Error when the dataset has no
/// Longitude/Latitude.
[[nodiscard]] inline std::string format_gates_geojson(const std::vector<Gate>& gates, const SiteFrame& f,
                                                      const GatesGeoJsonOptions& o = {}) {
  detail::check_geojson_output(f, o, "gates");
  std::string s = R"({"type":"FeatureCollection","features":[)";
  for (std::size_t k = 0; k < gates.size(); ++k) {
    const Gate& g = gates[k];
    s += k ? "," : "";
    s += R"({"type":"Feature","geometry":{"type":")";
    s += g.kind == GateKind::line ? "LineString\",\"coordinates\":[" : "Polygon\",\"coordinates\":[[";
    std::vector<Vec2> pts = g.points;
    if (g.kind == GateKind::zone) pts.push_back(pts.front());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec2 ll = f.lonlat_from_local(pts[i]);
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s[%.*f,%.*f]", i ? "," : "", o.coordinate_decimals, ll.x(),
                    o.coordinate_decimals, ll.y());
      s += buf;
    }
    s += g.kind == GateKind::line ? "]}" : "]]}";
    nlohmann::ordered_json p;
    p["name"] = g.name, p["role"] = to_string(g.role), p["approach"] = g.approach;
    if (g.kind == GateKind::line) {
      const Vec2 chord = g.points.back() - g.points.front();
      p["inward"] = Vec2(-chord.y(), chord.x()).dot(g.inward) >= 0 ? "left" : "right";
    }
    s += R"(,"properties":)" + p.dump() + "}";
  }
  s += "]}\n";
  return s;
}

/// The same, placed by the dataset's own columns.
[[nodiscard]] inline std::string format_gates_geojson(const std::vector<Gate>& gates, const DatasetTable& d,
                                                      const GatesGeoJsonOptions& o = {}) {
  return format_gates_geojson(gates, site_frame(d), o);
}

/// Conflicts as GeoJSON points in WGS84 (through the dataset's Local -> lon/lat map), with the
/// columns of format_conflicts as properties (null where a value is absent), for QGIS.
/// @throws Error when the dataset had no Longitude/Latitude or for invalid options.
[[nodiscard]] inline std::string format_conflicts_geojson(const Conflicts& cs, const SiteFrame& f,
                                                          const GatesGeoJsonOptions& o = {}) {
  detail::check_geojson_output(f, o, "conflicts");
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  std::string s = R"({"type":"FeatureCollection","features":[)";
  for (std::size_t k = 0; k < cs.list.size(); ++k) {
    const Conflict& c = cs.list[k];
    const Vec2 ll = f.lonlat_from_local(c.position_m);
    char buf[128];
    std::snprintf(buf, sizeof buf, R"(%s{"type":"Feature","geometry":{"type":"Point","coordinates":[%.*f,%.*f]})",
                  k ? "," : "", o.coordinate_decimals, ll.x(), o.coordinate_decimals, ll.y());
    s += buf;
    nlohmann::ordered_json p;
    p["conflict"] = k + 1, p["type"] = to_string(c.type), p["severity"] = to_string(c.severity);
    p["vehicle_a"] = c.vehicle_a, p["vehicle_b"] = c.vehicle_b, p["time_s"] = c.time_s;
    p["min_ttc_s"] = num(c.min_ttc_s), p["max_drac_mps2"] = num(c.max_drac_mps2), p["pet_s"] = num(c.pet_s);
    p["angle_deg"] = c.angle_deg, p["speed_a_kmh"] = num(c.speed_a_kmh), p["speed_b_kmh"] = num(c.speed_b_kmh);
    s += R"(,"properties":)" + p.dump() + "}";
  }
  s += "]}\n";
  return s;
}

inline void write_gates_geojson(const std::filesystem::path& path, const std::vector<Gate>& gates,
                                const DatasetTable& d, const GatesGeoJsonOptions& o = {}) {
  write_file_atomic(path, format_gates_geojson(gates, d, o));
}

}  // namespace geotrack::measures
