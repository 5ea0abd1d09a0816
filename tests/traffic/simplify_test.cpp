// SPDX-License-Identifier: MIT
/// @file Display simplification of trajectories (traffic/simplify.hpp): the error bound checked by
/// brute force on synthetic and real (geo-trax sample) trajectories, timing kept at stops, gaps.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <map>

#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/traffic/simplify.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

/// Largest SED of the dropped points with respect to the kept ones (brute force).
double worst_sed(const std::vector<double>& t, const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<std::size_t>& kept) {
  double worst = 0;
  for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
    const std::size_t a = kept[k], b = kept[k + 1];
    for (std::size_t i = a + 1; i < b; ++i) {
      const double u = t[b] > t[a] ? (t[i] - t[a]) / (t[b] - t[a]) : 0.0;
      worst = std::max(worst, std::hypot(x[i] - x[a] - u * (x[b] - x[a]), y[i] - y[a] - u * (y[b] - y[a])));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("simplify_trajectory: constant velocity keeps the two ends and the bound holds everywhere") {
  std::vector<double> t, x, y;
  for (int i = 0; i < 300; ++i) t.push_back(i / 29.97), x.push_back(3.0 * i), y.push_back(-1.5 * i + 7);
  const auto k = traffic::simplify_trajectory(t, x, y, 0.5);
  CHECK(k == std::vector<std::size_t>{0, 299});
  // a wavy path: the bound holds and far fewer points are kept
  for (int i = 0; i < 300; ++i) y[static_cast<std::size_t>(i)] = 40 * std::sin(i / 25.0);
  for (const double tol : {0.1, 0.5, 2.0}) {
    const auto kw = traffic::simplify_trajectory(t, x, y, tol);
    CHECK(kw.front() == 0);
    CHECK(kw.back() == 299);
    CHECK(worst_sed(t, x, y, kw) <= tol + 1e-12);
    CHECK(kw.size() < 150);
  }
}

TEST_CASE("simplify_trajectory: a stop keeps its start and end so positions stay right in time") {
  // drive 100 frames, stand 100 frames, drive 100 frames along x: a straight path, but the
  // shape-only Douglas-Peucker would keep 2 points and misplace the vehicle by up to 150 px in time.
  std::vector<double> t, x, y;
  double p = 0;
  for (int i = 0; i < 300; ++i) {
    if (i < 100 || i >= 200) p += 3;
    t.push_back(i), x.push_back(p), y.push_back(0);
  }
  const auto k = traffic::simplify_trajectory(t, x, y, 0.5);
  CHECK(k.size() == 4);
  CHECK(worst_sed(t, x, y, k) <= 0.5);
  CHECK(std::find(k.begin(), k.end(), 99) != k.end());  // the first frame at the stop position
  CHECK(std::find(k.begin(), k.end(), 199) != k.end());
}

TEST_CASE("simplify: non-finite points are kept and split the runs - empty and single inputs") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> t{0, 1, 2, 3, 4, 5, 6}, v{nan, 1, 2, 3, nan, 5, 6};
  const auto k = traffic::simplify_series(t, v, 0.01);
  CHECK(k == std::vector<std::size_t>{0, 1, 3, 4, 5, 6});
  CHECK(traffic::simplify_series(std::vector<double>{}, std::vector<double>{}, 1).empty());
  CHECK(traffic::simplify_series(std::vector<double>{0}, std::vector<double>{2}, 1) == std::vector<std::size_t>{0});
  const std::vector<std::vector<std::size_t>> sets{{0, 4, 9}, {0, 2, 9}, {}};
  CHECK(traffic::union_indices(sets) == std::vector<std::size_t>{0, 2, 4, 9});
}

TEST_CASE("simplify: the geo-trax sample's trajectories and speeds within their bounds (real data)") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.csv");
  const auto d = io::read_dataset(test::data_path("geotrax-U/results-full/U_video_cut.csv"));
  std::map<TrackId, std::vector<std::size_t>> rows;
  for (std::size_t i = 0; i < d.size(); ++i) rows[d.vehicle_id[i]].push_back(i);
  std::size_t total = 0, kept = 0;
  double worst_v = 0;
  for (const auto& [id, r] : rows) {
    std::vector<double> t, x, y, v;
    for (const auto i : r)
      t.push_back(static_cast<double>(d.frame[i])), x.push_back(d.ortho_x[i]), y.push_back(d.ortho_y[i]),
          v.push_back(d.speed_kmh[i]);
    const auto k = traffic::simplify_trajectory(t, x, y, 1.0);
    CHECK(worst_sed(t, x, y, k) <= 1.0 + 1e-9);
    const auto kv = traffic::simplify_series(t, v, 0.5);
    for (std::size_t j = 0; j + 1 < kv.size(); ++j)
      for (std::size_t i = kv[j] + 1; i < kv[j + 1]; ++i) {
        const double u = (t[i] - t[kv[j]]) / (t[kv[j + 1]] - t[kv[j]]);
        worst_v = std::max(worst_v, std::abs(v[i] - v[kv[j]] - u * (v[kv[j + 1]] - v[kv[j]])));
      }
    total += r.size(), kept += k.size();
  }
  CHECK(worst_v <= 0.5 + 1e-9);
  MESSAGE("kept " << kept << " of " << total << " positions at 1 px");
  CHECK(kept * 3 < total);  // the sample's 19 787 rows shrink by more than 3x
}
