// SPDX-License-Identifier: MIT
/// @file The local CRS of an export as text: its PROJ string (what GDAL, QGIS and PROJ take) and
/// the provenance record of a CRS (geo/crs.hpp's transverse Mercator definitions).
#pragma once

#include <cstdio>
#include <string>

#include "geotrack/exports/dataset_input.hpp"
#include "geotrack/geo/crs.hpp"

namespace geotrack::exports {

/// `+proj=tmerc +lat_0 +lon_0 +k +x_0 +y_0 +a +rf +units=m +no_defs` of a CRS (`+rf` omitted for a sphere).
[[nodiscard]] inline std::string proj_string(const geo::TransverseMercatorCrs& crs) {
  const auto& o = crs.options();
  char b[320];
  if (o.f > 0)
    std::snprintf(
        b, sizeof b,
        "+proj=tmerc +lat_0=%.12g +lon_0=%.12g +k=%.12g +x_0=%.12g +y_0=%.12g +a=%.12g +rf=%.12g +units=m +no_defs",
        o.lat0_deg, o.lon0_deg, o.k0, o.false_easting_m, o.false_northing_m, o.a_m, 1 / o.f);
  else
    std::snprintf(b, sizeof b,
                  "+proj=tmerc +lat_0=%.12g +lon_0=%.12g +k=%.12g +x_0=%.12g +y_0=%.12g +R=%.12g +units=m +no_defs",
                  o.lat0_deg, o.lon0_deg, o.k0, o.false_easting_m, o.false_northing_m, o.a_m);
  return b;
}

/// What GDAL should be told: the EPSG code when the CRS has one, else its PROJ string.
[[nodiscard]] inline std::string gdal_srs(const geo::TransverseMercatorCrs& crs) {
  const auto& n = crs.options().name;
  return n.rfind("EPSG:", 0) == 0 ? n : proj_string(crs);
}

/// Fills the CRS fields of a provenance record.
inline void set_crs(Provenance& p, const geo::TransverseMercatorCrs& crs) {
  const auto& o = crs.options();
  p.crs = o.name;
  p.crs_definition = proj_string(crs);
  p.origin_lat_deg = o.lat0_deg, p.origin_lon_deg = o.lon0_deg;
  p.false_easting_m = o.false_easting_m, p.false_northing_m = o.false_northing_m;
}

}  // namespace geotrack::exports
