// SPDX-License-Identifier: MIT
/// @file SUMO floating car data (docs/exports.md, "SUMO"): the `fcd-export` XML that
/// `sumo --fcd-output` writes and SUMO's tools read (traceExporter.py, sumolib): per frame a
/// `<timestep time="s">` with one `<vehicle id x y angle type speed [pos lane]/>` per vehicle.
/// x / y are the local metric CRS (Local_X / Local_Y) minus an offset written in a comment (SUMO
/// networks keep coordinates small and positive: a net built with `--offset.x -E0 --offset.y -N0`
/// matches); angle is SUMO's (0 = north, clockwise, degrees); type is the SUMO vehicle class of
/// the vehicle's class (passenger, bus, truck, motorcycle). Streams frame by frame.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/exports/dataset_input.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/lane_relations.hpp"

namespace geotrack::exports {

struct SumoOptions {
  double fps = 29.97002997;  ///< frame rate (frames/s), > 0: time = Frame_Number / fps; default 30000/1001
  /// Subtracted from (Local_X, Local_Y) (m); default: the floor of the dataset's minimum easting
  /// and northing, so that every x, y >= 0.
  std::optional<Vec2> offset_m;
  int decimals = 2;  ///< decimals of x, y, pos (m), speed (m/s), angle (deg), 0..9; default 2 (SUMO's)
};
inline void validate(const SumoOptions& o) {
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", std::to_string(o.fps));
  if (o.decimals < 0 || o.decimals > 9)
    throw make_error({"", 0, "decimals"}, "must be in 0..9", std::to_string(o.decimals));
}

/// SUMO's vehicle class of a geo-trax class.
[[nodiscard]] inline const char* sumo_type(ClassId c) noexcept {
  switch (c) {
    case 1:
      return "bus";
    case 2:
      return "truck";
    case 3:
      return "motorcycle";
    default:
      return "passenger";
  }
}

/// Lane positions of the rows for the FCD's `lane` and `pos`, row-aligned: `lane[i]` indexes
/// `names` (-1 = none), `pos_m[i]` the distance along that lane (m).
struct FcdLanes {
  std::vector<std::string> names;
  std::vector<std::int32_t> lane;
  std::vector<double> pos_m;
};

/// The lane relations' lanes as FCD lanes: "<Road_Section>_<Lane_Number>", pos from the lane's
/// first observed point along its direction.
[[nodiscard]] inline FcdLanes fcd_lanes(const traffic::LaneRelations& rel, const traffic::DatasetTable& t) {
  FcdLanes f;
  for (const auto& L : rel.lanes) f.names.push_back(L.section + "_" + std::to_string(L.lane));
  f.lane.assign(t.size(), -1), f.pos_m.assign(t.size(), 0);
  std::vector<double> s0(rel.lanes.size(), std::numeric_limits<double>::infinity());
  const auto along = [&](std::size_t i, std::size_t k) {
    const Vec2& d = rel.lanes[k].direction;
    return t.local_x[i] * d.x() + t.local_y[i] * d.y();
  };
  for (std::size_t i = 0; i < t.size(); ++i)
    if (const auto k = rel.lane_key[i]; k >= 0)
      s0[static_cast<std::size_t>(k)] =
          std::min(s0[static_cast<std::size_t>(k)], along(i, static_cast<std::size_t>(k)));
  for (std::size_t i = 0; i < t.size(); ++i)
    if (const auto k = rel.lane_key[i]; k >= 0)
      f.lane[i] = k, f.pos_m[i] = along(i, static_cast<std::size_t>(k)) - s0[static_cast<std::size_t>(k)];
  return f;
}

/// Writes the FCD file. `lanes` (optional, row-aligned with the table: fcd_lanes of its lane
/// relations, or of a SUMO network, exports/sumo_net.hpp) adds `pos` and `lane`; a row without
/// a heading takes its lane's direction when the lanes are lane relations (`rel`).
/// @throws Error for a missing Vehicle_ID, Frame_Number, Local_X, Local_Y or Vehicle_Class column,
/// a motion or lanes of another size, invalid options or an I/O failure (nothing is left at `out` then).
[[nodiscard]] inline ExportReport write_sumo_fcd(const DatasetInput& in, const traffic::DatasetMotion& m,
                                                 const std::filesystem::path& out, const SumoOptions& o,
                                                 const Provenance& prov, const traffic::LaneRelations* rel = nullptr,
                                                 const FcdLanes* lanes = nullptr) {
  validate(o);
  in.require({Col::vehicle_id, Col::frame, Col::local_x, Col::local_y, Col::vehicle_class}, "SUMO FCD");
  const auto& t = in.table;
  if (m.size() != t.size())
    throw make_error({"", 0, "motion"}, "motion has another number of rows than the dataset", std::to_string(m.size()));
  if (rel && rel->size() != t.size())
    throw make_error({"", 0, "relations"}, "relations have another number of rows", std::to_string(rel->size()));
  ExportReport rep;
  rep.rows = t.size();
  if (t.empty()) rep.status = Status::empty_input;
  Vec2 off(0, 0);
  if (o.offset_m) {
    off = *o.offset_m;
  } else {
    double ex = std::numeric_limits<double>::infinity(), ny = ex;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (std::isfinite(t.local_x[i]) && std::isfinite(t.local_y[i]))
        ex = std::min(ex, t.local_x[i]), ny = std::min(ny, t.local_y[i]);
    if (std::isfinite(ex)) off = {std::floor(ex), std::floor(ny)};
  }
  std::optional<FcdLanes> from_rel;
  if (rel && !lanes) from_rel = fcd_lanes(*rel, t), lanes = &*from_rel;
  if (lanes && (lanes->lane.size() != t.size() || lanes->pos_m.size() != t.size()))
    throw make_error({"", 0, "lanes"}, "lane positions have another number of rows",
                     std::to_string(lanes->lane.size()));
  std::vector<std::size_t> order(t.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return t.frame[a] < t.frame[b]; });

