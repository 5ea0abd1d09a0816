// SPDX-License-Identifier: MIT
/// @file Conversions from OpenCV's DMatch lists to geotrack's Knn2 / Match records.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "geotrack/matching/types.hpp"

namespace geotrack::matching::detail {

/// One Knn2 per query row; missing neighbours stay -1 / +inf.
[[nodiscard]] inline KnnMatches to_knn2(const std::vector<std::vector<cv::DMatch>>& knn, int num_queries) {
  KnnMatches out(static_cast<std::size_t>(num_queries));
  for (int q = 0; q < num_queries; ++q) out[static_cast<std::size_t>(q)].query = q;
  for (const auto& row : knn) {
    if (row.empty()) continue;
    Knn2& k = out[static_cast<std::size_t>(row[0].queryIdx)];
    k.best = row[0].trainIdx;
    k.best_distance = row[0].distance;
    if (row.size() > 1) {
      k.second = row[1].trainIdx;
      k.second_distance = row[1].distance;
    }
  }
  return out;
}

[[nodiscard]] inline Matches to_matches(const std::vector<cv::DMatch>& m) {
  Matches out;
  out.reserve(m.size());
  for (const auto& d : m) out.push_back({d.queryIdx, d.trainIdx, d.distance});
  return out;
}

}  // namespace geotrack::matching::detail
