// SPDX-License-Identifier: MIT
/// @file The whole post-processing chain from a TrackTable to the DatasetTable, in the
/// reference's order (geo-trax's stages after tracking): optional extraction
/// stages (short tracks, class vote, pixel dimensions, gap interpolation), then georeferencing,
/// metric dimensions, visibility, kinematics, road section / lane, output filter, timestamps.
#pragma once

#include <algorithm>
#include <numeric>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/lanes.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/timestamps.hpp"
#include "geotrack/traffic/class_vote.hpp"
#include "geotrack/traffic/concepts.hpp"
#include "geotrack/traffic/dimensions.hpp"
#include "geotrack/traffic/interpolation.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/row_order.hpp"
#include "geotrack/traffic/short_tracks.hpp"
#include "geotrack/traffic/smoothing.hpp"
#include "geotrack/traffic/standstill.hpp"
#include "geotrack/traffic/visibility.hpp"

namespace geotrack::traffic {

/// Options of every stage; defaults are the reference's (geotrax_default.yaml).
struct PostprocessOptions {
  VisibilityOptions visibility{};  ///< frame size W x H (px) and visibility_margin (px, 4)
  KinematicsOptions kinematics{};  ///< fps and the minimum usable rows (3)
  /// Output filter min_traj_length: 15 non-interpolated rows.
  ShortTrackOptions output_filter{.min_rows = 15, .count_interpolated = false, .inclusive = false};
  /// Run the extraction stages (min_track_length, class vote, pixel dimensions) on the input;
  /// false (default) uses the class and len_px / wid_px columns as they are.
  bool run_extraction = false;
  ShortTrackOptions min_track{.min_rows = 3};  ///< extraction: min_track_length (rows)
  bool interpolate = false;                    ///< gap interpolation (extraction.interpolate)
  InterpolationOptions interpolation{};
  /// geotrack extension: standing vehicles read speed 0 and acceleration 0 (standstill.hpp)
  /// instead of the smoothed magnitude of their position noise; false (default, the reference).
  bool zero_standing = false;
  StandstillOptions standstill{};
};
inline void validate(const PostprocessOptions& o) {
  validate(o.visibility);
  validate(o.kinematics);
  validate(o.interpolation);
  validate(o.standstill);
}

/// Optional inputs: the flight log's timestamps and the road segmentation (nullptr = absent,
/// the column group is omitted).
struct PostprocessInputs {
  const FrameTimestamps* timestamps = nullptr;
  const RoadSegmentation* segmentation = nullptr;
};

/// Runs the chain. `tracks` is taken by value: the extraction stages modify it.
/// @tparam G georeferencer (reference px -> ortho, WGS84, local)
/// @tparam S speed smoother (default the paper's Gaussian)
/// @tparam E dimension estimator used when `run_extraction` is on
/// @throws Error for invalid options. O(n log n) in the rows; single-threaded.
template <Georeferencer G, smoothing::Smoother S = smoothing::Gaussian, DimensionEstimator E = AzimuthFilterEstimator>
[[nodiscard]] DatasetTable postprocess(TrackTable tracks, const G& geo, const PostprocessOptions& o,
                                       const PostprocessInputs& in = {}, const S& smoother = S{},
                                       const E& estimator = E{}) {
  validate(o);
  if (o.run_extraction) {
    drop_short_tracks(tracks, o.min_track);
    apply_class_vote(tracks);
    estimate_dimensions(tracks, estimator);
  }
  if (o.interpolate) (void)interpolate_gaps(tracks, o.interpolation);
  // Output filter first: it only removes whole tracks, so the other stages are unaffected.
  {
    const auto keep =
        long_track_rows(tracks.id,
                        tracks.has_interpolated_column ? std::span<const std::uint8_t>(tracks.interpolated)
                                                       : std::span<const std::uint8_t>{},
                        o.output_filter);
    if (std::find(keep.begin(), keep.end(), 0) != keep.end())
      tracks.filter([&](std::size_t i) { return keep[i] != 0; });
  }
  const std::size_t n = tracks.size();
  DatasetTable d;
  d.resize(n);
  d.has_timestamp = in.timestamps != nullptr;
  d.has_road = in.segmentation != nullptr;
  d.has_interpolated = tracks.has_interpolated_column;
  const double W = o.visibility.frame_width_px, H = o.visibility.frame_height_px;
  for (std::size_t i = 0; i < n; ++i) {
    d.vehicle_id[i] = tracks.id[i];
    d.frame[i] = tracks.frame[i];
    const GeoPoint p = geo.georeference(Vec2(tracks.cx_s[i], tracks.cy_s[i]));
    d.ortho_x[i] = p.ortho.x(), d.ortho_y[i] = p.ortho.y();
    d.local_x[i] = p.local.x(), d.local_y[i] = p.local.y();
    d.latitude[i] = p.lat_deg, d.longitude[i] = p.lon_deg;
    d.vehicle_class[i] = tracks.class_id[i];
    d.visibility[i] = is_visible(tracks.cx[i], tracks.cy[i], tracks.w[i], tracks.h[i], o.visibility) ? 1 : 0;
    d.interpolated[i] = tracks.interpolated[i];
    if (d.has_timestamp) d.timestamp[i] = std::string(in.timestamps->at(tracks.frame[i]));
    if (d.has_road) {
      const std::int64_t k = in.segmentation->find(p.ortho);
      d.road_section[i] = k < 0 ? std::string() : in.segmentation->lanes[static_cast<std::size_t>(k)].section;
      d.lane[i] = k < 0 ? kNoLane : in.segmentation->lanes[static_cast<std::size_t>(k)].lane;
    }
  }
  // Per track (rows in (id, frame) order): metric dimensions and kinematics.
  const std::vector<std::size_t> order = detail::id_frame_order(tracks.id, tracks.frame);
  const auto to_local = [&](const Vec2& px) { return geo.georeference(px).local; };
  std::vector<FrameIndex> fr;
  std::vector<double> xs, ys;
  std::vector<std::size_t> rows;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t s = 0; s < n;) {
    std::size_t e = s;
    while (e < n && tracks.id[order[e]] == tracks.id[order[s]]) ++e;
    const std::size_t first = order[s];
    const MetricDimensions m = metric_dimensions({tracks.length_px[first], tracks.width_px[first]}, W, H, to_local);
    fr.clear(), xs.clear(), ys.clear(), rows.clear();
    for (std::size_t k = s; k < e; ++k) {
      const std::size_t i = order[k];
      d.length_m[i] = m.length_m, d.width_m[i] = m.width_m;
      d.speed_kmh[i] = nan, d.accel_mps2[i] = nan;
      if (!d.visibility[i] || tracks.interpolated[i] || !std::isfinite(d.local_x[i])) continue;
      if (!fr.empty() && fr.back() == tracks.frame[i]) continue;  // duplicate frame: first row wins
      fr.push_back(tracks.frame[i]), xs.push_back(d.local_x[i]), ys.push_back(d.local_y[i]), rows.push_back(i);
    }
    const TrackKinematics kin = track_kinematics(fr, xs, ys, smoother, o.kinematics);
    const std::vector<std::uint8_t> standing =
        o.zero_standing ? standing_rows(fr, xs, ys, o.kinematics.fps, o.standstill) : std::vector<std::uint8_t>();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const bool zero = !standing.empty() && standing[k] && std::isfinite(kin.speed_mps[k]);
      d.speed_kmh[rows[k]] = zero ? 0.0 : kin.speed_mps[k] * 3.6;
      d.accel_mps2[rows[k]] = zero && std::isfinite(kin.accel_mps2[k]) ? 0.0 : kin.accel_mps2[k];
    }
    s = e;
  }
  return d;
}

}  // namespace geotrack::traffic
