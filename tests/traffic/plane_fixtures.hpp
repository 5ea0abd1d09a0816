// SPDX-License-Identifier: MIT
/// @file The plane georeferencer and its error model that the uncertainty and error-draw tests
/// share: local = s (x, -y) (the scale tier without its centring).
#pragma once

#include <cmath>

#include "geotrack/core/position_model.hpp"
#include "geotrack/traffic/postprocess.hpp"

namespace geotrack::test {

/// local = s (x, -y).
struct PlaneGeo {
  double s = 0.05;
  [[nodiscard]] traffic::GeoPoint georeference(const Vec2& p) const {
    traffic::GeoPoint g;
    g.ortho = {std::nan(""), std::nan("")};
    g.local = {s * p.x(), -s * p.y()};
    g.lat_deg = g.lon_deg = std::nan("");
    return g;
  }
};

/// PlaneGeo's model: a relative scale sd `rel_sigma`, an east shift sd `shift_sigma_m` (m) and a
/// parameter-free sd `c0_m` (m, per axis); zeros leave the term out.
inline traffic::PositionModel plane_model(double s, double rel_sigma, double shift_sigma_m = 0, double c0_m = 0) {
  traffic::PositionModel m;
  m.h << s, 0, 0, 0, -s, 0, 0, 0, 1;
  if (rel_sigma > 0) {
    Homography d = m.h * rel_sigma;
    d(2, 2) = 0;
    m.dh.push_back(d);
  }
  if (shift_sigma_m > 0) {
    Homography d = Homography::Zero();
    d(0, 2) = shift_sigma_m;
    m.dh.push_back(d);
  }
  m.c0 = Eigen::Matrix2d::Identity() * c0_m * c0_m;
  return m;
}

/// Post-processing at `fps` with every box visible.
inline traffic::PostprocessOptions all_visible(double fps) {
  traffic::PostprocessOptions o;
  o.visibility = {100000, 100000, 4};
  o.kinematics.fps = fps;
  return o;
}

}  // namespace geotrack::test
