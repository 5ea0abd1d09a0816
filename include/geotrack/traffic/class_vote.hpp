// SPDX-License-Identifier: MIT
/// @file Track class vote (paper §3.3, eq. class_aggregation): per track, the class whose summed
/// detection confidence is largest (ties -> the lowest class id) is given to every row.
#pragma once

#include <map>
#include <span>

#include "geotrack/core/tables.hpp"

namespace geotrack::traffic {

/// The voted class of one track's rows. Precondition: equal sizes, at least one row.
[[nodiscard]] inline ClassId vote_class(std::span<const ClassId> classes, std::span<const double> scores) {
  GEOTRACK_ASSERT(classes.size() == scores.size() && !classes.empty(), "one score per class, at least one row");
  std::map<ClassId, double> sum;  // ascending ids: the first maximum is the lowest id
  for (std::size_t i = 0; i < classes.size(); ++i) sum[classes[i]] += scores[i];
  ClassId best = sum.begin()->first;
  double best_sum = sum.begin()->second;
  for (const auto& [c, s] : sum)
    if (s > best_sum) best = c, best_sum = s;
  return best;
}

/// Replaces every row's class by its track's vote. O(n log n).
inline void apply_class_vote(TrackTable& t) {
  std::vector<ClassId> c;
  std::vector<double> s;
  for (const auto& [id, rows] : t.index_by_id()) {
    c.clear(), s.clear();
    for (auto i : rows) c.push_back(t.class_id[i]), s.push_back(t.score[i]);
    const ClassId v = vote_class(c, s);
    for (auto i : rows) t.class_id[i] = v;
  }
}

}  // namespace geotrack::traffic
