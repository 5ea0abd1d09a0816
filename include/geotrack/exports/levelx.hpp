// SPDX-License-Identifier: MIT
/// @file The LevelX / highD layout (docs/exports.md, "LevelX / highD"): `NN_tracks.csv` (one row per
/// frame and vehicle, rows by vehicle then frame), `NN_tracksMeta.csv` (one row per vehicle) and
/// `NN_recordingMeta.csv` (one row), with highD's column names and units (m, m/s, m/s^2, s, frames
/// numbered from 1) plus `heading` (as in inD/rounD) and the columns an intersection needs.
/// Coordinates are highD's: metres in an image-like frame, x = Local_X - x0 (east), y = y0 -
/// Local_Y (south, y down), (x0, y0) the upper-left corner of the data's extent, written to the
/// recording meta; x, y are the upper-left corner of the vehicle's axis-aligned bounding box,
/// width / height its extents along x / y. Missing relations are 0, like highD.
#pragma once

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <string>

#include "geotrack/core/text.hpp"
#include "geotrack/exports/dataset_input.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/lane_relations.hpp"

namespace geotrack::exports {

struct LevelxOptions {
  int recording_id = 1;         ///< NN of the file names and the `id` column, 0..99; default 1 ("01_tracks.csv")
  int location_id = 1;          ///< the recording meta's locationId; default 1
  double fps = 29.97002997;     ///< frame rate (frames/s), > 0; default the sample's 30000/1001
  int frame_offset = 1;         ///< added to Frame_Number: highD numbers frames from 1; default 1 (0 for inD-style)
  double speed_limit_mps = -1;  ///< the recording meta's speedLimit (m/s); default -1 (unknown, highD's "none")
  double utc_offset_h = 0;      ///< unused by the CSV values; recorded with startTime; default 0
  int decimals = 2;             ///< decimals of metres, m/s, m/s^2, s and degrees, 0..9; default 2 (highD's)
};
inline void validate(const LevelxOptions& o) {
  if (o.recording_id < 0 || o.recording_id > 99)
    throw make_error({"", 0, "recording_id"}, "must be in 0..99", std::to_string(o.recording_id));
  if (!(o.fps > 0) || !std::isfinite(o.fps)) throw make_error({"", 0, "fps"}, "must be > 0", std::to_string(o.fps));
  if (o.decimals < 0 || o.decimals > 9)
    throw make_error({"", 0, "decimals"}, "must be in 0..9", std::to_string(o.decimals));
}

inline constexpr const char* kLevelxTracksHeader =
    "frame,id,x,y,width,height,xVelocity,yVelocity,xAcceleration,yAcceleration,frontSightDistance,backSightDistance,"
    "dhw,thw,ttc,"
    "precedingXVelocity,precedingId,followingId,leftPrecedingId,leftAlongsideId,leftFollowingId,rightPrecedingId,"
    "rightAlongsideId,"
    "rightFollowingId,laneId,heading,roadSection,laneNumber";
inline constexpr const char* kLevelxTracksMetaHeader =
    "id,width,height,initialFrame,finalFrame,numFrames,class,drivingDirection,traveledDistance,minXVelocity,"
    "maxXVelocity,"
    "meanXVelocity,minDHW,minTHW,minTTC,numLaneChanges,minSpeed,maxSpeed,meanSpeed";
inline constexpr const char* kLevelxRecordingMetaHeader =
    "id,frameRate,locationId,speedLimit,month,weekDay,startTime,duration,totalDrivenDistance,totalDrivenTime,"
    "numVehicles,numCars,"
    "numTrucks,upperLaneMarkings,lowerLaneMarkings,numBuses,numMotorcycles,localCrs,xLocalOrigin,yLocalOrigin,"
    "latLocation,lonLocation,"
    "sourceVideo,geotrackVersion";

/// highD's class names (Car, Truck) extended by Bus and Motorcycle.
[[nodiscard]] inline const char* levelx_class(ClassId c) noexcept {
  switch (c) {
    case 0:
      return "Car";
    case 1:
      return "Bus";
    case 2:
      return "Truck";
    case 3:
      return "Motorcycle";
    default:
      return "Unknown";
  }
}

/// Writes `<dir>/NN_tracks.csv`, `NN_tracksMeta.csv`, `NN_recordingMeta.csv`.
/// @param rel the lane relations of the same table (traffic::lane_relations)
/// @throws Error for a missing Vehicle_ID, Frame_Number, Local_X, Local_Y, Vehicle_Length,
/// Vehicle_Width, Vehicle_Class, Road_Section or Lane_Number column, sizes that differ, invalid
/// options or an I/O failure (files already in `dir` keep their old content then).
[[nodiscard]] inline ExportReport write_levelx(const DatasetInput& in, const traffic::DatasetMotion& m,
                                               const traffic::LaneRelations& rel, const std::filesystem::path& dir,
                                               const LevelxOptions& o, const Provenance& prov) {
  validate(o);
  in.require({Col::vehicle_id, Col::frame, Col::local_x, Col::local_y, Col::length, Col::width, Col::vehicle_class,
              Col::road_section, Col::lane},
             "LevelX/highD");
  const auto& t = in.table;
  if (m.size() != t.size() || rel.size() != t.size())
    throw make_error({"", 0, "motion"}, "motion or relations have another number of rows than the dataset",
                     std::to_string(m.size()));
  ExportReport rep;
  rep.rows = t.size();
  if (t.empty()) rep.status = Status::empty_input;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const int dec = o.decimals;
  // the upper-left corner of the extent (x0 = min easting, y0 = max northing), whole metres
  double x0 = std::numeric_limits<double>::infinity(), y0 = -x0, lat_sum = 0, lon_sum = 0;
  std::size_t n_ll = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (std::isfinite(t.local_x[i]) && std::isfinite(t.local_y[i]))
      x0 = std::min(x0, t.local_x[i]), y0 = std::max(y0, t.local_y[i]);
    if (std::isfinite(t.latitude[i]) && std::isfinite(t.longitude[i]))
      lat_sum += t.latitude[i], lon_sum += t.longitude[i], ++n_ll;
  }
  x0 = std::isfinite(x0) ? std::floor(x0) : 0, y0 = std::isfinite(y0) ? std::ceil(y0) : 0;
  // lane extents along their direction (front / back sight distances)
  std::vector<double> s_lo(rel.lanes.size(), std::numeric_limits<double>::infinity()),
      s_hi(rel.lanes.size(), -std::numeric_limits<double>::infinity());
  auto along = [&](std::size_t i, std::int32_t k) {
    const Vec2& d = rel.lanes[static_cast<std::size_t>(k)].direction;
    return t.local_x[i] * d.x() + t.local_y[i] * d.y();
  };
  for (std::size_t i = 0; i < t.size(); ++i)
    if (const auto k = rel.lane_key[i]; k >= 0) {
      const double s = along(i, k), h = std::isfinite(t.length_m[i]) ? t.length_m[i] / 2 : 0;
      s_lo[static_cast<std::size_t>(k)] = std::min(s_lo[static_cast<std::size_t>(k)], s - h);
      s_hi[static_cast<std::size_t>(k)] = std::max(s_hi[static_cast<std::size_t>(k)], s + h);
    }
  char nn[8];
  std::snprintf(nn, sizeof nn, "%02d", o.recording_id);
  const auto order = traffic::detail::rows_by_vehicle(t.vehicle_id, t.frame);
  const auto vehicles = summarize_vehicles(t, order);
  auto put = [&](std::string& s, double v) { append_fixed(s, v, dec); };
  auto put_or0 = [&](std::string& s, double v) { append_fixed(s, std::isfinite(v) ? v : 0.0, dec); };
  auto rid = [](std::string& s, TrackId v) { append_int(s, v); };

