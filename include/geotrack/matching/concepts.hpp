// SPDX-License-Identifier: MIT
/// @file The matching::DescriptorMatcher concept (k = 2 nearest neighbours) and the optional
/// cross-check capability. Minimal conforming types: BruteForceMatcher and FlannMatcher
/// (`static_assert`ed in their headers; tests/matching runs one contract suite over both).
#pragma once

#include <concepts>

#include "geotrack/features/types.hpp"
#include "geotrack/matching/types.hpp"

namespace geotrack::matching {

/// A k-NN (k = 2) descriptor matcher. `knn2(query, train)` returns one `Knn2` per query
/// descriptor, in query order, naming its best and second-best train descriptors. In registration
/// the queries are the *reference* frame's descriptors and the train set is the current frame's
/// (stabilo).
template <class T>
concept DescriptorMatcher = requires(T& m, const features::Features& query, const features::Features& train) {
  { m.knn2(query, train) } -> std::same_as<KnnMatches>;
};

/// Optional capability: the matcher computes mutually-nearest (cross-checked) matches itself, in
/// query order (OpenCV's `BFMatcher(norm, crossCheck = true).match`). Matchers without it get a
/// generic cross check built from two `knn2` passes (matching/filters.hpp).
template <class T>
concept CrossCheckMatcher = DescriptorMatcher<T> &&
    requires(T& m, const features::Features& query, const features::Features& train) {
  { m.cross_check_match(query, train) } -> std::same_as<Matches>;
};

}  // namespace geotrack::matching
