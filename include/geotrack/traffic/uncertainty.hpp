// SPDX-License-Identifier: MIT
/// @file Uncertainty of every number of the dataset (docs/uncertainty.md): per row a positional
/// standard deviation (m) from the detector's box noise, the frame's registration error and the
/// georeferencing tier's error; per vehicle the standard deviations of the speed (per row) and of
/// the dimensions, propagated through the kinematics' differences and smoother. Eigen only: the
/// georeferencing tiers describe their error as a `PositionModel` (geo/ builds them).
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/position_model.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/traffic/concepts.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/visibility.hpp"

namespace geotrack::traffic {

/// Per-frame registration error estimates (px, per-axis sd of a reference-frame position), e.g.
/// `<video>_reg_sigma.txt` from `geotrack extract`; frames without one get `fallback_px`.
struct RegistrationSigma {
  std::unordered_map<FrameIndex, double> per_frame_px;
  double fallback_px = 0.3;        ///< frames without an estimate (px), >= 0
  FrameIndex reference_frame = 0;  ///< the reference frame has no registration error
  [[nodiscard]] double at(FrameIndex k) const {
    if (k == reference_frame) return 0.0;
    const auto it = per_frame_px.find(k);
    return it == per_frame_px.end() || !std::isfinite(it->second) ? fallback_px : it->second;
  }
};

/// The error model's parameters besides the tier and the registration.
struct UncertaintyOptions {
  /// Per-axis sd of a detected box centre (px): 1.76 px at 4K, the paper's mean centre error of
  /// 2.21 px (§3.2) read as a 2-D Gaussian's mean distance (sd = mean / sqrt(pi / 2)); >= 0.
  double detector_sigma_px = 1.76;
  /// Correlation time of a vehicle's box errors (s): an AR(1) process with coefficient
  /// exp(-1 / (tau fps)); a detector's offsets follow the vehicle's appearance, which changes
  /// slowly (docs/accuracy.md). 0 = independent in every frame. >= 0.
  double detector_correlation_s = 1.0;
  double fps = 29.97002997;  ///< frame rate (frames/s), > 0
  /// Include the low-speed bias of |diff(position)| in the speed sd, in quadrature: each interval's
  /// speed is |v + n| with n the raw per-interval noise (sd s per component), whose mean is the
  /// Rice mean m(v, s); the bias is m(v_t, s) - v_t at the true-speed estimate v_t that solves
  /// m(v_t, s) = the row's speed (0 below the standstill mean s sqrt(pi / 2)). Default on.
  bool speed_bias_term = true;
  /// Include the smoother's bias in the speed sd, in quadrature: the smoothed speed of a row is a
  /// weighted mean of the interval speeds around it, so it misses the acceleration times the
  /// weights' mean time offset (half a frame in the interior, up to ~0.8 sigma of the smoother at
  /// a track's end, where the boundary mode folds the window), with the acceleration taken at the
  /// nearest row whose smoothing window lies inside the track. Default on.
  bool smoother_bias_term = true;
  /// Include the truncation of a box at the frame's edge in the position sd: a row that is not
  /// fully visible (Visibility 0) has a box cut by the border, whose centre is off by half the
  /// hidden part; per axis, half the vehicle's full box side (the median raw side over its
  /// visible rows) minus the row's, in quadrature. Vehicles without a visible row get none.
  /// Default on.
  bool truncation_term = true;
};
inline void validate(const UncertaintyOptions& o) {
  if (!(o.detector_sigma_px >= 0))
    throw make_error({"", 0, "detector_sigma_px"}, "must be >= 0", value_text(o.detector_sigma_px));
  if (!(o.detector_correlation_s >= 0))
    throw make_error({"", 0, "detector_correlation_s"}, "must be >= 0", value_text(o.detector_correlation_s));
  if (!(o.fps > 0)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(o.fps));
}

namespace detail {

/// Rows of the linear smoother S (as the kinematics apply it to a speed signal of length n),
/// exact for every length: impulses for short signals, the first and last `support` rows of a
/// probe signal plus the interior kernel for long ones (a shift-invariant, local smoother).
class SmootherRows {
 public:
  template <class S>
  explicit SmootherRows(const S& s) {
    // interior kernel and support from a centred impulse on a long probe
    constexpr std::size_t probe = 4097;
    std::vector<double> x(probe, 0.0), y(probe, 0.0);
    x[probe / 2] = 1;
    s(std::span<const double>(x), std::span<double>(y));
    double mx = 0;
    for (double v : y) mx = std::max(mx, std::abs(v));
    std::size_t k = 0;
    for (std::size_t i = 0; i < probe; ++i)
      if (std::abs(y[i]) > 1e-13 * mx) k = std::max(k, i > probe / 2 ? i - probe / 2 : probe / 2 - i);
    support_ = std::min<std::size_t>(k, probe / 4);
    // column j of S is S e_j; by shift invariance the interior row k has S[k][k + o] = y[c - o]
    kernel_.assign(2 * support_ + 1, 0.0);
    for (std::size_t o = 0; o < kernel_.size(); ++o) kernel_[o] = y[probe / 2 + support_ - o];
    long_n_ = 4 * support_ + 4;
    long_ = full(s, long_n_);
    smoother_ = [s](std::span<const double> a, std::span<double> b) { s(a, b); };
  }
  [[nodiscard]] std::size_t support() const noexcept { return support_; }
  /// Row k of S for a signal of length n: (first column, weights).
  [[nodiscard]] std::pair<std::size_t, std::vector<double>> row(std::size_t k, std::size_t n) {
    if (n <= long_n_) {
      auto it = short_.find(n);
      if (it == short_.end()) it = short_.emplace(n, full(smoother_, n)).first;
      return {0, it->second[k]};
    }
    if (k < 2 * support_) return {0, long_[k]};
    if (k + 2 * support_ >= n) {
      const std::size_t kk = long_n_ - (n - k);
      std::vector<double> r = long_[kk];
      return {n - long_n_, std::move(r)};
    }
    return {k - support_, kernel_};
  }

