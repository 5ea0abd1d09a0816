// SPDX-License-Identifier: MIT
/// @file GIS exports through GDAL (docs/exports.md, "GeoPackage, GeoJSON, FlatGeobuf"): a `points`
/// layer (every row, the CSV's columns as typed fields, a DateTime field when timestamps exist,
/// plus time_s, heading_deg and class_name) and a `trajectories` layer (one LineString per vehicle
/// with its attributes), in WGS84 (EPSG:4326, lon/lat order) or, on request, the local CRS;
/// provenance in the file's metadata. GeoPackage holds both layers in one file; GeoJSON (RFC 7946)
/// and FlatGeobuf hold one layer per file. Features are written one by one (no copy of the
/// dataset), into a temporary file renamed into place. Needs the `geotrack::gis` target (GDAL).
#pragma once

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <unistd.h>
#include <vector>

#include "geotrack/exports/dataset_input.hpp"
#include "geotrack/traffic/heading.hpp"

namespace geotrack::exports {

/// Options of the GIS exports.
struct GisOptions {
  enum class Format : std::uint8_t { gpkg, geojson, flatgeobuf } format = Format::gpkg;
  bool points = true;        ///< write the points layer; default on
  bool trajectories = true;  ///< write the trajectories layer; default on
  /// Geometry in the local CRS (Local_X / Local_Y, `local_srs`) instead of WGS84; default off.
  /// GeoJSON is WGS84 only (RFC 7946 section 4).
  bool local_crs = false;
  std::string local_srs;     ///< the local CRS: "EPSG:NNNN" or a PROJ string (+proj=tmerc ...)
  double fps = 29.97002997;  ///< frame rate (frames/s) for time_s; default 30000/1001
  double utc_offset_h = 0;   ///< the timestamps are UTC + this (hours), the DateTime's zone; default 0
};

/// The GDAL driver name and file extension of a format.
[[nodiscard]] inline std::pair<const char*, const char*> gdal_driver(GisOptions::Format f) noexcept {
  switch (f) {
    case GisOptions::Format::geojson:
      return {"GeoJSON", ".geojson"};
    case GisOptions::Format::flatgeobuf:
      return {"FlatGeobuf", ".fgb"};
    default:
      return {"GPKG", ".gpkg"};
  }
}

/// The files a GIS export writes for `out`: GeoPackage `out` itself; single-layer formats `out`
/// when one layer is asked for, else `<stem>_points<ext>` and `<stem>_trajectories<ext>` beside it.
[[nodiscard]] inline std::vector<std::pair<std::string, std::filesystem::path>> gis_outputs(
    const std::filesystem::path& out, const GisOptions& o) {
  std::vector<std::pair<std::string, std::filesystem::path>> v;
  if (o.format == GisOptions::Format::gpkg || !(o.points && o.trajectories)) {
    if (o.points) v.emplace_back("points", out);
    if (o.trajectories) v.emplace_back("trajectories", out);
    return v;
  }
  const auto ext = out.has_extension() ? out.extension().string() : std::string(gdal_driver(o.format).second);
  for (const char* layer : {"points", "trajectories"})
    v.emplace_back(layer, out.parent_path() / (out.stem().string() + "_" + layer + ext));
  return v;
}

namespace detail {

struct GdalCloser {
  void operator()(GDALDataset* d) const noexcept { GDALClose(d); }
};
using GdalDatasetPtr = std::unique_ptr<GDALDataset, GdalCloser>;

[[nodiscard]] inline Error gdal_error(const std::filesystem::path& file, const std::string& what) {
  const char* msg = CPLGetLastErrorMsg();
  return make_error({file.string()}, "GDAL: " + what + (msg && *msg ? std::string(": ") + msg : std::string()));
}

/// A temporary sibling of `path` with the same extension (GDAL picks behaviour by extension).
[[nodiscard]] inline std::filesystem::path temp_sibling(const std::filesystem::path& path) {
  return path.parent_path() /
         ("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + path.extension().string());
}

inline void set_real(OGRFeature& f, int idx, double v) {
  if (std::isfinite(v))
    f.SetField(idx, v);
  else
    f.SetFieldNull(idx);
}

/// Writes one layer into `ds`. Returns the number of features.
inline std::size_t write_layer(GDALDataset& ds, const std::string& layer, const DatasetInput& in,
                               const traffic::DatasetMotion& m, const GisOptions& o, const Provenance& prov,
                               OGRSpatialReference& srs, const std::filesystem::path& file, ExportReport& rep) {
  const auto& t = in.table;
  const bool local = o.local_crs;
  CPLStringList lco;
  const std::string desc = "geotrack " + prov.geotrack_version + " " + layer + " of " + prov.source_csv;
  if (o.format == GisOptions::Format::geojson) {
    lco.SetNameValue("RFC7946", "YES");
    lco.SetNameValue("COORDINATE_PRECISION", "9");
    lco.SetNameValue("DESCRIPTION", desc.c_str());
    lco.SetNameValue("NATIVE_DATA", ("{\"geotrack\": " + provenance_json(prov) + "}").c_str());
    lco.SetNameValue("NATIVE_MEDIA_TYPE", "application/vnd.geo+json");
  } else if (o.format == GisOptions::Format::gpkg) {
    lco.SetNameValue("DESCRIPTION", desc.c_str());
  }
  const bool pts = layer == "points";
  OGRLayer* L = ds.CreateLayer(layer.c_str(), &srs, pts ? wkbPoint : wkbLineString, lco.List());
  if (!L) throw gdal_error(file, "cannot create layer " + layer);
  auto field = [&](const char* name, OGRFieldType type) {
    OGRFieldDefn d(name, type);
    if (L->CreateField(&d) != OGRERR_NONE) throw gdal_error(file, std::string("cannot create field ") + name);
    return L->GetLayerDefn()->GetFieldIndex(name);
  };
  const int tz = 100 + static_cast<int>(std::lround(o.utc_offset_h * 4));
  auto set_time = [&](OGRFeature& f, int idx, std::string_view stamp) {
    const auto c = parse_civil_time(stamp);
    if (!c) return f.SetFieldNull(idx);
    f.SetField(idx, c->year, c->month, c->day, c->hour, c->minute, static_cast<float>(c->second), tz);
  };
  if (ds.StartTransaction() != OGRERR_NONE) CPLErrorReset();  // drivers without transactions write directly
  std::size_t n = 0;
  auto flush = [&] {
    if (++n % 100000 == 0) {
      ds.CommitTransaction();
      ds.StartTransaction();
    }
  };
  if (pts) {
    struct F {
      Col c;
      int idx;
    };
    std::vector<F> reals;
    const int f_id = field("Vehicle_ID", OFTInteger64);
    const int f_ts = in.has(Col::timestamp) ? field("Timestamp", OFTDateTime) : -1;
    const int f_fr = field("Frame_Number", OFTInteger64);
    const int f_t = field("time_s", OFTReal);
    for (const Col c : {Col::ortho_x, Col::ortho_y, Col::local_x, Col::local_y, Col::latitude, Col::longitude,
                        Col::length, Col::width})
      if (in.has(c)) reals.push_back({c, field(column_name(c), OFTReal)});
    const int f_cls = in.has(Col::vehicle_class) ? field("Vehicle_Class", OFTInteger) : -1;
    const int f_cn = in.has(Col::vehicle_class) ? field("class_name", OFTString) : -1;
    for (const Col c : {Col::speed, Col::accel})
      if (in.has(c)) reals.push_back({c, field(column_name(c), OFTReal)});
    const int f_sec = t.has_road ? field("Road_Section", OFTString) : -1;
    const int f_lane = t.has_road ? field("Lane_Number", OFTInteger64) : -1;
    const int f_vis = in.has(Col::visibility) ? field("Visibility", OFTInteger) : -1;
    const int f_int = in.has(Col::interpolated) ? field("Is_Interpolated", OFTInteger) : -1;
    const int f_hd = field("heading_deg", OFTReal);
    auto value = [&](Col c, std::size_t i) {
      switch (c) {
        case Col::ortho_x:
          return t.ortho_x[i];
        case Col::ortho_y:
          return t.ortho_y[i];
        case Col::local_x:
          return t.local_x[i];
        case Col::local_y:
          return t.local_y[i];
        case Col::latitude:
          return t.latitude[i];
        case Col::longitude:
          return t.longitude[i];
        case Col::length:
          return t.length_m[i];
        case Col::width:
          return t.width_m[i];
        case Col::speed:
          return t.speed_kmh[i];
        default:
          return t.accel_mps2[i];
      }
    };
    OGRFeature f(L->GetLayerDefn());
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double x = local ? t.local_x[i] : t.longitude[i], y = local ? t.local_y[i] : t.latitude[i];
      if (!std::isfinite(x) || !std::isfinite(y)) {
        ++rep.skipped_rows;
        continue;
      }
      f.SetFID(OGRNullFID);
      f.SetField(f_id, static_cast<GIntBig>(t.vehicle_id[i]));
      if (f_ts >= 0) set_time(f, f_ts, t.timestamp[i]);
      f.SetField(f_fr, static_cast<GIntBig>(t.frame[i]));
      f.SetField(f_t, static_cast<double>(t.frame[i]) / o.fps);
      for (const auto& r : reals) set_real(f, r.idx, value(r.c, i));
      if (f_cls >= 0)
        f.SetField(f_cls, static_cast<int>(t.vehicle_class[i])), f.SetField(f_cn, class_name(t.vehicle_class[i]));
      if (f_sec >= 0) {
        if (t.road_section[i].empty())
          f.SetFieldNull(f_sec);
        else
          f.SetField(f_sec, t.road_section[i].c_str());
        if (t.lane[i] == traffic::kNoLane)
          f.SetFieldNull(f_lane);
        else
          f.SetField(f_lane, static_cast<GIntBig>(t.lane[i]));
      }
      if (f_vis >= 0) f.SetField(f_vis, static_cast<int>(t.visibility[i]));
      if (f_int >= 0) f.SetField(f_int, static_cast<int>(t.interpolated[i]));
      set_real(f, f_hd, m.heading_deg[i]);
      f.SetGeometryDirectly(new OGRPoint(x, y));
      if (L->CreateFeature(&f) != OGRERR_NONE)
        throw gdal_error(file, "cannot write feature of row " + std::to_string(i + 1));
      flush();
    }
  } else {
    const bool stamps = in.has(Col::timestamp);
    const int f_id = field("Vehicle_ID", OFTInteger64), f_cls = field("Vehicle_Class", OFTInteger),
              f_cn = field("class_name", OFTString);
    const int f_len = field("Vehicle_Length", OFTReal), f_wid = field("Vehicle_Width", OFTReal);
    const int f_ff = field("First_Frame", OFTInteger64), f_lf = field("Last_Frame", OFTInteger64);
    const int f_t0 = stamps ? field("First_Time", OFTDateTime) : -1,
              f_t1 = stamps ? field("Last_Time", OFTDateTime) : -1;
    const int f_dur = field("Duration_s", OFTReal), f_mean = field("Mean_Speed", OFTReal),
              f_max = field("Max_Speed", OFTReal);
    const int f_np = field("Num_Points", OFTInteger64);
    const auto order = traffic::detail::rows_by_vehicle(t.vehicle_id, t.frame);
    OGRFeature f(L->GetLayerDefn());
    for (const auto& v : summarize_vehicles(t, order)) {
      auto* line = new OGRLineString();
      std::size_t first = order.size(), last = order.size();
      for (std::size_t k = v.begin; k < v.end; ++k) {
        const std::size_t i = order[k];
        const double x = local ? t.local_x[i] : t.longitude[i], y = local ? t.local_y[i] : t.latitude[i];
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        line->addPoint(x, y);
        if (first == order.size()) first = i;
        last = i;
      }
      if (line->getNumPoints() < 2) {
        delete line;
        ++rep.skipped_vehicles;
        continue;
      }
      f.SetFID(OGRNullFID);
      f.SetField(f_id, static_cast<GIntBig>(v.id));
      f.SetField(f_cls, static_cast<int>(v.vehicle_class)), f.SetField(f_cn, class_name(v.vehicle_class));
      set_real(f, f_len, v.length_m), set_real(f, f_wid, v.width_m);
      f.SetField(f_ff, static_cast<GIntBig>(v.first_frame)), f.SetField(f_lf, static_cast<GIntBig>(v.last_frame));
      if (stamps) set_time(f, f_t0, t.timestamp[first]), set_time(f, f_t1, t.timestamp[last]);
      f.SetField(f_dur, static_cast<double>(v.last_frame - v.first_frame) / o.fps);
      set_real(f, f_mean, v.mean_speed_kmh), set_real(f, f_max, v.max_speed_kmh);
      f.SetField(f_np, static_cast<GIntBig>(line->getNumPoints()));
      f.SetGeometryDirectly(line);
      if (L->CreateFeature(&f) != OGRERR_NONE)
        throw gdal_error(file, "cannot write the trajectory of vehicle " + std::to_string(v.id));
      ++rep.vehicles;
      flush();
    }
  }
  if (ds.CommitTransaction() != OGRERR_NONE) CPLErrorReset();
  if (o.format == GisOptions::Format::gpkg)
    for (const auto& [k, val] : provenance_items(prov)) L->SetMetadataItem(("geotrack_" + k).c_str(), val.c_str());
  return n;
}

}  // namespace detail

/// Writes the GIS layers (gis_outputs names the files) and, for FlatGeobuf, whose GDAL driver
/// stores no dataset metadata, the provenance as `<file>.provenance.json` beside each file.
/// @param m the motion of the same table (traffic::dataset_motion), for heading_deg
/// @throws Error for a missing Vehicle_ID, Frame_Number, Latitude / Longitude (WGS84) or Local_X /
/// Local_Y (local CRS) column, a local CRS without a definition or for GeoJSON, an unknown CRS,
/// or a GDAL failure (the target files keep their old content then).
[[nodiscard]] inline ExportReport write_gis(const DatasetInput& in, const traffic::DatasetMotion& m,
                                            const std::filesystem::path& out, const GisOptions& o,
                                            const Provenance& prov) {
  const char* fmt = gdal_driver(o.format).first;
  in.require({Col::vehicle_id, Col::frame}, fmt);
  if (o.local_crs)
    in.require({Col::local_x, Col::local_y}, std::string(fmt) + " (local CRS)");
  else
    in.require({Col::latitude, Col::longitude}, fmt);
  if (o.local_crs && o.format == GisOptions::Format::geojson)
    throw make_error({out.string(), 0, "crs"},
                     "GeoJSON (RFC 7946) is WGS84 only: use GeoPackage or FlatGeobuf for the local CRS", o.local_srs);
  if (o.local_crs && o.local_srs.empty())
    throw make_error({out.string(), 0, "crs"}, "the local CRS needs a definition (EPSG:NNNN or a PROJ string)");
  if (!(o.points || o.trajectories))
    throw make_error({out.string(), 0, "layers"}, "no layer asked for (points, trajectories)");
  if (m.size() != in.table.size())
    throw make_error({"", 0, "motion"}, "motion has another number of rows than the dataset", std::to_string(m.size()));
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName(fmt);
  if (!drv) throw make_error({out.string()}, std::string("this GDAL has no ") + fmt + " driver");
  OGRSpatialReference srs;
  const OGRErr e = o.local_crs ? (o.local_srs.rfind("EPSG:", 0) == 0 || o.local_srs.rfind("epsg:", 0) == 0
                                      ? srs.importFromEPSG(std::stoi(o.local_srs.substr(5)))
                                      : srs.importFromProj4(o.local_srs.c_str()))
                               : srs.importFromEPSG(4326);
  if (e != OGRERR_NONE)
    throw make_error({out.string(), 0, "crs"}, "GDAL/PROJ does not know this CRS",
                     o.local_crs ? o.local_srs : "EPSG:4326");
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // x = lon / easting
  ExportReport rep;
  rep.rows = in.table.size();
  if (in.table.empty()) rep.status = Status::empty_input;
  const auto outputs = gis_outputs(out, o);
  // group layers by file
  std::vector<std::pair<std::filesystem::path, std::vector<std::string>>> files;
  for (const auto& [layer, path] : outputs) {
    if (files.empty() || files.back().first != path) files.push_back({path, {}});
    files.back().second.push_back(layer);
  }
  for (const auto& [path, layers] : files) {
    const auto tmp = detail::temp_sibling(path);
    std::error_code ec;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    std::filesystem::remove(tmp, ec);
    try {
      CPLErrorReset();
      detail::GdalDatasetPtr ds(drv->Create(tmp.string().c_str(), 0, 0, 0, GDT_Unknown, nullptr));
      if (!ds) throw detail::gdal_error(tmp, "cannot create the file");
      for (const auto& layer : layers) rep.written += detail::write_layer(*ds, layer, in, m, o, prov, srs, tmp, rep);
      if (o.format == GisOptions::Format::gpkg)
        for (const auto& [k, val] : provenance_items(prov)) ds->SetMetadataItem(("geotrack_" + k).c_str(), val.c_str());
      ds.reset();  // GDALClose flushes and finalises the file
      if (CPLGetLastErrorType() >= CE_Failure) throw detail::gdal_error(tmp, "error while closing");
      std::filesystem::rename(tmp, path, ec);
      if (ec) throw make_error({path.string()}, "cannot rename temporary file into place: " + ec.message());
    } catch (...) {
      std::filesystem::remove(tmp, ec);
      throw;
    }
    rep.files.push_back(path);
    if (o.format == GisOptions::Format::flatgeobuf) {
      auto side = path;
      side += ".provenance.json";
      io::write_file_atomic(side, provenance_json(prov) + "\n");
      rep.files.push_back(side);
    }
  }
  if (o.points && o.trajectories && rep.vehicles == 0 && !in.table.empty()) rep.status = Status::degenerate;
  return rep;
}

}  // namespace geotrack::exports
