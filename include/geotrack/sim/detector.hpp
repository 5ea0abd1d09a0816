// SPDX-License-Identifier: MIT
/// @file A simulated object detector: true boxes plus centre jitter, size noise, misses, false
/// positives and class confusions, with defaults from the paper's detector (§3.2, §4.3: box
/// centres 2.21 px from the human annotations on average). A vehicle's box error is correlated
/// in time (first-order autoregressive, correlation time `noise_correlation_s`), as a real
/// detector's is: its offsets come from the vehicle's appearance (shadow side, roof shape,
/// orientation), which changes slowly while it drives.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "geotrack/core/error.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/core/tables.hpp"

namespace geotrack::sim {

/// Detector noise. Pixel values are at 3840 px frame width and scale with the frame.
struct DetectorOptions {
  /// Per-axis sd of the centre error (px at 4K), default 1.755 = 2.2 / sqrt(pi / 2), i.e. a mean
  /// centre deviation of 2.2 px (paper: 2.21 px).
  double centre_sd_px = 1.755;
  double size_sd_frac = 0.015;  ///< relative sd of width and height, default 0.015
  /// Correlation time of each vehicle's centre and size errors (s): the errors follow an AR(1)
  /// process with coefficient exp(-1 / (correlation_s * fps)) and the sds above as marginals.
  /// 0 = independent errors in every frame. Default 1.0.
  double noise_correlation_s = 1.0;
  double miss_prob = 0.01;                  ///< probability that a visible vehicle is not detected, default 0.01
  double false_positives_per_frame = 0.03;  ///< mean false positives per frame (Poisson), default 0.03
  double class_confusion_prob = 0.01;       ///< probability of a wrong class, default 0.01
  double min_visible_fraction = 0.3;        ///< boxes less visible than this are never detected, default 0.3
  double score_min = 0.65,
         score_max = 0.95;  ///< scores of true detections, U(min, max): above BoT-SORT's new-track threshold 0.6
};

inline void validate(const DetectorOptions& o) {
  const auto prob = [](double p, const char* n) {
    if (!(p >= 0 && p <= 1)) throw make_error({"", 0, n}, "must be in [0, 1]", value_text(p));
  };
  prob(o.miss_prob, "miss_prob");
  prob(o.class_confusion_prob, "class_confusion_prob");
  prob(o.min_visible_fraction, "min_visible_fraction");
  if (o.centre_sd_px < 0 || o.size_sd_frac < 0 || o.false_positives_per_frame < 0 || !(o.noise_correlation_s >= 0))
    throw make_error({"", 0, "detector noise"}, "must be >= 0");
}

/// One true object as the detector sees it: clipped box, class, visible fraction.
struct TrueObject {
  Box box;  ///< clipped to the frame (px)
  ClassId class_id = 0;
  double visible_fraction = 1;
  TrackId id = 0;  ///< the vehicle (its errors are correlated in time); 0 = independent errors
};

/// Draws detections frame by frame from one seeded stream (deterministic for a seed).
class SimulatedDetector {
 public:
  /// @param fps frame rate of the flight (sets the per-frame AR(1) coefficient)
  SimulatedDetector(DetectorOptions o, std::uint32_t seed, double frame_w, double frame_h, double fps = 29.97)
      : o_(o), rng_(seed), w_(frame_w), h_(frame_h) {
    validate(o_);
    if (!(fps > 0)) throw make_error({"", 0, "fps"}, "must be > 0", value_text(fps));
    rho_ = o_.noise_correlation_s > 0 ? std::exp(-1.0 / (o_.noise_correlation_s * fps)) : 0.0;
  }

  [[nodiscard]] Detections detect(const std::vector<TrueObject>& truth) {
    const double f = w_ / 3840.0;
    Detections out;
    for (const auto& t : truth) {
      const double u_miss = rng_.uniform01();
      const std::array<double, 4> fresh{rng_.standard_normal(), rng_.standard_normal(), rng_.standard_normal(),
                                        rng_.standard_normal()};
      const auto [nx, ny, nw, nh] = error_of(t.id, fresh);
      const double u_conf = rng_.uniform01(), u_cls = rng_.uniform01(), u_score = rng_.uniform01();
      if (t.visible_fraction < o_.min_visible_fraction || u_miss < o_.miss_prob) continue;
      Box b{t.box.cx + nx * o_.centre_sd_px * f, t.box.cy + ny * o_.centre_sd_px * f,
            t.box.w * std::max(0.5, 1 + nw * o_.size_sd_frac), t.box.h * std::max(0.5, 1 + nh * o_.size_sd_frac)};
      b = b.clipped(w_, h_);
      if (!(b.w > 1 && b.h > 1)) continue;
      ClassId c = t.class_id;
      if (u_conf < o_.class_confusion_prob) c = confuse(c, u_cls);
      out.push_back({b, c, o_.score_min + (o_.score_max - o_.score_min) * u_score});
    }
    // false positives: Poisson count, car-sized boxes anywhere, low scores
    double budget = -std::log(1 - rng_.uniform01());
    while (budget < o_.false_positives_per_frame) {
      const double x = rng_.uniform(0, w_), y = rng_.uniform(0, h_);
      const bool horiz = rng_.uniform01() < 0.5;
      const double l = rng_.uniform(60, 110) * f, wd = rng_.uniform(30, 50) * f;
      const Box b = Box{x, y, horiz ? l : wd, horiz ? wd : l}.clipped(w_, h_);
      if (b.w > 1 && b.h > 1) out.push_back({b, 0, rng_.uniform(0.26, 0.5)});
      budget -= std::log(1 - rng_.uniform01());
    }
    return out;
  }

 private:
  /// The standardised errors (centre x, y, width, height) of vehicle `id` this frame: AR(1)
  /// from its previous frame's (stationary start), or `fresh` when id is 0 or rho is 0.
  std::array<double, 4> error_of(TrackId id, const std::array<double, 4>& fresh) {
    if (id == 0 || rho_ == 0) return fresh;
    const auto [it, is_new] = state_.try_emplace(id, fresh);
    if (!is_new) {
      const double innov = std::sqrt(1 - rho_ * rho_);
      for (std::size_t i = 0; i < 4; ++i) it->second[i] = rho_ * it->second[i] + innov * fresh[i];
    }
    return it->second;
  }

  /// Plausible confusions: car <-> truck, bus <-> truck, motorcycle -> car.
  [[nodiscard]] static ClassId confuse(ClassId c, double u) {
    switch (c) {
      case 0:
        return 2;
      case 1:
        return 2;
      case 2:
        return u < 0.5 ? 0 : 1;
      case 3:
        return 0;
      default:
        return c;
    }
  }
  DetectorOptions o_;
  Rng rng_;
  double w_, h_;
  double rho_ = 0;                                            ///< per-frame AR(1) coefficient
  std::unordered_map<TrackId, std::array<double, 4>> state_;  ///< each vehicle's current errors
};

}  // namespace geotrack::sim
