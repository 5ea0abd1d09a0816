// SPDX-License-Identifier: MIT
/// @file Vehicle dimensions (paper §3.6 and Appendix A): the azimuth-filter estimator, the naive
/// baseline of §4.1, writing the per-track estimate into a TrackTable, and the three-point
/// pixel -> metre conversion (Appendix A step 5).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <vector>

#include "geotrack/core/numeric.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/traffic/concepts.hpp"
#include "geotrack/traffic/visibility.hpp"

namespace geotrack::traffic {

/// Appendix A steps 1-4: visible rows, length = max(w, h) and width = min(w, h) of the
/// unstabilised box, the azimuth walk on the stabilised centres (accept the rows of a stretch
/// whose azimuth is within theta_bar of a cardinal direction), the kappa ratio filter when no
/// azimuth was ever computed, and the lower quartile (NumPy linear percentile 25).
class AzimuthFilterEstimator {
 public:
  struct Options {
    VisibilityOptions visibility{};  ///< frame size and eps (px); eps = 4
    double gsd_m_per_px = 0.02725;   ///< ground sample distance (m/px), > 0
    double r_m = 1.25;               ///< minimum displacement for an azimuth (m), > 0; r_px = r_m / gsd
    double theta_bar_deg = 15;       ///< tolerance around 0, +-90, +-180 degrees (deg), [0, 90]
    /// kappa_c per class: minimum length/width ratio kept for stationary vehicles.
    std::map<ClassId, double> kappa{{0, 1.83}, {1, 2.85}, {2, 1.70}, {3, 1.80}};
    double kappa_unknown = 1.70;   ///< kappa of a class not in the map
    double quantile_percent = 25;  ///< percentile of the accepted lengths and widths, [0, 100]
  };
  static void validate(const Options& o) {
    traffic::validate(o.visibility);
    if (!(o.gsd_m_per_px > 0)) throw make_error({"", 0, "gsd"}, "must be > 0", value_text(o.gsd_m_per_px));
    if (!(o.r_m > 0)) throw make_error({"", 0, "r0"}, "must be > 0", value_text(o.r_m));
    if (!(o.theta_bar_deg >= 0 && o.theta_bar_deg <= 90))
      throw make_error({"", 0, "theta_bar"}, "must be in [0, 90]", value_text(o.theta_bar_deg));
    if (!(o.quantile_percent >= 0 && o.quantile_percent <= 100))
      throw make_error({"", 0, "quantile_percent"}, "must be in [0, 100]", value_text(o.quantile_percent));
  }
  AzimuthFilterEstimator() : AzimuthFilterEstimator(Options{}) {}
  explicit AzimuthFilterEstimator(Options o) : opt_(std::move(o)) { validate(opt_); }
  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  [[nodiscard]] double r_px() const noexcept { return opt_.r_m / opt_.gsd_m_per_px; }
  [[nodiscard]] double kappa(ClassId c) const {
    const auto it = opt_.kappa.find(c);
    return it == opt_.kappa.end() ? opt_.kappa_unknown : it->second;
  }

  [[nodiscard]] Dimensions estimate(const TrackView& t) const {
    thread_local std::vector<std::size_t> vis;
    thread_local std::vector<std::uint8_t> accepted;
    thread_local std::vector<double> lens, wids;
    vis.clear();
    for (std::size_t i = 0; i < t.size(); ++i)
      if (is_visible(t.cx[i], t.cy[i], t.w[i], t.h[i], opt_.visibility)) vis.push_back(i);
    accepted.assign(vis.size(), 0);
    const double r = r_px(), tol = opt_.theta_bar_deg * std::numbers::pi / 180.0;
    constexpr double pi = std::numbers::pi;
    const double cardinal[5] = {0, pi / 2, pi, -pi / 2, -pi};
    bool any_azimuth = false;
    std::size_t anchor = 0;
    for (std::size_t k = 1; k < vis.size(); ++k) {
      const double dx = t.cx_s[vis[k]] - t.cx_s[vis[anchor]], dy = t.cy_s[vis[k]] - t.cy_s[vis[anchor]];
      if (std::hypot(dx, dy) < r) continue;
      any_azimuth = true;
      const double az = std::atan2(-dy, dx);
      bool ok = false;
      for (double phi : cardinal) ok = ok || std::abs(az - phi) <= tol;
      if (ok)
        std::fill(accepted.begin() + static_cast<std::ptrdiff_t>(anchor),
                  accepted.begin() + static_cast<std::ptrdiff_t>(k), 1);
      anchor = k;
    }
    lens.clear(), wids.clear();
    const double kap = kappa(t.class_id);
    for (std::size_t k = 0; k < vis.size(); ++k) {
      const double L = std::max(t.w[vis[k]], t.h[vis[k]]), W = std::min(t.w[vis[k]], t.h[vis[k]]);
      if (any_azimuth ? accepted[k] != 0 : L >= W * kap) lens.push_back(L), wids.push_back(W);
    }
    if (lens.empty()) return {};
    return {percentile_linear(lens, opt_.quantile_percent), percentile_linear(wids, opt_.quantile_percent)};
  }

