// SPDX-License-Identifier: MIT
/// @file Results of k = 2 nearest-neighbour descriptor matching.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

namespace geotrack::matching {

/// Best and second-best train neighbours of one query descriptor. A missing neighbour has
/// index -1 and distance +inf (fewer than 2 train descriptors).
struct Knn2 {
  std::int32_t query = 0;
  std::int32_t best = -1, second = -1;
  float best_distance = std::numeric_limits<float>::infinity();
  float second_distance = std::numeric_limits<float>::infinity();
};
using KnnMatches = std::vector<Knn2>;

/// A kept correspondence: query (reference) index -> train (current) index.
struct Match {
  std::int32_t query = 0;
  std::int32_t train = 0;
  float distance = 0;
};
using Matches = std::vector<Match>;

}  // namespace geotrack::matching
