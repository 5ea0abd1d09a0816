// SPDX-License-Identifier: MIT
/// @file The azimuth-filter dimension estimate (paper Appendix A, traffic::AzimuthFilterEstimator)
/// step by step, for explaining one vehicle's length and width: the visible rows, each azimuth
/// stretch of the walk on the stabilised centres (its azimuth and whether it is within theta_bar
/// of a cardinal direction), the rows accepted, the kappa ratio filter used when no azimuth was
/// computed, and the resulting quantiles. The result equals AzimuthFilterEstimator::estimate
/// (tests/traffic/dimension_steps_test.cpp checks it on every track of the geo-trax sample).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "geotrack/core/numeric.hpp"
#include "geotrack/traffic/dimensions.hpp"

namespace geotrack::traffic {

/// One step of the azimuth walk: from the anchor row to the first row at least r_px away.
struct AzimuthStretch {
  std::size_t from = 0, to = 0;  ///< indices into DimensionSteps::visible; rows [from, to) are accepted when `accepted`
  double azimuth_deg = 0;        ///< atan2(-dy, dx) of the stabilised displacement (deg, image y down -> north up)
  double distance_px = 0;        ///< length of the displacement (px), >= r_px
  bool accepted = false;         ///< within theta_bar of 0, +-90 or +-180 degrees
};

/// The stages of one track's estimate.
struct DimensionSteps {
  std::vector<std::size_t> visible;       ///< rows of the track view that pass the visibility filter
  std::vector<double> long_px, short_px;  ///< per visible row: max(w, h), min(w, h) of the unstabilised box (px)
  std::vector<std::uint8_t> accepted;     ///< per visible row: 1 when its box enters the quantile
  std::vector<AzimuthStretch> stretches;
  bool any_azimuth = false;  ///< false: the kappa ratio filter decided (stationary vehicle)
  double kappa = 0;          ///< kappa_c of the track's class
  double r_px = 0;           ///< minimum displacement of a stretch (px)
  Dimensions result;         ///< the quantiles of the accepted long and short sides (px); NaN when none
  [[nodiscard]] std::size_t accepted_count() const noexcept {
    return static_cast<std::size_t>(std::count(accepted.begin(), accepted.end(), std::uint8_t{1}));
  }
};

/// Runs the estimator's algorithm on `t`, keeping every intermediate.
[[nodiscard]] inline DimensionSteps azimuth_filter_steps(const AzimuthFilterEstimator& e, const TrackView& t) {
  const auto& o = e.options();
  DimensionSteps s;
  s.r_px = e.r_px(), s.kappa = e.kappa(t.class_id);
  for (std::size_t i = 0; i < t.size(); ++i)
    if (is_visible(t.cx[i], t.cy[i], t.w[i], t.h[i], o.visibility)) s.visible.push_back(i);
  const auto& vis = s.visible;
  s.accepted.assign(vis.size(), 0);
  constexpr double pi = std::numbers::pi;
  const double tol = o.theta_bar_deg * pi / 180.0;
  const double cardinal[5] = {0, pi / 2, pi, -pi / 2, -pi};
  std::size_t anchor = 0;
  for (std::size_t k = 1; k < vis.size(); ++k) {
    const double dx = t.cx_s[vis[k]] - t.cx_s[vis[anchor]], dy = t.cy_s[vis[k]] - t.cy_s[vis[anchor]];
    const double d = std::hypot(dx, dy);
    if (d < s.r_px) continue;
    s.any_azimuth = true;
    const double az = std::atan2(-dy, dx);
    bool ok = false;
    for (const double phi : cardinal) ok = ok || std::abs(az - phi) <= tol;
    if (ok)
      std::fill(s.accepted.begin() + static_cast<std::ptrdiff_t>(anchor),
                s.accepted.begin() + static_cast<std::ptrdiff_t>(k), 1);
    s.stretches.push_back({anchor, k, az * 180.0 / pi, d, ok});
    anchor = k;
  }
  std::vector<double> lens, wids;
  for (std::size_t k = 0; k < vis.size(); ++k) {
    const double L = std::max(t.w[vis[k]], t.h[vis[k]]), W = std::min(t.w[vis[k]], t.h[vis[k]]);
    s.long_px.push_back(L), s.short_px.push_back(W);
    if (!s.any_azimuth) s.accepted[k] = L >= W * s.kappa ? 1 : 0;
    if (s.accepted[k]) lens.push_back(L), wids.push_back(W);
  }
  if (!lens.empty())
    s.result = {percentile_linear(lens, o.quantile_percent), percentile_linear(wids, o.quantile_percent)};
  return s;
}

}  // namespace geotrack::traffic
