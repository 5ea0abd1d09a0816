// SPDX-License-Identifier: MIT
/// @file The orthophoto -> WGS84 affine (paper §3.5.2, T^{ortho->world}) and how its six
/// parameters are derived from the three sources geo-trax reads:
/// a text file, a cut-out centre in a large orthophoto, and GeoTIFF tags.
#pragma once

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::geo {

/// lon = lng0 + dlng * x + skew_x * y, lat = lat0 + dlat * y + skew_y * x (x, y orthophoto px,
/// raw pixel coordinates, no half-pixel shift; degrees).
struct OrthoAffine {
  double lng0 = 0, lat0 = 0;      ///< geographic position of pixel (0, 0) (deg)
  double dlng = 0, dlat = 0;      ///< per-pixel steps along x and y (deg/px; dlat < 0 north-up)
  double skew_x = 0, skew_y = 0;  ///< rotation terms: d lon / d y and d lat / d x (deg/px)
  /// (lat, lon) in degrees of orthophoto pixel p.
  [[nodiscard]] Vec2 lat_lon(const Vec2& p) const noexcept {
    return {lat0 + dlat * p.y() + skew_y * p.x(), lng0 + dlng * p.x() + skew_x * p.y()};
  }
};

/// Centre-file source: the cut-out is centred at `center_px` of the large orthophoto whose affine
/// is `large`; the cut-out was `original_cutout_px` wide (15000) and the image used is
/// `cutout_width_px` wide: lng0 = lngs + (cx - c) dlng + (cy - c) skew_x, lat0 = lats + (cy - c) dlat
/// + (cx - c) skew_y with c = original / 2, then every per-pixel term * original / cutout_width.
/// @throws Error for non-positive widths.
[[nodiscard]] inline OrthoAffine affine_from_center(const OrthoAffine& large, const Vec2& center_px,
                                                    double original_cutout_px = 15000, double cutout_width_px = 15000) {
  if (!(original_cutout_px > 0))
    throw make_error({"", 0, "cutout_width_px"}, "must be > 0", value_text(original_cutout_px));
  if (!(cutout_width_px > 0)) throw make_error({"", 0, "orthophoto width"}, "must be > 0", value_text(cutout_width_px));
  const double c = original_cutout_px / 2;
  OrthoAffine a;
  a.lng0 = large.lng0 + (center_px.x() - c) * large.dlng + (center_px.y() - c) * large.skew_x;
  a.lat0 = large.lat0 + (center_px.y() - c) * large.dlat + (center_px.x() - c) * large.skew_y;
  const double s = original_cutout_px / cutout_width_px;
  a.dlng = large.dlng * s, a.dlat = large.dlat * s, a.skew_x = large.skew_x * s, a.skew_y = large.skew_y * s;
  return a;
}

/// The GeoTIFF georeferencing tags (values as stored).
struct GeoTiffTags {
  std::vector<double> model_pixel_scale;     ///< tag 33550 (ScaleX, ScaleY, ScaleZ)
  std::vector<double> model_tiepoint;        ///< tag 33922 (I, J, K, X, Y, Z) * n
  std::vector<double> model_transformation;  ///< tag 34264, 4x4 row-major
  bool raster_is_point = false;              ///< GTRasterTypeGeoKey == RasterPixelIsPoint
  std::uint32_t width = 0, height = 0;       ///< image size (px)
};

/// The affine from GeoTIFF tags. ModelTransformation (when present) gives
/// lng0 = M[3], dlng = M[0], skew_x = M[1], lat0 = M[7], skew_y = M[4], dlat = M[5]. The reference
/// reads the skews from indices 1 and 2 (2 is the z coefficient, 0 in 2-D files), so it loses the
/// latitude rotation; this reads 1 and 4. Otherwise tie point + pixel scale: dlng = S[0],
/// dlat = -S[1], lng0 = X - I dlng, lat0 = Y - J dlat (the reference takes X, Y directly, the same
/// for the usual tie point at raster (0, 0)), no skew.
/// @param pixel_is_area_shift true: for a PixelIsPoint raster, move the origin half a pixel to the
/// corner the way GDAL does; false (reference behaviour): raw values.
/// @throws Error when neither a transformation nor a tie point with a pixel scale is present.
[[nodiscard]] inline OrthoAffine affine_from_geotiff(const GeoTiffTags& t, bool pixel_is_area_shift = false) {
  OrthoAffine a;
  if (t.model_transformation.size() >= 16) {
    const auto& m = t.model_transformation;
    a = {m[3], m[7], m[0], m[5], m[1], m[4]};
  } else if (t.model_tiepoint.size() >= 6 && t.model_pixel_scale.size() >= 2) {
    const auto& tp = t.model_tiepoint;
    a.dlng = t.model_pixel_scale[0], a.dlat = -t.model_pixel_scale[1];
    a.lng0 = tp[3] - tp[0] * a.dlng, a.lat0 = tp[4] - tp[1] * a.dlat;
  } else {
    throw make_error({"", 0, "GeoTIFF"}, "no ModelTransformation and no ModelTiepoint + ModelPixelScale tags");
  }
  if (pixel_is_area_shift && t.raster_is_point) {
    a.lng0 -= 0.5 * (a.dlng + a.skew_x);
    a.lat0 -= 0.5 * (a.dlat + a.skew_y);
  }
  return a;
}

}  // namespace geotrack::geo
