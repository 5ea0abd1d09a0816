// SPDX-License-Identifier: MIT
/// @file The brute-force matcher policy over cv::BFMatcher: Hamming norm for binary descriptors,
/// L2 for float ones (stabilo).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <vector>

#include "geotrack/features/types.hpp"
#include "geotrack/matching/concepts.hpp"
#include "geotrack/matching/detail/convert.hpp"

namespace geotrack::matching {

/// OpenCV norm for a descriptor kind: NORM_HAMMING for binary, NORM_L2 for float.
[[nodiscard]] constexpr int norm_for(features::DescriptorKind k) noexcept {
  return k == features::DescriptorKind::binary ? cv::NORM_HAMMING : cv::NORM_L2;
}

/// Exact k-NN by brute force (`cv::BFMatcher::knnMatch(query, train, 2)`).
/// Complexity O(|query| |train|) descriptor distances. Thread safety: no shared state; one object
/// per thread.
struct BruteForceMatcher {
  struct Options {};
  explicit BruteForceMatcher(Options = {}) {}

  /// @pre both feature sets have the same descriptor kind and width.
  [[nodiscard]] KnnMatches knn2(const features::Features& query, const features::Features& train) const {
    const int nq = query.descriptors.rows;
    if (nq == 0) return {};
    if (train.descriptors.empty()) return detail::to_knn2({}, nq);
    cv::BFMatcher bf(norm_for(query.kind), false);
    std::vector<std::vector<cv::DMatch>> knn;
    bf.knnMatch(query.descriptors, train.descriptors, knn, 2);
    return detail::to_knn2(knn, nq);
  }

  /// Mutually nearest matches in query order (`cv::BFMatcher(norm, crossCheck = true).match`).
  [[nodiscard]] Matches cross_check_match(const features::Features& query, const features::Features& train) const {
    if (query.descriptors.empty() || train.descriptors.empty()) return {};
    cv::BFMatcher bf(norm_for(query.kind), true);
    std::vector<cv::DMatch> m;
    bf.match(query.descriptors, train.descriptors, m);
    return detail::to_matches(m);
  }
};

}  // namespace geotrack::matching
