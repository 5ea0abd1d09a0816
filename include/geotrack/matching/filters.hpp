// SPDX-License-Identifier: MIT
/// @file Match filters: the strict ratio test, `none` (all cross-checked matches) and `distance`
/// (cross-checked matches within a fraction of the distance range), as stabilo filters them.
#pragma once

#include <algorithm>
#include <string>
#include <string_view>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/matching/concepts.hpp"

namespace geotrack::matching {

/// Which filter turns k-NN results into kept matches.
enum class FilterKind : std::uint8_t {
  ratio,     ///< keep best when best < ratio * second (strict), no cross check (the default)
  none,      ///< all cross-checked (mutually nearest) matches
  distance,  ///< cross-checked matches with distance <= min + (max - min) * ratio
};

[[nodiscard]] constexpr std::string_view to_string(FilterKind k) noexcept {
  switch (k) {
    case FilterKind::ratio:
      return "ratio";
    case FilterKind::none:
      return "none";
    case FilterKind::distance:
      return "distance";
  }
  return "unknown";
}

/// @throws Error naming the value for anything but ratio, none, distance.
[[nodiscard]] inline FilterKind parse_filter_kind(std::string_view s) {
  if (s == "ratio") return FilterKind::ratio;
  if (s == "none") return FilterKind::none;
  if (s == "distance") return FilterKind::distance;
  throw make_error({"", 0, "filter"}, "unknown match filter (expected ratio, none or distance)", s);
}

struct FilterOptions {
  FilterKind kind = FilterKind::ratio;  ///< the paper's ratio test
  double ratio = 0.9;                   ///< ratio-test ratio / distance fraction, in (0, 1]
};

/// @throws Error when the ratio is not in (0, 1].
inline void validate(const FilterOptions& o) {
  if (!(o.ratio > 0 && o.ratio <= 1)) throw make_error({"", 0, "ratio"}, "must be in (0, 1]", value_text(o.ratio));
}

/// Strict ratio test in query order. The comparison is done in double, like the reference's
/// Python (`m.distance < ratio * n.distance`). A query without a second neighbour is dropped.
[[nodiscard]] inline Matches ratio_filter(const KnnMatches& knn, double ratio) {
  Matches out;
  out.reserve(knn.size() / 4);
  for (const Knn2& k : knn) {
    if (k.best < 0 || k.second < 0) continue;
    if (static_cast<double>(k.best_distance) < ratio * static_cast<double>(k.second_distance))
      out.push_back({k.query, k.best, k.best_distance});
  }
  return out;
}

/// Mutually nearest matches in query order: the matcher's own cross check when it has one,
/// else two `knn2` passes (query -> train and train -> query).
template <DescriptorMatcher M>
[[nodiscard]] Matches cross_checked(M& m, const features::Features& query, const features::Features& train) {
  if constexpr (CrossCheckMatcher<M>) {
    return m.cross_check_match(query, train);
  } else {
    const KnnMatches fwd = m.knn2(query, train);
    const KnnMatches bwd = m.knn2(train, query);
    Matches out;
    for (const Knn2& k : fwd) {
      if (k.best < 0 || static_cast<std::size_t>(k.best) >= bwd.size()) continue;
      if (bwd[static_cast<std::size_t>(k.best)].best == k.query) out.push_back({k.query, k.best, k.best_distance});
    }
    return out;
  }
}

/// Keeps matches with distance <= min + (max - min) * fraction (order preserved).
[[nodiscard]] inline Matches distance_filter(const Matches& in, double fraction) {
  if (in.empty()) return {};
  const auto [lo, hi] =
      std::minmax_element(in.begin(), in.end(), [](const Match& a, const Match& b) { return a.distance < b.distance; });
  const double limit = static_cast<double>(lo->distance) +
                       (static_cast<double>(hi->distance) - static_cast<double>(lo->distance)) * fraction;
  Matches out;
  for (const Match& x : in)
    if (static_cast<double>(x.distance) <= limit) out.push_back(x);
  return out;
}

/// Matches kept by the configured filter, in query (reference) order: the ratio filter runs one
/// `knn2(query, train)`; `none` and `distance` run the cross check.
template <DescriptorMatcher M>
[[nodiscard]] Matches select_matches(M& m, const features::Features& query, const features::Features& train,
                                     const FilterOptions& o) {
  switch (o.kind) {
    case FilterKind::ratio:
      return ratio_filter(m.knn2(query, train), o.ratio);
    case FilterKind::none:
      return cross_checked(m, query, train);
    case FilterKind::distance:
      return distance_filter(cross_checked(m, query, train), o.ratio);
  }
  return {};
}

}  // namespace geotrack::matching