  io::AtomicWriter w(out);
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- geotrack " + prov.geotrack_version +
                  " FCD export of " + markup_escape(prov.source_csv) + " -->\n<!-- x = Local_X - ";
  append_fixed(s, off.x(), 3);
  s += ", y = Local_Y - ";
  append_fixed(s, off.y(), 3);
  s += " (m, " + markup_escape(prov.crs) + "); a SUMO net with netOffset=\"";
  append_fixed(s, -off.x(), 3);
  s += ",";
  append_fixed(s, -off.y(), 3);
  s += "\" shares these coordinates; time = Frame_Number / ";
  append_fixed(s, o.fps, 8);
  s += " s; angle: 0 = north, clockwise -->\n<!-- provenance: ";
  std::string pj = provenance_json(prov);
  for (std::size_t p = pj.find("--"); p != std::string::npos; p = pj.find("--", p)) pj.replace(p, 2, "- -");
  s += pj +
       " -->\n<fcd-export xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://sumo.dlr.de/xsd/fcd_file.xsd\">\n";
  const int dec = o.decimals;
  for (std::size_t a = 0; a < order.size();) {
    std::size_t b = a;
    while (b < order.size() && t.frame[order[b]] == t.frame[order[a]]) ++b;
    s += "    <timestep time=\"";
    append_fixed(s, static_cast<double>(t.frame[order[a]]) / o.fps, 3);
    s += "\">\n";
    for (std::size_t q = a; q < b; ++q) {
      const std::size_t i = order[q];
      if (!std::isfinite(t.local_x[i]) || !std::isfinite(t.local_y[i])) {
        ++rep.skipped_rows;
        continue;
      }
      const std::int32_t lk = rel ? rel->lane_key[i] : -1;
      double angle = traffic::sumo_angle_deg(m.heading_deg[i]);
      if (std::isnan(angle) && lk >= 0) {
        const Vec2& d = rel->lanes[static_cast<std::size_t>(lk)].direction;
        angle = traffic::sumo_angle_deg(traffic::heading_deg(d.x(), d.y()));
      }
      double speed = std::isfinite(t.speed_kmh[i]) ? t.speed_kmh[i] / 3.6 : std::hypot(m.vx_mps[i], m.vy_mps[i]);
      if (!std::isfinite(speed)) speed = 0;
      s += "        <vehicle id=\"";
      append_int(s, t.vehicle_id[i]);
      s += "\" x=\"";
      append_fixed(s, t.local_x[i] - off.x(), dec);
      s += "\" y=\"";
      append_fixed(s, t.local_y[i] - off.y(), dec);
      s += "\" angle=\"";
      append_fixed(s, std::isnan(angle) ? 0.0 : angle, dec);
      s += "\" type=\"";
      s += sumo_type(t.vehicle_class[i]);
      s += "\" speed=\"";
      append_fixed(s, speed, dec);
      if (const std::int32_t fl = lanes ? lanes->lane[i] : -1; fl >= 0) {
        s += "\" pos=\"";
        append_fixed(s, lanes->pos_m[i], dec);
        s += "\" lane=\"" + markup_escape(lanes->names[static_cast<std::size_t>(fl)]);
      }
      s += "\"/>\n";
      ++rep.written;
    }
    s += "    </timestep>\n";
    if (s.size() > (1u << 20)) w.stream().write(s.data(), static_cast<std::streamsize>(s.size())), s.clear();
    a = b;
  }
  s += "</fcd-export>\n";
  w.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
  w.commit();
  rep.files.push_back(out);
  std::vector<TrackId> ids(t.vehicle_id.begin(), t.vehicle_id.end());
  std::sort(ids.begin(), ids.end());
  rep.vehicles = static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
  return rep;
}

}  // namespace geotrack::exports
