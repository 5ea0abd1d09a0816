// SPDX-License-Identifier: MIT
/// @file Master-frame selection (paper §3.5.2, as geo-trax selects them): per location, among the clips' reference
/// frames, take the N nearest to the mean hover position (in a local metric CRS) and choose the one whose reference
/// frame has the least vehicle-box coverage. The reference uses N = 20 (the paper says ten).
#pragma once

#include <algorithm>
#include <map>
#include <numeric>
#include <span>
#include <string>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::geo {

/// One clip's reference frame as a master-frame candidate.
struct MasterCandidate {
  std::string clip;      ///< clip name
  std::string location;  ///< location label (candidates are grouped by it)
  Vec2 position_m;       ///< reference-frame drone position in a local CRS (easting, northing, m)
  double coverage = 0;   ///< fraction of the reference frame covered by vehicle boxes, [0, 1]
};

struct MasterFrameOptions {
  int nearest = 20;  ///< how many candidates nearest to the mean position compete on coverage (> 0)
};

/// The chosen master of one location, with its ranking.
struct MasterChoice {
  std::string location;
  std::size_t index = 0;  ///< into the candidates
  double distance_m = 0;  ///< from the location's mean position
  double coverage = 0;
  std::size_t competitors = 0;  ///< candidates considered (min(N, clips at the location))
};

/// Fraction of a W x H image covered by the union of the boxes (each clipped to the image):
/// exact union area by coordinate compression, O(n^2) for n boxes.
[[nodiscard]] inline double box_coverage(std::span<const Box> boxes, double image_w, double image_h) {
  if (!(image_w > 0 && image_h > 0)) return 0;
  std::vector<BoxXyxy> r;
  for (const auto& b : boxes) {
    if (!b.is_finite()) continue;
    const BoxXyxy c = b.clipped(image_w, image_h).xyxy();
    if (c.x2 > c.x1 && c.y2 > c.y1) r.push_back(c);
  }
  std::vector<double> xs;
  for (const auto& c : r) xs.push_back(c.x1), xs.push_back(c.x2);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  double area = 0;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double xa = xs[i], xb = xs[i + 1];
    std::vector<std::pair<double, double>> ys;
    for (const auto& c : r)
      if (c.x1 <= xa && c.x2 >= xb) ys.emplace_back(c.y1, c.y2);
    std::sort(ys.begin(), ys.end());
    double covered = 0, cur_a = 0, cur_b = -1;
    bool open = false;
    for (const auto& [a, b] : ys) {
      if (!open || a > cur_b) {
        if (open) covered += cur_b - cur_a;
        cur_a = a, cur_b = b, open = true;
      } else {
        cur_b = std::max(cur_b, b);
      }
    }
    if (open) covered += cur_b - cur_a;
    area += covered * (xb - xa);
  }
  return area / (image_w * image_h);
}

/// One master per location (locations in label order). Ties in coverage go to the nearer clip.
/// @throws Error for nearest <= 0.
[[nodiscard]] inline std::vector<MasterChoice> select_master_frames(const std::vector<MasterCandidate>& c,
                                                                    const MasterFrameOptions& opt = {}) {
  if (opt.nearest <= 0) throw make_error({"", 0, "nearest"}, "must be > 0", value_text(opt.nearest));
  std::map<std::string, std::vector<std::size_t>> by_loc;
  for (std::size_t i = 0; i < c.size(); ++i) by_loc[c[i].location].push_back(i);
  std::vector<MasterChoice> out;
  for (const auto& [loc, idx] : by_loc) {
    Vec2 mean = Vec2::Zero();
    for (std::size_t i : idx) mean += c[i].position_m;
    mean /= static_cast<double>(idx.size());
    std::vector<std::size_t> order = idx;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return (c[a].position_m - mean).norm() < (c[b].position_m - mean).norm();
    });
    order.resize(std::min(order.size(), static_cast<std::size_t>(opt.nearest)));
    const std::size_t best = *std::min_element(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      if (c[a].coverage != c[b].coverage) return c[a].coverage < c[b].coverage;
      return (c[a].position_m - mean).norm() < (c[b].position_m - mean).norm();
    });
    out.push_back({loc, best, (c[best].position_m - mean).norm(), c[best].coverage, order.size()});
  }
  return out;
}

}  // namespace geotrack::geo
