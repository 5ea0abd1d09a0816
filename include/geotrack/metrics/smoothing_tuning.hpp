// SPDX-License-Identifier: MIT
/// @file Tuning the speed smoother against a probe vehicle (paper Appendix B: sigma chosen to
/// minimise the mean absolute speed error against the AV's on-board speed; geo-trax 1.1's
/// smoothing-filter tuning tool): every setting of a grid of Gaussian sigmas and Savitzky-Golay
/// windows x orders recomputes the vehicle's speeds (traffic::track_kinematics, the dataset's own
/// computation) and compares them with the probe (metrics::compare_probe: d_P and the speed
/// difference). With `smooth_positions` the same filter also smooths the positions, which is the
/// only way the filter changes d_P (the dataset keeps raw positions, paper §3.8).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/metrics/probe.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/smoothing.hpp"

namespace geotrack::metrics {

/// One smoother setting.
struct SmootherSetting {
  enum class Kind : std::uint8_t { gaussian, savgol } kind = Kind::gaussian;
  double sigma = 14;  ///< Gaussian standard deviation (frames)
  int window = 15;    ///< Savitzky-Golay window (frames, odd)
  int order = 2;      ///< Savitzky-Golay polynomial order
  [[nodiscard]] std::string label() const {
    char b[64];
    if (kind == Kind::gaussian)
      std::snprintf(b, sizeof b, "gaussian sigma=%g", sigma);
    else
      std::snprintf(b, sizeof b, "savgol window=%d order=%d", window, order);
    return b;
  }
};

/// The result of one setting against the probe.
struct TuningRow {
  SmootherSetting setting;
  Status status = Status::ok;                                         ///< empty_input: too few rows for speeds
  double mean_d_p_m = 0, std_d_p_m = 0;                               ///< positional deviation (m)
  double mean_dv_kmh = 0, std_dv_kmh = 0;                             ///< v_ref - v (km/h), over v_ref > min_ref_speed
  double mean_abs_dv_kmh = std::numeric_limits<double>::quiet_NaN();  ///< mean |dv| (km/h): the paper's criterion
  std::size_t speed_samples = 0;
};

struct TuningGrid {
  std::vector<double> sigmas;               ///< Gaussian sigmas (frames), each > 0
  std::vector<int> windows;                 ///< Savitzky-Golay windows (odd, > order)
  std::vector<int> orders;                  ///< Savitzky-Golay orders (>= 0)
  bool smooth_positions = false;            ///< also smooth x and y with the setting (changes d_P)
  traffic::KinematicsOptions kinematics{};  ///< fps, min rows
  ProbeOptions probe{};                     ///< min reference speed (km/h; paper 1)
};

struct TuningResult {
  std::vector<TuningRow> rows;  ///< Gaussian settings first, then Savitzky-Golay (window-major)
  std::size_t best_abs_dv = 0;  ///< row minimising mean |dv| (ties: first)
  std::size_t best_sd_dv = 0;   ///< row minimising the sd of dv
  std::size_t best_d_p = 0;     ///< row minimising mean d_P (all equal unless smooth_positions)
  Status status = Status::ok;   ///< empty_input when no row has speed samples
};

/// One setting: speeds of the trajectory (frames strictly increasing; x, y in metres) with
/// `smoother`, compared with the probe (ref positions m, ref speeds km/h).
template <traffic::smoothing::Smoother S>
[[nodiscard]] TuningRow evaluate_smoother(std::span<const FrameIndex> frame, std::span<const double> x,
                                          std::span<const double> y, std::span<const Vec2> ref,
                                          std::span<const double> ref_kmh, const S& smoother, const TuningGrid& g) {
  TuningRow row;
  std::vector<double> xs(x.begin(), x.end()), ys(y.begin(), y.end());
  if (g.smooth_positions) smoother(x, std::span<double>(xs)), smoother(y, std::span<double>(ys));
  const auto k = traffic::track_kinematics(frame, xs, ys, smoother, g.kinematics);
  std::vector<Vec2> traj;
  std::vector<double> v;
  for (std::size_t i = 0; i < xs.size(); ++i) traj.emplace_back(xs[i], ys[i]), v.push_back(k.speed_mps[i] * 3.6);
  const auto s = compare_probe(traj, v, ref, ref_kmh, g.probe);
  row.status = s.status;
  row.mean_d_p_m = s.mean_d_p_m, row.std_d_p_m = s.std_d_p_m;
  row.mean_dv_kmh = s.mean_dv, row.std_dv_kmh = s.std_dv, row.speed_samples = s.speed_samples;
  double sum = 0;
  for (std::size_t j = 0; j < s.samples.size(); ++j)
    if (ref_kmh[j] > g.probe.min_ref_speed && std::isfinite(s.samples[j].dv)) sum += std::abs(s.samples[j].dv);
  if (s.speed_samples > 0)
    row.mean_abs_dv_kmh = sum / static_cast<double>(s.speed_samples);
  else if (row.status == Status::ok)
    row.status = Status::empty_input;
  return row;
}

/// The grid search. @throws Error naming the parameter for an invalid sigma, window or order,
/// or when frame, x, y differ in size.
[[nodiscard]] inline TuningResult tune_smoothing(std::span<const FrameIndex> frame, std::span<const double> x,
                                                 std::span<const double> y, std::span<const Vec2> ref,
                                                 std::span<const double> ref_kmh, const TuningGrid& g) {
  if (x.size() != frame.size() || y.size() != frame.size())
    throw make_error({"", 0, "trajectory"}, "frame, x and y must have one value per row");
  traffic::validate(g.kinematics);
  for (std::size_t i = 1; i < frame.size(); ++i)
    if (!(frame[i] > frame[i - 1]))
      throw make_error({"", 0, "frame"}, "frames must be strictly increasing", value_text(frame[i]));
  namespace sm = traffic::smoothing;
  TuningResult out;
  for (const double s : g.sigmas) {
    const sm::Gaussian f({.sigma = s});
    auto r = evaluate_smoother(frame, x, y, ref, ref_kmh, f, g);
    r.setting = {SmootherSetting::Kind::gaussian, s, 0, 0};
    out.rows.push_back(r);
  }
  for (const int w : g.windows)
    for (const int o : g.orders) {
      if (o >= w) continue;  // not a valid pair: left out of the grid
      const sm::SavitzkyGolay f({.window = w, .order = o});
      auto r = evaluate_smoother(frame, x, y, ref, ref_kmh, f, g);
      r.setting = {SmootherSetting::Kind::savgol, 0, w, o};
      out.rows.push_back(r);
    }
  const auto argmin = [&](auto key) {
    std::size_t best = 0;
    double bv = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < out.rows.size(); ++i)
      if (const double v = key(out.rows[i]); out.rows[i].status == Status::ok && v < bv) bv = v, best = i;
    return best;
  };
  out.best_abs_dv = argmin([](const TuningRow& r) { return r.mean_abs_dv_kmh; });
  out.best_sd_dv = argmin([](const TuningRow& r) { return r.std_dv_kmh; });
  out.best_d_p = argmin([](const TuningRow& r) { return r.mean_d_p_m; });
  bool any = false;
  for (const auto& r : out.rows) any = any || r.status == Status::ok;
  if (!any) out.status = Status::empty_input;
  return out;
}

}  // namespace geotrack::metrics
