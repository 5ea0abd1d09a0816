// SPDX-License-Identifier: MIT
/// @file Per-class statistics of the estimated vehicle dimensions of a dataset (geo-trax 1.1's
/// length/width ratio tool): one value per vehicle (length, width, length/width ratio), then
/// count, mean, sample standard deviation and NumPy-linear quantiles per class.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <span>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"

namespace geotrack::metrics {

/// Summary of a sample. NaN fields when `count` is 0 (sd also when `count` is 1).
struct SampleSummary {
  std::size_t count = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
  double sd = std::numeric_limits<double>::quiet_NaN();  ///< sample standard deviation (ddof 1, like pandas `describe`)
  double min = std::numeric_limits<double>::quiet_NaN();
  double q05 = std::numeric_limits<double>::quiet_NaN();  ///< 5th percentile (NumPy linear)
  double q25 = std::numeric_limits<double>::quiet_NaN();
  double median = std::numeric_limits<double>::quiet_NaN();
  double q75 = std::numeric_limits<double>::quiet_NaN();
  double q95 = std::numeric_limits<double>::quiet_NaN();
  double max = std::numeric_limits<double>::quiet_NaN();
};

/// count, mean, sd (ddof 1), min, percentiles 5/25/50/75/95 (NumPy linear), max of `v` (NaNs
/// must be left out by the caller).
[[nodiscard]] inline SampleSummary summarize(std::span<const double> v) {
  SampleSummary s;
  s.count = v.size();
  if (v.empty()) return s;
  double sum = 0;
  for (const double x : v) sum += x;
  const auto n = static_cast<double>(v.size());
  s.mean = sum / n;
  if (v.size() > 1) {
    double ss = 0;
    for (const double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / (n - 1));
  }
  s.min = *std::min_element(v.begin(), v.end()), s.max = *std::max_element(v.begin(), v.end());
  s.q05 = percentile_linear(v, 5), s.q25 = percentile_linear(v, 25), s.median = percentile_linear(v, 50);
  s.q75 = percentile_linear(v, 75), s.q95 = percentile_linear(v, 95);
  return s;
}

/// One vehicle's estimate (the dataset repeats it on every row of the vehicle).
struct VehicleDimensions {
  TrackId id = 0;
  ClassId cls = 0;  ///< the class of the vehicle's first row
  double length_m = 0, width_m = 0;
  [[nodiscard]] double ratio() const noexcept { return length_m / width_m; }
};

/// Statistics of one class.
struct ClassDimensionStats {
  ClassId cls = 0;
  SampleSummary length_m, width_m, ratio;  ///< ratio = length / width (dimensionless)
};

struct DimensionStats {
  Status status = Status::ok;                 ///< empty_input when no vehicle has a finite length and width
  std::vector<VehicleDimensions> vehicles;    ///< ids ascending
  std::size_t vehicles_without_estimate = 0;  ///< vehicles whose length or width is NaN (left out)
  std::vector<ClassDimensionStats> classes;   ///< classes ascending
  ClassDimensionStats all{-1, {}, {}, {}};    ///< every vehicle together (cls -1)
};

/// Per-vehicle dimensions (first row with a finite, positive length and width) and their per-class
/// statistics.
[[nodiscard]] inline DimensionStats dimension_stats(const traffic::DatasetTable& t) {
  DimensionStats out;
  std::map<TrackId, VehicleDimensions> first;
  std::map<TrackId, bool> seen;
  for (std::size_t i = 0; i < t.size(); ++i) {
    seen.try_emplace(t.vehicle_id[i], false);
    if (first.contains(t.vehicle_id[i])) continue;
    if (std::isfinite(t.length_m[i]) && std::isfinite(t.width_m[i]) && t.width_m[i] > 0 && t.length_m[i] > 0)
      first.emplace(t.vehicle_id[i],
                    VehicleDimensions{t.vehicle_id[i], t.vehicle_class[i], t.length_m[i], t.width_m[i]});
  }
  out.vehicles_without_estimate = seen.size() - first.size();
  std::map<ClassId, std::array<std::vector<double>, 3>> per;
  std::array<std::vector<double>, 3> all;
  for (const auto& [id, v] : first) {
    out.vehicles.push_back(v);
    for (auto* bucket : {&per[v.cls], &all})
      (*bucket)[0].push_back(v.length_m), (*bucket)[1].push_back(v.width_m), (*bucket)[2].push_back(v.ratio());
  }
  for (const auto& [c, b] : per) out.classes.push_back({c, summarize(b[0]), summarize(b[1]), summarize(b[2])});
  out.all = {-1, summarize(all[0]), summarize(all[1]), summarize(all[2])};
  if (out.vehicles.empty()) out.status = Status::empty_input;
  return out;
}

}  // namespace geotrack::metrics