 private:
  Options opt_;
};

/// The naive baseline of §4.1: mean of the long and of the short box sides over the visible
/// rows (no azimuth or ratio filtering). NaN when no row is visible.
class NaiveDimensionEstimator {
 public:
  struct Options {
    VisibilityOptions visibility{};  ///< frame size and eps (px)
    bool visible_only = true;        ///< false: use every row
  };
  NaiveDimensionEstimator() : NaiveDimensionEstimator(Options{}) {}
  explicit NaiveDimensionEstimator(const Options& o) : opt_(o) { validate(o.visibility); }
  [[nodiscard]] Dimensions estimate(const TrackView& t) const {
    double sl = 0, sw = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (opt_.visible_only && !is_visible(t.cx[i], t.cy[i], t.w[i], t.h[i], opt_.visibility)) continue;
      sl += std::max(t.w[i], t.h[i]), sw += std::min(t.w[i], t.h[i]), ++n;
    }
    if (n == 0) return {};
    return {sl / static_cast<double>(n), sw / static_cast<double>(n)};
  }

 private:
  Options opt_;
};

/// Calls f(view, rows) for every track of `t` (ids ascending); `rows` are the table rows in
/// frame order. The view's columns are gathered copies, class = the first row's class.
template <class F>
void for_each_track(const TrackTable& t, F&& f) {
  struct Cols {
    std::vector<FrameIndex> fr;
    std::vector<double> cx, cy, w, h, xs, ys;
  } c;
  for (const auto& [id, rows] : t.index_by_id()) {
    std::vector<std::size_t> r = rows;
    std::stable_sort(r.begin(), r.end(), [&](auto a, auto b) { return t.frame[a] < t.frame[b]; });
    c = {};
    for (auto i : r) {
      c.fr.push_back(t.frame[i]), c.cx.push_back(t.cx[i]), c.cy.push_back(t.cy[i]), c.w.push_back(t.w[i]);
      c.h.push_back(t.h[i]), c.xs.push_back(t.cx_s[i]), c.ys.push_back(t.cy_s[i]);
    }
    const TrackView v{c.fr, c.cx, c.cy, c.w, c.h, c.xs, c.ys, t.class_id[r.front()]};
    f(v, std::span<const std::size_t>(r));
  }
}

/// Writes each track's estimate into `length_px` / `width_px` of all its rows.
template <DimensionEstimator E>
void estimate_dimensions(TrackTable& t, const E& estimator) {
  for_each_track(t, [&](const TrackView& v, std::span<const std::size_t> rows) {
    const Dimensions d = estimator.estimate(v);
    for (auto i : rows) t.length_px[i] = d.length_px, t.width_px[i] = d.width_px;
  });
}

/// Appendix A step 5: p1 = (W/2, H/2), p2 = p1 + (0, width/2), p3 = p1 + (length/2, 0) in the
/// reference frame, mapped by `to_metres` (reference px -> metric plane, e.g. the local CRS);
/// length = 2 |p1 p3|, width = 2 |p1 p2| (m). NaN in, NaN out.
/// @tparam F callable Vec2 -> Vec2.
struct MetricDimensions {
  double length_m = std::numeric_limits<double>::quiet_NaN();
  double width_m = std::numeric_limits<double>::quiet_NaN();
};
template <class F>
[[nodiscard]] MetricDimensions metric_dimensions(const Dimensions& px, double frame_width_px, double frame_height_px,
                                                 F&& to_metres) {
  if (!px.valid()) return {};
  const Vec2 p1(frame_width_px / 2, frame_height_px / 2);
  const Vec2 q1 = to_metres(p1);
  const Vec2 q2 = to_metres(Vec2(p1.x(), p1.y() + px.width_px / 2));
  const Vec2 q3 = to_metres(Vec2(p1.x() + px.length_px / 2, p1.y()));
  return {2 * std::hypot(q3.x() - q1.x(), q3.y() - q1.y()), 2 * std::hypot(q2.x() - q1.x(), q2.y() - q1.y())};
}

}  // namespace geotrack::traffic