 private:
  template <class F>
  static std::vector<std::vector<double>> full(const F& s, std::size_t n) {
    std::vector<std::vector<double>> rows(n, std::vector<double>(n, 0.0));
    std::vector<double> x(n, 0.0), y(n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      std::fill(x.begin(), x.end(), 0.0);
      x[j] = 1;
      s(std::span<const double>(x), std::span<double>(y));
      for (std::size_t k = 0; k < n; ++k) rows[k][j] = y[k];
    }
    return rows;
  }
  std::size_t support_ = 0, long_n_ = 0;
  std::vector<double> kernel_;
  std::vector<std::vector<double>> long_;
  std::map<std::size_t, std::vector<std::vector<double>>> short_;
  std::function<void(std::span<const double>, std::span<double>)> smoother_;
};

/// sum_ij c_i c_j rho^|i - j| in O(n) (the AR(1) quadratic form).
[[nodiscard]] inline double ar1_quadratic(std::span<const double> c, double rho) noexcept {
  double a = 0, cross = 0, diag = 0;
  for (const double v : c) {
    a = v + rho * a;
    cross += v * a;
    diag += v * v;
  }
  return 2 * cross - diag;
}

/// Median of a non-empty sample (the mean of the two middle values for an even size); reorders it.
[[nodiscard]] inline double median_of(std::vector<double>& x) {
  const auto m = x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2);
  std::nth_element(x.begin(), m, x.end());
  double r = *m;
  if (x.size() % 2 == 0) r = 0.5 * (r + *std::max_element(x.begin(), m));
  return r;
}

/// Robust sd (1.4826 x median absolute deviation) of a sample.
[[nodiscard]] inline double robust_sd(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double c = median_of(v);
  for (double& x : v) x = std::abs(x - c);
  return 1.4826 * median_of(v);
}

inline constexpr std::size_t kNoTrackRow = static_cast<std::size_t>(-1);

/// Dataset row -> the first track row of its vehicle and frame (kNoTrackRow where none).
[[nodiscard]] inline std::vector<std::size_t> track_rows(const DatasetTable& d, const TrackTable& tracks) {
  std::unordered_map<std::uint64_t, std::size_t> row_of;
  row_of.reserve(tracks.size());
  const auto key = [](TrackId id, FrameIndex k) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(id)) << 32) | static_cast<std::uint32_t>(k);
  };
  for (std::size_t i = 0; i < tracks.size(); ++i) row_of.emplace(key(tracks.id[i], tracks.frame[i]), i);
  std::vector<std::size_t> out(d.size(), kNoTrackRow);
  for (std::size_t i = 0; i < d.size(); ++i)
    if (const auto it = row_of.find(key(d.vehicle_id[i], d.frame[i])); it != row_of.end()) out[i] = it->second;
  return out;
}

