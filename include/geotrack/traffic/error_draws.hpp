// SPDX-License-Identifier: MIT
/// @file Draws of the dataset's errors (docs/uncertainty.md, "Derived quantities"): realisations
/// of the same error model whose standard deviations `add_uncertainty` reports, with the
/// dependence between rows that a per-row sd cannot show: the georeferencing error is one draw
/// per clip (the same for every row), the registration error one per frame (the same for every
/// vehicle in it), the detector's box noise one AR(1) sequence per vehicle. A derived quantity (a
/// travel time, a gap, a time to collision) computed on every draw gives its own spread.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/position_model.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/traffic/concepts.hpp"
#include "geotrack/traffic/kinematics.hpp"
#include "geotrack/traffic/uncertainty.hpp"

namespace geotrack::traffic {

/// How many draws, their seed and which error sources they include.
struct ErrorDrawOptions {
  std::size_t draws = 100;     ///< realisations, in [1, 100000]
  std::uint32_t seed = 1;      ///< the same seed, inputs and options give the same draws
  bool detector = true;        ///< the detector's box noise (per vehicle, AR(1) in time)
  bool registration = true;    ///< the registration error (per frame, shared by its vehicles)
  bool georeferencing = true;  ///< the tier's parameters and parameter-free error (per clip)
};
inline void validate(const ErrorDrawOptions& o) {
  if (o.draws < 1 || o.draws > 100000)
    throw make_error({"", 0, "draws"}, "must be in [1, 100000]", std::to_string(o.draws));
}

namespace detail {
/// A draw's own seed: splitmix64 of (seed, draw), so that draws do not share a stream.
[[nodiscard]] inline std::uint32_t draw_seed(std::uint32_t seed, std::size_t draw) noexcept {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) + draw + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return static_cast<std::uint32_t>(z ^ (z >> 31));
}
}  // namespace detail

