// SPDX-License-Identifier: MIT
/// @file The axes of a space-time diagram: each dataset row's time in seconds, and the principal
/// direction of a set of points along which distance is measured (the report's and `geotrack
/// plot`'s space-time diagrams).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "geotrack/core/dataset.hpp"

namespace geotrack::traffic {

/// Seconds of row i: Frame_Number / fps, or the clock time of the Timestamp when every frame is 0
/// (the aggregated dataset has no Frame_Number).
[[nodiscard]] inline std::vector<double> row_times_s(const DatasetTable& t, double fps) {
  std::vector<double> out(t.size(), 0.0);
  const bool frames = std::any_of(t.frame.begin(), t.frame.end(), [](FrameIndex f) { return f != 0; });
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (frames || !t.has_timestamp) {
      out[i] = static_cast<double>(t.frame[i]) / fps;
      continue;
    }
    int hh = 0, mm = 0;
    double ss = 0;
    const auto& s = t.timestamp[i];
    const auto sp = s.find(' ');
    if (std::sscanf(s.c_str() + (sp == std::string::npos ? 0 : sp + 1), "%d:%d:%lf", &hh, &mm, &ss) == 3)
      out[i] = hh * 3600.0 + mm * 60.0 + ss;
  }
  if (!frames && t.has_timestamp && !out.empty()) {
    const double t0 = *std::min_element(out.begin(), out.end());
    for (auto& v : out) v -= t0;
  }
  return out;
}

/// Unit principal direction of the points (PCA), oriented along the mean displacement of the
/// given trajectories (first -> last point), so that distance grows in the direction of travel.
[[nodiscard]] inline std::array<double, 2> principal_direction(const std::vector<std::array<double, 2>>& pts,
                                                               const std::array<double, 2>& travel) {
  double mx = 0, my = 0;
  for (const auto& p : pts) mx += p[0], my += p[1];
  mx /= std::max<std::size_t>(1, pts.size()), my /= std::max<std::size_t>(1, pts.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& p : pts)
    sxx += (p[0] - mx) * (p[0] - mx), sxy += (p[0] - mx) * (p[1] - my), syy += (p[1] - my) * (p[1] - my);
  const double ang = 0.5 * std::atan2(2 * sxy, sxx - syy);
  std::array<double, 2> u{std::cos(ang), std::sin(ang)};
  if (u[0] * travel[0] + u[1] * travel[1] < 0) u = {-u[0], -u[1]};
  return u;
}

}  // namespace geotrack::traffic