/// The dataset's rows per vehicle, each in frame order.
[[nodiscard]] inline std::map<TrackId, std::vector<std::size_t>> rows_by_vehicle(const DatasetTable& d) {
  std::map<TrackId, std::vector<std::size_t>> by_id;
  for (std::size_t i = 0; i < d.size(); ++i) by_id[d.vehicle_id[i]].push_back(i);
  for (auto& [id, rows] : by_id)
    std::stable_sort(rows.begin(), rows.end(), [&](auto a, auto b) { return d.frame[a] < d.frame[b]; });
  return by_id;
}

/// The rows of one vehicle (in frame order) that the kinematics difference, as postprocess
/// chooses them: visible, measured, with a finite position and local scale `gsd`, the first row
/// of each frame.
inline void kinematics_rows(const DatasetTable& d, std::span<const std::size_t> rows, std::span<const double> gsd,
                            std::vector<std::size_t>& use) {
  use.clear();
  for (const std::size_t i : rows) {
    if (!d.visibility[i] || (d.has_interpolated && d.interpolated[i]) || !std::isfinite(d.local_x[i]) ||
        !std::isfinite(gsd[i]))
      continue;
    if (!use.empty() && d.frame[use.back()] == d.frame[i]) continue;
    use.push_back(i);
  }
}

/// e^-t I0(t) and e^-t I1(t) for t >= 0 (the exponentially scaled modified Bessel functions of
/// the first kind): their power series (positive terms) below t = 30, the asymptotic series
/// (Abramowitz & Stegun 9.7.1, error below e^-2t) above, so nothing overflows.
[[nodiscard]] inline std::pair<double, double> scaled_bessel_i01(double t) noexcept {
  if (!(t >= 0)) return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  if (t < 30) {
    const double q = 0.25 * t * t;
    double a0 = 1, a1 = 0.5 * t, i0 = a0, i1 = a1;
    for (int k = 1; k < 200 && (a0 > 1e-17 * i0 || a1 > 1e-17 * i1); ++k) {
      a0 *= q / (static_cast<double>(k) * k), a1 *= q / (static_cast<double>(k) * (k + 1));
      i0 += a0, i1 += a1;
    }
    const double e = std::exp(-t);
    return {i0 * e, i1 * e};
  }
  // I_nu(t) ~ e^t / sqrt(2 pi t) sum_k a_k, a_k = -a_{k-1} (4 nu^2 - (2k - 1)^2) / (8 k t)
  double a0 = 1, a1 = 1, s0 = 1, s1 = 1;
  for (int k = 1; k < 100; ++k) {
    const double odd = (2.0 * k - 1) * (2.0 * k - 1), d = 8.0 * k * t;
    const double n0 = a0 * odd / d, n1 = a1 * (odd - 4) / d;
    if (std::abs(n0) >= std::abs(a0) || std::abs(n0) < 1e-17) break;  // smallest term reached
    a0 = n0, a1 = n1, s0 += a0, s1 += a1;
  }
  const double c = 1 / std::sqrt(2 * std::numbers::pi * t);
  return {c * s0, c * s1};
}

/// E|v + n| for a 2-D vector of length v >= 0 plus Gaussian noise n of sd `sigma` (>= 0) per axis,
/// the Rice distribution's mean: sigma sqrt(pi/2) L_1/2(-v^2 / (2 sigma^2)) =
/// sigma sqrt(pi/2) ((1 + 2t) e^-t I0(t) + 2t e^-t I1(t)), t = v^2 / (4 sigma^2). It is
/// sigma sqrt(pi/2) at v = 0 and v + sigma^2 / (2v) for v >> sigma; increasing and convex in v.
[[nodiscard]] inline double rice_mean(double v, double sigma) noexcept {
  if (!(sigma > 0)) return v;
  const double t = v * v / (4 * sigma * sigma);
  const auto [i0, i1] = scaled_bessel_i01(t);
  return sigma * std::sqrt(std::numbers::pi / 2) * ((1 + 2 * t) * i0 + 2 * t * i1);
}

