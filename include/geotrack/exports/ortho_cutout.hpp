// SPDX-License-Identifier: MIT
/// @file Square orthophoto cut-outs per location from a large GeoTIFF (geo-trax 1.1's
/// georeferencing-asset tool), through GDAL: each location (WGS84 latitude, longitude) is
/// transformed into the raster's CRS and then to pixel coordinates through the inverse
/// geotransform; the cut-out is the pixel-aligned window of `size_m` around it (no resampling),
/// written as a GeoTIFF whose geotransform is the source's with its origin moved to the window's
/// first pixel, and whose CRS, band types, colour interpretation and nodata are the source's.
/// A rotated geotransform (non-zero terms 2 and 4) is kept as it is: the window is square in the
/// raster's own pixel axes, so its ground footprint is the same square rotated like the raster,
/// and its side is size_m along each pixel axis (pixel steps |(GT1, GT4)| and |(GT2, GT5)|).
/// Windows crossing the raster's edge are clipped (status `clipped`); outside: `degenerate`.
/// Needs the `geotrack::gis` target (GDAL).
#pragma once

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"

namespace geotrack::exports {

struct CutoutOptions {
  double size_m = 200;  ///< side of the square cut-out (m, in the raster CRS's units), > 0; default 200
  /// Validates. @throws Error naming the option.
  void validate() const {
    if (!(size_m > 0) || !std::isfinite(size_m)) throw make_error({"", 0, "--size"}, "must be > 0", value_text(size_m));
  }
};

/// One requested location (WGS84 degrees).
struct CutoutLocation {
  std::string label;
  double lat_deg = 0, lon_deg = 0;
};

/// One cut-out written (or why not).
struct Cutout {
  std::string label;
  Status status = Status::ok;  ///< ok; degenerate: the window lies outside the raster (nothing written)
  bool clipped = false;        ///< the window crossed the raster's edge and was cut to it
  double centre_px = 0,
         centre_py =
             0;  ///< the location in source pixel coordinates (GDAL convention: (0, 0) = corner of the first pixel)
  int x0 = 0, y0 = 0, width = 0, height = 0;  ///< the window in source pixels
  std::array<double, 6> geotransform{};       ///< of the cut-out (GDAL order)
  std::filesystem::path file;                 ///< `<out>/<label>.tif`
};

namespace detail {
struct GdalDatasetCloser {
  void operator()(GDALDataset* d) const noexcept { GDALClose(d); }
};
[[nodiscard]] inline Error cutout_error(const std::filesystem::path& file, const std::string& what) {
  const char* msg = CPLGetLastErrorMsg();
  return make_error({file.string()}, "GDAL: " + what + (msg && *msg ? std::string(": ") + msg : std::string()));
}
}  // namespace detail

/// The window of `side_px` pixels around (cx, cy): first pixel = round-half-even(c - side / 2).
[[nodiscard]] inline int window_start(double c, int side_px) noexcept {
  return static_cast<int>(round_half_even(c - side_px / 2.0));
}

/// Cuts every location out of `source` into `out_dir/<label>.tif` (each written to a temporary
/// file, then renamed). @throws Error naming the file when GDAL cannot open, read or write, when
/// the source has no CRS or a non-invertible geotransform.
[[nodiscard]] inline std::vector<Cutout> ortho_cutouts(const std::filesystem::path& source,
                                                       const std::vector<CutoutLocation>& locations,
                                                       const std::filesystem::path& out_dir,
                                                       const CutoutOptions& o = {}) {
  o.validate();
  GDALAllRegister();
  std::unique_ptr<GDALDataset, detail::GdalDatasetCloser> src(
      static_cast<GDALDataset*>(GDALOpen(source.string().c_str(), GA_ReadOnly)));
  if (!src) throw detail::cutout_error(source, "cannot open the raster");
  std::array<double, 6> gt{};
  if (src->GetGeoTransform(gt.data()) != CE_None) throw make_error({source.string()}, "the raster has no geotransform");
  std::array<double, 6> inv{};
  if (!GDALInvGeoTransform(gt.data(), inv.data()))
    throw make_error({source.string()}, "the geotransform is not invertible");
  const OGRSpatialReference* srs = src->GetSpatialRef();
  if (!srs) throw make_error({source.string()}, "the raster has no CRS: cannot place latitude/longitude on it");
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);  // x = longitude
  OGRSpatialReference target(*srs);
  target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_raster(OGRCreateCoordinateTransformation(&wgs84, &target));
  if (!to_raster) throw detail::cutout_error(source, "no transformation from WGS84 to the raster's CRS");
  const int W = src->GetRasterXSize(), H = src->GetRasterYSize(), bands = src->GetRasterCount();
  if (bands < 1) throw make_error({source.string()}, "the raster has no band");
  const double step_x = std::hypot(gt[1], gt[4]),
               step_y = std::hypot(gt[2], gt[5]);  // CRS units per pixel along each axis
  const int side_x = std::max(1, static_cast<int>(round_half_even(o.size_m / step_x)));
  const int side_y = std::max(1, static_cast<int>(round_half_even(o.size_m / step_y)));
  const GDALDataType type = src->GetRasterBand(1)->GetRasterDataType();
  const int type_bytes = GDALGetDataTypeSizeBytes(type);
  std::filesystem::create_directories(out_dir);
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!gtiff) throw make_error({source.string()}, "GDAL has no GTiff driver");
  std::vector<Cutout> out;
  for (const auto& loc : locations) {
    Cutout c;
    c.label = loc.label;
    double x = loc.lon_deg, y = loc.lat_deg;
    if (!to_raster->Transform(1, &x, &y))
      throw make_error({source.string(), 0, loc.label}, "cannot transform the location to the raster's CRS");
    c.centre_px = inv[0] + inv[1] * x + inv[2] * y;
    c.centre_py = inv[3] + inv[4] * x + inv[5] * y;
    int x0 = window_start(c.centre_px, side_x), y0 = window_start(c.centre_py, side_y);
    int x1 = x0 + side_x, y1 = y0 + side_y;
    c.clipped = x0 < 0 || y0 < 0 || x1 > W || y1 > H;
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, W), y1 = std::min(y1, H);
    if (x1 <= x0 || y1 <= y0) {
      c.status = Status::degenerate;
      out.push_back(c);
      continue;
    }
    c.x0 = x0, c.y0 = y0, c.width = x1 - x0, c.height = y1 - y0;
    c.geotransform = {gt[0] + x0 * gt[1] + y0 * gt[2], gt[1], gt[2], gt[3] + x0 * gt[4] + y0 * gt[5], gt[4], gt[5]};
    c.file = out_dir / (loc.label + ".tif");
    const auto tmp = out_dir / ("." + loc.label + ".tmp" + std::to_string(::getpid()) + ".tif");
    {
      std::vector<unsigned char> buf(static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height) *
                                     static_cast<std::size_t>(bands) * static_cast<std::size_t>(type_bytes));
      if (src->RasterIO(GF_Read, x0, y0, c.width, c.height, buf.data(), c.width, c.height, type, bands, nullptr, 0, 0,
                        0, nullptr) != CE_None)
        throw detail::cutout_error(source, "cannot read the window of " + loc.label);
      char** copts = nullptr;
      copts = CSLSetNameValue(copts, "COMPRESS", "DEFLATE");
      copts = CSLSetNameValue(copts, "TILED", "YES");
      std::unique_ptr<GDALDataset, detail::GdalDatasetCloser> dst(
          gtiff->Create(tmp.string().c_str(), c.width, c.height, bands, type, copts));
      CSLDestroy(copts);
      if (!dst) throw detail::cutout_error(tmp, "cannot create the cut-out");
      dst->SetGeoTransform(c.geotransform.data());
      dst->SetSpatialRef(srs);
      if (const char* area = src->GetMetadataItem(GDALMD_AREA_OR_POINT))
        dst->SetMetadataItem(GDALMD_AREA_OR_POINT, area);
      for (int b = 1; b <= bands; ++b) {
        GDALRasterBand* sb = src->GetRasterBand(b);
        GDALRasterBand* db = dst->GetRasterBand(b);
        db->SetColorInterpretation(sb->GetColorInterpretation());
        int has = 0;
        const double nd = sb->GetNoDataValue(&has);
        if (has) db->SetNoDataValue(nd);
      }
      if (dst->RasterIO(GF_Write, 0, 0, c.width, c.height, buf.data(), c.width, c.height, type, bands, nullptr, 0, 0, 0,
                        nullptr) != CE_None) {
        dst.reset();
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw detail::cutout_error(c.file, "cannot write the cut-out");
      }
    }  // closed: flushed
    std::error_code ec;
    std::filesystem::rename(tmp, c.file, ec);
    if (ec) throw make_error({c.file.string()}, "cannot rename the cut-out into place: " + ec.message());
    out.push_back(c);
  }
  return out;
}

}  // namespace geotrack::exports