/// Draws the errors of `d` under the model of `add_uncertainty` (same inputs: the track table `d`
/// was made from, the tier's model, the registration's estimates, the smoother and the options).
/// Per draw: theta ~ N(0, I) of the tier's parameters and a parameter-free offset ~ N(0, c0), one
/// for the clip, moving every row by its first-order change G(p) theta + offset; per frame a
/// registration offset ~ N(0, s_reg(k)^2 I) px shared by every vehicle in the frame; per vehicle
/// an AR(1) box-centre sequence (sd detector_sigma_px, coefficient exp(-dt / tau)); both mapped
/// by the row's Jacobian J. The speeds are recomputed from the drawn positions through the
/// kinematics' differences and smoother (the row selection of postprocess). So the position
/// draws' per-axis sd is Position_Sigma (less its truncation term on rows cut by the frame's edge,
/// a bias of the estimate); the speed draws hold the noise part of Speed_Sigma, not
/// the biases it adds (the smoother's and the low-speed bias are errors of the estimate, not of a
/// draw around it). O(draws x rows x smoother support).
/// @throws Error for invalid options.
template <smoothing::Smoother S>
[[nodiscard]] ErrorDraws draw_errors(const DatasetTable& d, const TrackTable& tracks, const PositionModel& geo,
                                     const RegistrationSigma& reg, const S& smoother, const UncertaintyOptions& o,
                                     const ErrorDrawOptions& dopt) {
  validate(o);
  validate(dopt);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = d.size();
  ErrorDraws out;
  out.draws = dopt.draws, out.rows = n;
  out.dx_m.assign(dopt.draws * n, static_cast<float>(nan));
  out.dy_m.assign(dopt.draws * n, static_cast<float>(nan));
  out.dspeed_kmh.assign(dopt.draws * n, static_cast<float>(nan));
  if (n == 0) return out;

  // per row: J (m/px), G (m per parameter), its local scale (to choose the rows as add_uncertainty does)
  const std::vector<std::size_t> trow = detail::track_rows(d, tracks);
  std::vector<Eigen::Matrix2d> jac(n, Eigen::Matrix2d::Constant(nan));
  std::vector<Eigen::Matrix2Xd> grad(n);
  std::vector<double> gsd(n, nan);
  for (std::size_t i = 0; i < n; ++i) {
    if (trow[i] == detail::kNoTrackRow || !std::isfinite(d.local_x[i])) continue;
    const Vec2 p(tracks.cx_s[trow[i]], tracks.cy_s[trow[i]]);
    if (!p.allFinite()) continue;
    const Eigen::Matrix2d j = geo.jacobian(p);
    if (!j.allFinite()) continue;
    jac[i] = j, grad[i] = geo.gradients(p);
    gsd[i] = std::sqrt(std::abs(j.determinant()));
  }
  // the frames (a registration offset each) and every row's slot among them
  std::map<FrameIndex, std::size_t> slot_of;
  for (std::size_t i = 0; i < n; ++i) slot_of.emplace(d.frame[i], 0);
  std::vector<double> frame_sigma;
  for (auto& [k, slot] : slot_of) slot = frame_sigma.size(), frame_sigma.push_back(reg.at(k));
  std::vector<std::size_t> slot(n);
  for (std::size_t i = 0; i < n; ++i) slot[i] = slot_of.at(d.frame[i]);
  std::vector<Vec2> reg_draw(frame_sigma.size());  // this draw's registration offset per frame (px)
  const auto by_id = detail::rows_by_vehicle(d);
  const KinematicsOptions ko{.fps = o.fps, .min_rows = 3};
  std::vector<std::size_t> use;
  std::vector<FrameIndex> fr;
  std::vector<double> xs, ys;
  // the rows' speeds recomputed without a draw (what a draw's speeds are compared with)
  std::vector<double> speed0(n, nan);
  for (const auto& [id, rows] : by_id) {
    detail::kinematics_rows(d, rows, gsd, use);
    fr.clear(), xs.clear(), ys.clear();
    for (const std::size_t i : use) fr.push_back(d.frame[i]), xs.push_back(d.local_x[i]), ys.push_back(d.local_y[i]);
    const TrackKinematics k = track_kinematics(fr, xs, ys, smoother, ko);
    for (std::size_t u = 0; u < use.size(); ++u) speed0[use[u]] = k.speed_mps[u];
  }
  // the c0 offset: L xi with L L^T = c0 (c0 is symmetric positive semi-definite)
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> c0e(geo.c0);
  const Eigen::Matrix2d l0 = c0e.eigenvectors() * c0e.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  const double tau_frames = o.detector_correlation_s * o.fps;
  Eigen::VectorXd theta(static_cast<Eigen::Index>(geo.dh.size()));
  for (std::size_t r = 0; r < dopt.draws; ++r) {
    Rng rng(detail::draw_seed(dopt.seed, r));
    theta.setZero();
    Vec2 offset = Vec2::Zero();
    if (dopt.georeferencing) {
      for (Eigen::Index q = 0; q < theta.size(); ++q) theta(q) = rng.standard_normal();
      const double a = rng.standard_normal(), b = rng.standard_normal();
      offset = l0 * Vec2(a, b);
    }
    for (std::size_t f = 0; f < reg_draw.size(); ++f) {
      const double a = rng.standard_normal(), b = rng.standard_normal();
      reg_draw[f] = (dopt.registration ? frame_sigma[f] : 0.0) * Vec2(a, b);
    }
    float* dx = out.dx_m.data() + r * n;
    float* dy = out.dy_m.data() + r * n;
    float* dv = out.dspeed_kmh.data() + r * n;
    for (const auto& [id, rows] : by_id) {
      // the detector's AR(1) sequence over the vehicle's frames (rows of one frame share it)
      Vec2 e = Vec2::Zero();
      FrameIndex last = 0;
      bool started = false;
      for (const std::size_t i : rows) {
        if (!started || d.frame[i] != last) {
          const double a = rng.standard_normal(), b = rng.standard_normal();
          const Vec2 xi(a, b);
          if (!started || !(tau_frames > 0)) {
            e = xi;
          } else {
            const double rho = std::exp(-static_cast<double>(d.frame[i] - last) / tau_frames);
            e = rho * e + std::sqrt(std::max(0.0, 1 - rho * rho)) * xi;
          }
          started = true, last = d.frame[i];
        }
        if (!std::isfinite(gsd[i])) continue;
        const Vec2 px = (dopt.detector ? o.detector_sigma_px : 0.0) * e + reg_draw[slot[i]];
        Vec2 m = jac[i] * px + offset;
        if (theta.size() > 0) m += grad[i] * theta;
        dx[i] = static_cast<float>(m.x()), dy[i] = static_cast<float>(m.y());
      }
      // speeds from the drawn positions, minus the same recomputation without the draw
      detail::kinematics_rows(d, rows, gsd, use);
      if (use.size() < ko.min_rows) continue;
      fr.clear(), xs.clear(), ys.clear();
      for (const std::size_t i : use)
        fr.push_back(d.frame[i]), xs.push_back(d.local_x[i] + dx[i]), ys.push_back(d.local_y[i] + dy[i]);
      const TrackKinematics k = track_kinematics(fr, xs, ys, smoother, ko);
      for (std::size_t u = 0; u < use.size(); ++u)
        if (std::isfinite(speed0[use[u]]) && std::isfinite(k.speed_mps[u]))
          dv[use[u]] = static_cast<float>((k.speed_mps[u] - speed0[use[u]]) * 3.6);
    }
  }
  return out;
}

}  // namespace geotrack::traffic