/// The method-of-moments inverse of `rice_mean`: the length v >= 0 whose Rice mean is `mean`, 0
/// where `mean` is below the zero-length mean sigma sqrt(pi/2). Newton's method from v = mean
/// (above the root, as m(v) > v): on the increasing, convex m(v) its steps fall monotonically to
/// the root; dm/dv = sqrt(pi/2) v / (2 sigma) (e^-t I0(t) + e^-t I1(t)).
[[nodiscard]] inline double rice_inverse_mean(double mean, double sigma) noexcept {
  if (!(sigma > 0)) return std::max(0.0, mean);
  if (!(mean > sigma * std::sqrt(std::numbers::pi / 2))) return std::isnan(mean) ? mean : 0.0;
  double v = mean;
  for (int it = 0; it < 200; ++it) {
    const double t = v * v / (4 * sigma * sigma);
    const auto [i0, i1] = scaled_bessel_i01(t);
    const double k = std::sqrt(std::numbers::pi / 2);
    const double f = sigma * k * ((1 + 2 * t) * i0 + 2 * t * i1) - mean, df = k * v / (2 * sigma) * (i0 + i1);
    if (!(f > 0) || !(df > 0)) break;
    const double next = v - f / df;
    if (!(next < v) || !(next > 0)) break;
    v = next;
    if (f < 1e-15 * mean) break;
  }
  return v;
}

}  // namespace detail

/// What `add_uncertainty` did.
struct UncertaintyReport {
  Status status = Status::ok;  ///< ok; empty_input for an empty table
  std::size_t rows = 0, rows_with_sigma = 0;
  double median_position_sigma_m = std::numeric_limits<double>::quiet_NaN();
  double median_speed_sigma_kmh = std::numeric_limits<double>::quiet_NaN();
  double median_scale_sigma = std::numeric_limits<double>::quiet_NaN();  ///< relative, at the rows
  double median_registration_sigma_px = std::numeric_limits<double>::quiet_NaN();
};