  // tracks
  {
    io::AtomicWriter w(dir / (std::string(nn) + "_tracks.csv"));
    std::string s = std::string(kLevelxTracksHeader) + "\n";
    for (const std::size_t i : order) {
      if (!std::isfinite(t.local_x[i]) || !std::isfinite(t.local_y[i])) {
        ++rep.skipped_rows;
        continue;
      }
      const double h = m.heading_deg[i] * (M_PI / 180.0);
      const double L = std::isfinite(t.length_m[i]) ? t.length_m[i] : 0,
                   W = std::isfinite(t.width_m[i]) ? t.width_m[i] : 0;
      const double bw = std::isfinite(h) ? L * std::abs(std::cos(h)) + W * std::abs(std::sin(h)) : L;
      const double bh = std::isfinite(h) ? L * std::abs(std::sin(h)) + W * std::abs(std::cos(h)) : W;
      const double cx = t.local_x[i] - x0, cy = y0 - t.local_y[i];
      append_int(s, t.frame[i] + o.frame_offset), s += ',';
      rid(s, t.vehicle_id[i]), s += ',';
      put(s, cx - bw / 2), s += ',', put(s, cy - bh / 2), s += ',', put(s, bw), s += ',', put(s, bh), s += ',';
      put(s, m.vx_mps[i]), s += ',', put(s, -m.vy_mps[i]), s += ',', put(s, m.ax_mps2[i]), s += ',',
          put(s, -m.ay_mps2[i]), s += ',';
      const std::int32_t k = rel.lane_key[i];
      if (k >= 0) {
        const double si = along(i, k);
        put(s, std::max(0.0, s_hi[static_cast<std::size_t>(k)] - (si + L / 2))), s += ',';
        put(s, std::max(0.0, (si - L / 2) - s_lo[static_cast<std::size_t>(k)])), s += ',';
      } else {
        s += "0,0,";
      }
      put_or0(s, rel.dhw_m[i]), s += ',', put_or0(s, rel.thw_s[i]), s += ',', put_or0(s, rel.ttc_s[i]), s += ',';
      double pre_vx = 0;
      if (rel.preceding[i] != 0 && std::isfinite(rel.preceding_speed_mps[i]) && k >= 0)
        pre_vx = rel.preceding_speed_mps[i] * rel.lanes[static_cast<std::size_t>(k)].direction.x();
      put(s, pre_vx), s += ',';
      for (const auto* v : {&rel.preceding, &rel.following, &rel.left_preceding, &rel.left_alongside,
                            &rel.left_following, &rel.right_preceding, &rel.right_alongside, &rel.right_following})
        rid(s, (*v)[i]), s += ',';
      append_int(s, k >= 0 ? k + 1 : 0), s += ',';
      put(s, traffic::positive_heading_deg(m.heading_deg[i])), s += ',';
      s += t.road_section[i], s += ',';
      if (t.lane[i] != traffic::kNoLane) append_int(s, t.lane[i]);
      s += '\n';
      ++rep.written;
      if (s.size() > (1u << 20)) w.stream().write(s.data(), static_cast<std::streamsize>(s.size())), s.clear();
    }
    w.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
    w.commit();
    rep.files.push_back(dir / (std::string(nn) + "_tracks.csv"));
  }
  // tracks meta
  double total_dist = 0, total_time = 0;
  std::size_t per_class[5] = {0, 0, 0, 0, 0};
  {
    io::AtomicWriter w(dir / (std::string(nn) + "_tracksMeta.csv"));
    std::string s = std::string(kLevelxTracksMetaHeader) + "\n";
    for (const auto& v : vehicles) {
      double dist = 0, vx_sum = 0, vx_lo = std::numeric_limits<double>::infinity(), vx_hi = -vx_lo;
      double min_dhw = vx_lo, min_thw = vx_lo, min_ttc = vx_lo;
      std::size_t nvx = 0, changes = 0;
      std::int32_t last_lane = -1;
      for (std::size_t q = v.begin; q < v.end; ++q) {
        const std::size_t i = order[q];
        if (q > v.begin) {
          const std::size_t p = order[q - 1];
          const double d = std::hypot(t.local_x[i] - t.local_x[p], t.local_y[i] - t.local_y[p]);
          if (std::isfinite(d)) dist += d;
        }
        if (std::isfinite(m.vx_mps[i]))
          vx_sum += m.vx_mps[i], ++nvx, vx_lo = std::min(vx_lo, m.vx_mps[i]), vx_hi = std::max(vx_hi, m.vx_mps[i]);
        if (rel.dhw_m[i] > 0) min_dhw = std::min(min_dhw, rel.dhw_m[i]);
        if (rel.thw_s[i] > 0) min_thw = std::min(min_thw, rel.thw_s[i]);
        if (rel.ttc_s[i] > 0) min_ttc = std::min(min_ttc, rel.ttc_s[i]);
        if (rel.lane_key[i] >= 0) {
          if (last_lane >= 0 && rel.lane_key[i] != last_lane) ++changes;
          last_lane = rel.lane_key[i];
        }
      }
      total_dist += dist;
      total_time += static_cast<double>(v.rows) / o.fps;
      ++per_class[std::min<std::size_t>(4, static_cast<std::size_t>(std::max<ClassId>(0, v.vehicle_class)))];
      const double mean_vx = nvx ? vx_sum / static_cast<double>(nvx) : nan;
      rid(s, v.id), s += ',', put(s, v.length_m), s += ',', put(s, v.width_m), s += ',';
      append_int(s, v.first_frame + o.frame_offset), s += ',', append_int(s, v.last_frame + o.frame_offset), s += ',';
      append_int(s, static_cast<std::int64_t>(v.rows)), s += ',';
      s += levelx_class(v.vehicle_class), s += ',';
      s += std::isfinite(mean_vx) && mean_vx < 0 ? "1," : "2,";
      put(s, dist), s += ',';
      put(s, nvx ? vx_lo : nan), s += ',', put(s, nvx ? vx_hi : nan), s += ',', put(s, mean_vx), s += ',';
      put(s, std::isfinite(min_dhw) ? min_dhw : -1), s += ',', put(s, std::isfinite(min_thw) ? min_thw : -1), s += ',';
      put(s, std::isfinite(min_ttc) ? min_ttc : -1), s += ',';
      append_int(s, static_cast<std::int64_t>(changes)), s += ',';
      put(s, v.min_speed_kmh / 3.6), s += ',', put(s, v.max_speed_kmh / 3.6), s += ',', put(s, v.mean_speed_kmh / 3.6),
          s += '\n';
      ++rep.vehicles;
    }
    w.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
    w.commit();
    rep.files.push_back(dir / (std::string(nn) + "_tracksMeta.csv"));
  }
  // recording meta
  {
    std::string month, weekday, start;
    FrameIndex f_lo = 0, f_hi = -1;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (i == 0 || t.frame[i] < f_lo) f_lo = t.frame[i];
      if (i == 0 || t.frame[i] > f_hi) f_hi = t.frame[i];
    }
    if (in.has(Col::timestamp))
      for (std::size_t i = 0; i < t.size(); ++i)
        if (const auto c = parse_civil_time(t.timestamp[i])) {
          static constexpr const char* kDays[] = {"Thursday", "Friday",  "Saturday", "Sunday",
                                                  "Monday",   "Tuesday", "Wednesday"};
          const std::int64_t days =
              days_from_civil(c->year, static_cast<unsigned>(c->month), static_cast<unsigned>(c->day));
          month = std::to_string(c->month);
          weekday = kDays[((days % 7) + 7) % 7];
          char b[8];
          std::snprintf(b, sizeof b, "%02d:%02d", c->hour, c->minute);
          start = b;
          break;
        }
    std::string s = std::string(kLevelxRecordingMetaHeader) + "\n";
    append_int(s, o.recording_id), s += ',', put(s, o.fps), s += ',', append_int(s, o.location_id), s += ',';
    put(s, o.speed_limit_mps), s += ',';
    s += month + ',' + weekday + ',' + start + ',';
    put(s, t.empty() ? 0.0 : static_cast<double>(f_hi - f_lo + 1) / o.fps), s += ',', put(s, total_dist), s += ',',
        put(s, total_time), s += ',';
    append_int(s, static_cast<std::int64_t>(vehicles.size())), s += ',',
        append_int(s, static_cast<std::int64_t>(per_class[0])), s += ',';
    append_int(s, static_cast<std::int64_t>(per_class[2])), s += ",,,";
    append_int(s, static_cast<std::int64_t>(per_class[1])), s += ',',
        append_int(s, static_cast<std::int64_t>(per_class[3])), s += ',';
    s += (prov.crs.find(',') == std::string::npos ? prov.crs : std::string("custom")) + ',';
    append_fixed(s, x0, 3), s += ',', append_fixed(s, y0, 3), s += ',';
    append_fixed(s, n_ll ? lat_sum / static_cast<double>(n_ll) : nan, 7), s += ',',
        append_fixed(s, n_ll ? lon_sum / static_cast<double>(n_ll) : nan, 7);
    auto field = [](std::string v) {  // a CSV field without separators
      for (char& ch : v)
        if (ch == ',' || ch == '\n' || ch == '\r') ch = ';';
      return v;
    };
    s += ',' + field(prov.source_video) + ',' + field(prov.geotrack_version) + '\n';
    io::write_file_atomic(dir / (std::string(nn) + "_recordingMeta.csv"), s);
    rep.files.push_back(dir / (std::string(nn) + "_recordingMeta.csv"));
  }
  return rep;
}

}  // namespace geotrack::exports
