// SPDX-License-Identifier: MIT
/// @file Small builders shared by the tracker tests: a detection from its box, the IDs of a
/// frame's rows.
#pragma once

#include <set>
#include <span>

#include "geotrack/core/tables.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::test {

/// A detection of class `c` whose box is centred at (cx, cy), w x h px.
inline Detection det(double cx, double cy, double w, double h, double score = 0.9, ClassId c = 0) {
  return {Box{cx, cy, w, h}, c, score};
}

/// The IDs of a frame's rows.
inline std::set<TrackId> ids(std::span<const tracking::TrackOutput> rows) {
  std::set<TrackId> s;
  for (const auto& r : rows) s.insert(r.id);
  return s;
}

}  // namespace geotrack::test