/// Fills the uncertainty columns of `d` (position_sigma_m, speed_sigma_kmh, length_sigma_m,
/// width_sigma_m; `has_uncertainty` set). `tracks` is the track table `d` was made from (rows are
/// found by vehicle and frame; its stabilised centres are the reference-frame points, its raw box
/// sides the samples of the dimension spread); `smoother` the one the kinematics used.
///
/// Model (docs/uncertainty.md): per row, Sigma = J (s_det^2 + s_reg(k)^2) J^T + Sigma_geo(p)
/// (plus, optionally, the truncation of a box cut by the frame's edge), the reported sd is
/// sqrt(trace / 2) (per axis). Speed: the along-track position noise through the
/// frame difference and the smoother (detector part AR(1)-correlated, registration part white),
/// the tier's relative scale sd times the speed, (optionally) the low-speed bias of |diff| (the
/// Rice mean's excess over the true speed, at the true speed that the row's speed inverts to) and
/// (optionally) the smoother's bias (acceleration x the row weights' mean time offset), in
/// quadrature.
/// Dimensions: 1.36 x robust spread of the box sides / sqrt(effective rows), times the local
/// scale, and the scale sd times the dimension.
/// @throws Error for invalid options. O(rows x smoother support).
template <smoothing::Smoother S>
UncertaintyReport add_uncertainty(DatasetTable& d, const TrackTable& tracks, const PositionModel& geo,
                                  const RegistrationSigma& reg, const S& smoother, const UncertaintyOptions& o) {
  validate(o);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = d.size();
  UncertaintyReport rep;
  rep.rows = n;
  d.has_uncertainty = true;
  d.position_sigma_m.assign(n, nan), d.speed_sigma_kmh.assign(n, nan);
  d.length_sigma_m.assign(n, nan), d.width_sigma_m.assign(n, nan);
  if (n == 0) {
    rep.status = Status::empty_input;
    return rep;
  }
  const std::vector<std::size_t> trow = detail::track_rows(d, tracks);
  const double rho = o.detector_correlation_s > 0 ? std::exp(-1.0 / (o.detector_correlation_s * o.fps)) : 0.0;
  const double sd2 = o.detector_sigma_px * o.detector_sigma_px;

  const auto by_id = detail::rows_by_vehicle(d);
  // per vehicle: its full box (median raw sides over its visible rows), for the truncated rows
  std::unordered_map<TrackId, Vec2> full_box;
  if (o.truncation_term) {
    std::vector<double> ws, hs;
    for (const auto& [id, rows] : by_id) {
      ws.clear(), hs.clear();
      for (const std::size_t i : rows)
        if (d.visibility[i] && trow[i] != detail::kNoTrackRow)
          ws.push_back(tracks.w[trow[i]]), hs.push_back(tracks.h[trow[i]]);
      if (!ws.empty()) full_box.emplace(id, Vec2(detail::median_of(ws), detail::median_of(hs)));
    }
  }
  // per row: position sd, local gsd (m/px), scale sd
  std::vector<double> gsd(n, nan), scale_sd(n, nan), reg_px(n, nan);
  for (std::size_t i = 0; i < n; ++i) {
    if (trow[i] == detail::kNoTrackRow) continue;
    const Vec2 p(tracks.cx_s[trow[i]], tracks.cy_s[trow[i]]);
    if (!std::isfinite(d.local_x[i]) || !p.allFinite()) continue;
    const Eigen::Matrix2d j = geo.jacobian(p);
    if (!j.allFinite()) continue;
    const double r = reg.at(d.frame[i]);
    reg_px[i] = r;
    Eigen::Matrix2d c = j * j.transpose() * (sd2 + r * r) + geo.covariance(p);
    if (o.truncation_term && !d.visibility[i]) {  // the box cut by the border: its centre off by half the hidden part
      if (const auto it = full_box.find(d.vehicle_id[i]); it != full_box.end()) {
        const double hx = 0.5 * std::max(0.0, it->second.x() - tracks.w[trow[i]]),
                     hy = 0.5 * std::max(0.0, it->second.y() - tracks.h[trow[i]]);
        if (std::isfinite(hx) && std::isfinite(hy)) c += j * Vec2(hx * hx, hy * hy).asDiagonal() * j.transpose();
      }
    }
    d.position_sigma_m[i] = std::sqrt(std::max(0.0, c.trace() / 2));
    gsd[i] = std::sqrt(std::abs(j.determinant()));
    scale_sd[i] = geo.scale_sigma(p);
    ++rep.rows_with_sigma;
  }

  // per vehicle: rows in frame order
  detail::SmootherRows srows(smoother);
  std::vector<double> c, wlen, wwid;
  std::vector<std::size_t> use;
  for (const auto& [id, rows] : by_id) {
    detail::kinematics_rows(d, rows, gsd, use);
    // dimensions: spread of the visible rows' box sides
    wlen.clear(), wwid.clear();
    double g_mean = 0, s_mean = 0;
    std::size_t ng = 0;
    for (const std::size_t i : use) {
      if (trow[i] == detail::kNoTrackRow) continue;
      const std::size_t t = trow[i];
      wlen.push_back(std::max(tracks.w[t], tracks.h[t])), wwid.push_back(std::min(tracks.w[t], tracks.h[t]));
      g_mean += gsd[i], s_mean += scale_sd[i], ++ng;
    }
    if (ng > 0) {
      g_mean /= static_cast<double>(ng), s_mean /= static_cast<double>(ng);
      const double neff = std::max(1.0, static_cast<double>(ng) * (1 - rho) / (1 + rho));
      const double sl = 1.36 * detail::robust_sd(wlen) / std::sqrt(neff),
                   sw = 1.36 * detail::robust_sd(wwid) / std::sqrt(neff);
      for (const std::size_t i : rows) {
        const double L = d.length_m[i], W = d.width_m[i];
        if (std::isfinite(L)) d.length_sigma_m[i] = std::hypot(g_mean * sl, L * s_mean);
        if (std::isfinite(W)) d.width_sigma_m[i] = std::hypot(g_mean * sw, W * s_mean);
      }
    }
    if (use.size() < 3) continue;
    // speed: row k of (S D) on the filled frame range; speed index of usable row u is f(u) - f(0) - 1
    const FrameIndex f0 = d.frame[use.front()];
    const auto m = static_cast<std::size_t>(d.frame[use.back()] - f0 + 1);  // positions
    const std::size_t nv = m - 1;                                           // speed samples
    // per-position noise (m): detector (AR(1)) and registration (white); filled frames take their neighbour's
    std::vector<double> sdet(m, nan), sreg(m, nan);
    for (std::size_t u = 0; u < use.size(); ++u) {
      const auto k = static_cast<std::size_t>(d.frame[use[u]] - f0);
      sdet[k] = gsd[use[u]] * o.detector_sigma_px;
      sreg[k] = gsd[use[u]] * reg_px[use[u]];
    }
    for (std::size_t k = 1; k < m; ++k)
      if (!std::isfinite(sdet[k])) sdet[k] = sdet[k - 1], sreg[k] = sreg[k - 1];
    // the smoothed speed as the kinematics make it, for the acceleration of the smoother-bias term
    std::vector<double> vsm;
    if (o.smoother_bias_term && nv >= 3) {
      std::vector<FrameIndex> fr(use.size());
      std::vector<double> xs(use.size()), ys(use.size());
      for (std::size_t u = 0; u < use.size(); ++u)
        fr[u] = d.frame[use[u]], xs[u] = d.local_x[use[u]], ys[u] = d.local_y[use[u]];
      smoothed_speed_range<S>(fr, xs, ys, smoother, o.fps, vsm);
    }
    for (std::size_t u = 1; u < use.size(); ++u) {
      const std::size_t i = use[u];
      const auto k = static_cast<std::size_t>(d.frame[i] - f0) - 1;  // speed index
      const auto [first, w] = srows.row(k, nv);
      // c over positions first .. first + w.size(): c_p = w[p - 1] - w[p] (speed j = pos j+1 - pos j)
      c.assign(w.size() + 1, 0.0);
      for (std::size_t q = 0; q <= w.size(); ++q) c[q] = (q > 0 ? w[q - 1] : 0.0) - (q < w.size() ? w[q] : 0.0);
      double det_var = 0, reg_var = 0;
      const double s_ref = sdet[std::min(m - 1, first + w.size() / 2)];
      for (std::size_t q = 0; q < c.size(); ++q) {
        const std::size_t pos = first + q;
        if (pos >= m) break;
        reg_var += c[q] * c[q] * sreg[pos] * sreg[pos];
      }
      det_var = detail::ar1_quadratic(c, rho) * s_ref * s_ref;
      const double v = d.speed_kmh[i] / 3.6;
      double var = o.fps * o.fps * (det_var + reg_var);
      if (std::isfinite(v)) var += v * scale_sd[i] * v * scale_sd[i];
      if (o.speed_bias_term && std::isfinite(v)) {
        // low-speed bias: each interval's speed is fps |d + n|, n the difference of two positions'
        // noise, per component sd sr = fps sqrt(2 (1 - rho) s_det^2 + 2 s_reg^2) (AR(1) detector
        // part, white registration part); its mean is the Rice mean, and the smoother (weights
        // summing to 1) keeps that mean. The row's speed v estimates m(v_t, sr): invert it for the
        // true speed v_t (0 at standstill, where v is about the bias itself), bias m(v_t) - v_t
        const double sreg_c = sreg[std::min(m - 1, first + w.size() / 2)];
        const double sr = o.fps * std::sqrt(2 * (1 - rho) * s_ref * s_ref + 2 * sreg_c * sreg_c);
        const double vt = detail::rice_inverse_mean(v, sr);
        const double b = detail::rice_mean(vt, sr) - vt;
        var += b * b;
      }
      if (!vsm.empty() && std::isfinite(v)) {
        // smoother bias: the row's speed is sum_j w_j v(t_j), interval j centred half a frame after
        // frame f0 + j, the row at frame f0 + k + 1: to first order the error is a * sum_j w_j
        // (t_j - t_row) (the weights sum to 1); a = d(smoothed speed)/dt at the nearest speed index
        // whose neighbours' windows (the smoother's support) lie inside the track, else the middle
        double m1 = 0;
        for (std::size_t q = 0; q < w.size(); ++q)
          m1 += w[q] * (static_cast<double>(first + q) - static_cast<double>(k) - 0.5);
        m1 /= o.fps;
        const std::size_t sup = srows.support();
        // kc - 1 and kc + 1 both with unfolded windows: kc in [sup + 1, nv - 2 - sup]
        std::size_t kc = nv >= 2 * sup + 3 ? std::clamp(k, sup + 1, nv - 2 - sup) : nv / 2;
        kc = std::clamp<std::size_t>(kc, 1, nv - 2);
        const double a = 0.5 * (vsm[kc + 1] - vsm[kc - 1]) * o.fps;
        if (std::isfinite(a)) var += a * m1 * a * m1;
      }
      if (std::isfinite(d.speed_kmh[i])) d.speed_sigma_kmh[i] = std::sqrt(var) * 3.6;
    }
  }
  auto median = [](std::vector<double> v) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  rep.median_position_sigma_m = median(d.position_sigma_m);
  rep.median_speed_sigma_kmh = median(d.speed_sigma_kmh);
  rep.median_scale_sigma = median(scale_sd);
  rep.median_registration_sigma_px = median(reg_px);
  return rep;
}

}  // namespace geotrack::traffic
