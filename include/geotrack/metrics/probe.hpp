// SPDX-License-Identifier: MIT
/// @file Probe-vehicle comparison (paper §4.2, eqs. 10-11): positional deviation d_P of a
/// reference (RTK-GNSS) point from the line through the two nearest trajectory points, and the
/// speed difference against the distance-weighted smoothed speeds of those points.
#pragma once

#include <cmath>
#include <limits>
#include <span>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::metrics {

/// One reference sample compared with the trajectory.
struct ProbeSample {
  double d_p_m = std::numeric_limits<double>::quiet_NaN();  ///< positional deviation (m)
  double dv = std::numeric_limits<double>::quiet_NaN();     ///< v_ref - weighted trajectory speed (speed units)
  std::size_t nearest = 0, second = 0;                      ///< trajectory indices P*1, P*2
};

struct ProbeSummary {
  Status status = Status::ok;            ///< empty_input when fewer than 2 trajectory points
  std::vector<ProbeSample> samples;      ///< one per reference point
  double mean_d_p_m = 0, std_d_p_m = 0;  ///< over all samples (m)
  double mean_dv = 0, std_dv = 0;        ///< over samples with v_ref > min_ref_speed (speed units)
  std::size_t speed_samples = 0;
};

struct ProbeOptions {
  double min_ref_speed = 1.0;  ///< speed differences with v_ref <= this are left out (paper: 1 km/h)
};

/// d_P = |(P2 - P1) x (P1 - P)| / |P2 - P1|, P1 the trajectory point nearest to P and P2 its
/// neighbour (index -1 or +1) nearer to P; dv = v_ref - (w1 v1 + w2 v2), w1 = d2 / (d1 + d2),
/// w2 = d1 / (d1 + d2). Speeds NaN on the trajectory propagate. Standard deviations are
/// population (ddof 0). O(N M) brute force nearest search.
/// @param traj   trajectory points (local CRS, m); @param traj_speed their smoothed speeds
/// @param ref    reference points (m); @param ref_speed their speeds (same unit as traj_speed)
[[nodiscard]] inline ProbeSummary compare_probe(std::span<const Vec2> traj, std::span<const double> traj_speed,
                                                std::span<const Vec2> ref, std::span<const double> ref_speed,
                                                const ProbeOptions& o = {}) {
  if (traj_speed.size() != traj.size()) throw make_error({"", 0, "traj_speed"}, "one speed per trajectory point");
  if (ref_speed.size() != ref.size()) throw make_error({"", 0, "ref_speed"}, "one speed per reference point");
  ProbeSummary s;
  if (traj.size() < 2) {
    s.status = Status::empty_input;
    return s;
  }
  double sum_d = 0, sum_d2 = 0, sum_v = 0, sum_v2 = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const Vec2& p = ref[k];
    std::size_t i1 = 0;
    double d1 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < traj.size(); ++i)
      if (const double d = (traj[i] - p).norm(); d < d1) d1 = d, i1 = i;
    std::size_t i2 = i1 == 0 ? 1 : i1 - 1;
    if (i1 > 0 && i1 + 1 < traj.size() && (traj[i1 + 1] - p).norm() < (traj[i1 - 1] - p).norm()) i2 = i1 + 1;
    const double d2 = (traj[i2] - p).norm();
    const Vec2 a = traj[i1], b = traj[i2];
    const Vec2 ab = b - a, pa = a - p;
    const double len = ab.norm();
    ProbeSample smp;
    smp.nearest = i1, smp.second = i2;
    smp.d_p_m = len > 0 ? std::abs(ab.x() * pa.y() - ab.y() * pa.x()) / len : d1;
    const double den = d1 + d2;
    const double w1 = den > 0 ? d2 / den : 0.5, w2 = den > 0 ? d1 / den : 0.5;
    smp.dv = ref_speed[k] - (w1 * traj_speed[i1] + w2 * traj_speed[i2]);
    s.samples.push_back(smp);
    sum_d += smp.d_p_m, sum_d2 += smp.d_p_m * smp.d_p_m;
    if (ref_speed[k] > o.min_ref_speed && std::isfinite(smp.dv))
      sum_v += smp.dv, sum_v2 += smp.dv * smp.dv, ++s.speed_samples;
  }
  const auto n = static_cast<double>(ref.size());
  if (n > 0) s.mean_d_p_m = sum_d / n, s.std_d_p_m = std::sqrt(std::max(0.0, sum_d2 / n - s.mean_d_p_m * s.mean_d_p_m));
  if (s.speed_samples > 0) {
    const auto m = static_cast<double>(s.speed_samples);
    s.mean_dv = sum_v / m, s.std_dv = std::sqrt(std::max(0.0, sum_v2 / m - s.mean_dv * s.mean_dv));
  }
  if (ref.empty()) s.status = Status::empty_input;
  return s;
}

}  // namespace geotrack::metrics
