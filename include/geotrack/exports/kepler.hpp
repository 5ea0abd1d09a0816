// SPDX-License-Identifier: MIT
/// @file kepler.gl trips (docs/exports.md, "kepler.gl"): a GeoJSON FeatureCollection of one
/// LineString per vehicle whose positions are `[lon, lat, 0, t]`, `t` integer Unix milliseconds
/// (kepler.gl's trip layer animates on the 4th coordinate and breaks on fractional timestamps) or,
/// as an option, seconds from frame 0; plus a kepler.gl map configuration with a trip layer.
/// Streams vehicle by vehicle through io::AtomicWriter.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include "geotrack/core/text.hpp"
#include "geotrack/exports/dataset_input.hpp"
#include "geotrack/traffic/heading.hpp"

namespace geotrack::exports {

struct KeplerOptions {
  /// The 4th coordinate: integer Unix milliseconds from Timestamp (default, needs the column)
  /// or seconds from frame 0 (Frame_Number / fps, 3 decimals).
  enum class Time : std::uint8_t { unix_ms, seconds } time = Time::unix_ms;
  double fps = 29.97002997;      ///< frame rate (frames/s), > 0; default the sample's 30000/1001
  double utc_offset_h = 0;       ///< the timestamps are UTC + this (hours); default 0 (taken as UTC)
  int coordinate_decimals = 7;   ///< decimals of lon / lat (deg), 0..15; default 7 (~1 cm, RFC 7946's advice)
  std::filesystem::path config;  ///< where to write the kepler.gl map configuration ("" = none)
};
inline void validate(const KeplerOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", std::to_string(o.fps));
  if (o.coordinate_decimals < 0 || o.coordinate_decimals > 15)
    throw make_error({"", 0, "coordinate_decimals"}, "must be in 0..15", std::to_string(o.coordinate_decimals));
}

/// Writes the trips GeoJSON (and the configuration when `o.config` is set).
/// @throws Error for a missing Vehicle_ID, Frame_Number, Latitude, Longitude or (unix_ms) Timestamp
/// column, invalid options, or an I/O failure (nothing is left at `out` then).
[[nodiscard]] inline ExportReport write_kepler_trips(const DatasetInput& in, const std::filesystem::path& out,
                                                     const KeplerOptions& o, const Provenance& prov) {
  validate(o);
  in.require({Col::vehicle_id, Col::frame, Col::latitude, Col::longitude}, "kepler.gl");
  if (o.time == KeplerOptions::Time::unix_ms && !in.has(Col::timestamp))
    throw make_error({in.path.string(), 1, "Timestamp"},
                     "the kepler.gl export with Unix-millisecond times needs this column and the header lacks it (or "
                     "use seconds from frame 0)");
  const auto& t = in.table;
  ExportReport rep;
  rep.rows = t.size();
  if (t.empty()) rep.status = Status::empty_input;
  const std::vector<std::int64_t> ms = o.time == KeplerOptions::Time::unix_ms && !t.empty()
                                           ? row_unix_ms(in, o.fps, o.utc_offset_h)
                                           : std::vector<std::int64_t>{};
  const auto order = traffic::detail::rows_by_vehicle(t.vehicle_id, t.frame);
  const auto vehicles = summarize_vehicles(t, order);
  io::AtomicWriter w(out);
  std::string s =
      "{\"type\": \"FeatureCollection\", \"name\": \"geotrack_trips\", \"geotrack\": " + provenance_json(prov) +
      ", \"features\": [\n";
  bool first_feature = true;
  double lat_sum = 0, lon_sum = 0;
  std::size_t n_pos = 0;
  for (const auto& v : vehicles) {
    std::size_t valid = 0;
    for (std::size_t k = v.begin; k < v.end; ++k)
      valid += std::isfinite(t.latitude[order[k]]) && std::isfinite(t.longitude[order[k]]);
    rep.skipped_rows += v.rows - valid;
    if (valid < 2) {
      ++rep.skipped_vehicles;
      continue;
    }
    ++rep.vehicles;
    if (!first_feature) s += ",\n";
    first_feature = false;
    s += "{\"type\": \"Feature\", \"properties\": {\"vehicle_id\": ";
    append_int(s, v.id);
    s += ", \"vehicle_class\": ";
    append_int(s, v.vehicle_class);
    s += ", \"class_name\": \"";
    s += class_name(v.vehicle_class);
    s += "\", \"length_m\": ";
    std::isfinite(v.length_m) ? append_fixed(s, v.length_m, 2) : void(s += "null");
    s += ", \"width_m\": ";
    std::isfinite(v.width_m) ? append_fixed(s, v.width_m, 2) : void(s += "null");
    s += ", \"first_frame\": ";
    append_int(s, v.first_frame);
    s += ", \"last_frame\": ";
    append_int(s, v.last_frame);
    s += ", \"mean_speed_kmh\": ";
    std::isfinite(v.mean_speed_kmh) ? append_fixed(s, v.mean_speed_kmh, 1) : void(s += "null");
    s += "}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": [";
    bool first = true;
    for (std::size_t k = v.begin; k < v.end; ++k) {
      const std::size_t i = order[k];
      if (!std::isfinite(t.latitude[i]) || !std::isfinite(t.longitude[i])) continue;
      if (!first) s += ", ";
      first = false;
      s += '[';
      append_fixed(s, t.longitude[i], o.coordinate_decimals);
      s += ", ";
      append_fixed(s, t.latitude[i], o.coordinate_decimals);
      s += ", 0, ";
      if (o.time == KeplerOptions::Time::unix_ms)
        append_int(s, ms[i]);
      else
        append_fixed(s, static_cast<double>(t.frame[i]) / o.fps, 3);
      s += ']';
      lat_sum += t.latitude[i], lon_sum += t.longitude[i], ++n_pos, ++rep.written;
    }
    s += "]}}";
    if (s.size() > (1u << 20)) w.stream().write(s.data(), static_cast<std::streamsize>(s.size())), s.clear();
  }
  s += "\n]}\n";
  w.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
  w.commit();
  rep.files.push_back(out);
  if (!o.config.empty()) {
    const double lat = n_pos ? lat_sum / static_cast<double>(n_pos) : 0,
                 lon = n_pos ? lon_sum / static_cast<double>(n_pos) : 0;
    std::string c =
        "{\"version\": \"v1\", \"config\": {\"visState\": {\"layers\": [{\"id\": \"geotrack_trips\", \"type\": "
        "\"trip\", "
        "\"config\": {\"dataId\": " +
        json_string(out.stem().string()) +
        ", \"label\": \"geotrack trajectories\", \"columns\": {\"geojson\": \"_geojson\"}, \"isVisible\": true, "
        "\"visConfig\": {\"opacity\": 0.8, \"thickness\": 2, \"trailLength\": " +
        std::string(o.time == KeplerOptions::Time::unix_ms ? "3000" : "3") +
        "}}}], \"layerBlending\": \"normal\", \"animationConfig\": {\"currentTime\": null, \"speed\": 1}}, "
        "\"mapState\": {\"latitude\": ";
    append_fixed(c, lat, 7);
    c += ", \"longitude\": ";
    append_fixed(c, lon, 7);
    c += ", \"zoom\": 17, \"bearing\": 0, \"pitch\": 0}, \"mapStyle\": {\"styleType\": \"dark\"}}}\n";
    io::write_file_atomic(o.config, c);
    rep.files.push_back(o.config);
  }
  return rep;
}

}  // namespace geotrack::exports
