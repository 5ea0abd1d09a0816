// SPDX-License-Identifier: MIT
/// @file The hovering drone: per-frame camera homographies `cur_from_scene` from a mean-reverting
/// random walk (Ornstein-Uhlenbeck) of translation, rotation, scale and perspective, bounded by
/// the magnitudes of the paper's registration campaign (paper §3.4.3; stabilo-optimize).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::sim {

/// Hover jitter. Stationary standard deviations of each parameter and one correlation time;
/// the campaign's ranges (translation W/10, H/10; 15 degrees; scale 0.95-1.05; perspective
/// 5e-5 per 4K px) clamp the walk. Zero sd = that motion off.
struct DroneOptions {
  double translation_sd_px = 14;   ///< sd of the image shift (px at 3840 x 2160), default 14
  double rotation_sd_deg = 0.4;    ///< sd of the yaw (degrees), default 0.4
  double scale_sd = 0.004;         ///< sd of the relative scale (altitude change), default 0.004
  double perspective_sd = 1.5e-6;  ///< sd of p1, p2 (1/px at 3840 px width), default 1.5e-6
  double correlation_s = 6;        ///< correlation time of the walk (s), default 6
  double view_zoom = 1.06;         ///< frame magnification w.r.t. the scene so borders stay filled, default 1.06
};

inline void validate(const DroneOptions& o) {
  if (o.translation_sd_px < 0 || o.rotation_sd_deg < 0 || o.scale_sd < 0 || o.perspective_sd < 0)
    throw make_error({"", 0, "drone jitter"}, "standard deviations must be >= 0");
  if (!(o.correlation_s > 0))
    throw make_error({"", 0, "correlation_s"}, "must be positive", value_text(o.correlation_s));
  if (!(o.view_zoom >= 1 && o.view_zoom < 2))
    throw make_error({"", 0, "view_zoom"}, "must be in [1, 2)", value_text(o.view_zoom));
}

/// One frame's camera parameters (about the image centre).
struct DronePose {
  double tx_px = 0, ty_px = 0;  ///< shift at 4K scale (px)
  double rotation_deg = 0;
  double scale = 1;
  double p1 = 0, p2 = 0;  ///< perspective row (1/px at 4K scale)
};

/// Draws `frames` poses: x_{k+1} = rho x_k + sd sqrt(1 - rho^2) n, rho = exp(-1 / (fps tau)),
/// started from the stationary distribution.
[[nodiscard]] inline std::vector<DronePose> drone_walk(const DroneOptions& o, std::size_t frames, double fps,
                                                       std::uint32_t seed) {
  validate(o);
  Rng rng(seed);
  const double rho = std::exp(-1.0 / (fps * o.correlation_s)), q = std::sqrt(1 - rho * rho);
  const auto draw = [&](double sd) { return sd * rng.standard_normal(); };
  double x[6] = {draw(o.translation_sd_px), draw(o.translation_sd_px), draw(o.rotation_sd_deg),
                 draw(o.scale_sd),          draw(o.perspective_sd),    draw(o.perspective_sd)};
  const double sd[6] = {o.translation_sd_px, o.translation_sd_px, o.rotation_sd_deg,
                        o.scale_sd,          o.perspective_sd,    o.perspective_sd};
  const double lim[6] = {384, 216, 15, 0.05, 5e-5, 5e-5};
  std::vector<DronePose> out;
  out.reserve(frames);
  for (std::size_t k = 0; k < frames; ++k) {
    if (k > 0)
      for (int i = 0; i < 6; ++i) x[i] = rho * x[i] + sd[i] * q * rng.standard_normal();
    for (int i = 0; i < 6; ++i) x[i] = std::clamp(x[i], -lim[i], lim[i]);
    out.push_back({x[0], x[1], x[2], 1 + x[3], x[4], x[5]});
  }
  return out;
}

/// The homography frame_from_scene of a pose: scene centre -> origin, perspective, scale
/// (pose scale x view zoom x frame/scene size), rotation, shift, origin -> frame centre.
/// Perspective and shift are defined at 4K scene scale.
[[nodiscard]] inline Homography frame_from_scene(const DronePose& p, double scene_w, double scene_h, double frame_w,
                                                 double frame_h, double view_zoom) {
  Homography to_c = Homography::Identity(), persp = Homography::Identity(), srt = Homography::Identity(),
             to_f = Homography::Identity();
  to_c(0, 2) = -scene_w / 2, to_c(1, 2) = -scene_h / 2;
  persp(2, 0) = p.p1 * 3840.0 / scene_w, persp(2, 1) = p.p2 * 3840.0 / scene_w;
  const double s = p.scale * view_zoom * frame_w / scene_w, a = p.rotation_deg * M_PI / 180;
  const double fs = frame_w / 3840.0;  // shift given at 4K frame scale
  srt << s * std::cos(a), -s * std::sin(a), p.tx_px * fs, s * std::sin(a), s * std::cos(a), p.ty_px * fs, 0, 0, 1;
  to_f(0, 2) = frame_w / 2, to_f(1, 2) = frame_h / 2;
  return to_f * srt * persp * to_c;
}

}  // namespace geotrack::sim
