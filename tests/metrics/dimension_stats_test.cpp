// SPDX-License-Identifier: MIT
/// @file Per-class dimension statistics (metrics/dimension_stats.hpp): hand-computed values on a
/// constructed table, and the geo-trax sample's published CSV against pandas/NumPy values
/// computed independently (pandas 1.5.3 `groupby().first()`, `std()`, `np.percentile`).
#include <doctest/doctest.h>

#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/metrics/dimension_stats.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
traffic::DatasetTable vehicles(const std::vector<std::tuple<TrackId, ClassId, double, double>>& v, int rows_each) {
  traffic::DatasetTable t;
  for (const auto& [id, c, l, w] : v)
    for (int k = 0; k < rows_each; ++k) {
      t.vehicle_id.push_back(id), t.frame.push_back(k), t.ortho_x.push_back(0), t.ortho_y.push_back(0);
      t.local_x.push_back(0), t.local_y.push_back(0), t.latitude.push_back(0), t.longitude.push_back(0);
      t.length_m.push_back(l), t.width_m.push_back(w), t.vehicle_class.push_back(c);
      t.speed_kmh.push_back(0), t.accel_mps2.push_back(0), t.visibility.push_back(1);
    }
  return t;
}
}  // namespace

TEST_CASE("dimension stats: one value per vehicle and class (hand-computed)") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto t =
      vehicles({{1, 0, 4.0, 2.0}, {2, 0, 5.0, 2.0}, {3, 0, 6.0, 2.0}, {4, 1, 12.0, 2.5}, {5, 0, nan, nan}}, 3);
  const auto s = metrics::dimension_stats(t);
  CHECK(s.status == Status::ok);
  CHECK(s.vehicles.size() == 4);  // rows repeat the estimate: counted once
  CHECK(s.vehicles_without_estimate == 1);
  REQUIRE(s.classes.size() == 2);
  const auto& car = s.classes[0];
  CHECK(car.cls == 0);
  CHECK(car.length_m.count == 3);
  CHECK(car.length_m.mean == doctest::Approx(5.0));
  CHECK(car.length_m.sd == doctest::Approx(1.0));  // ddof 1
  CHECK(car.ratio.median == doctest::Approx(2.5));
  CHECK(car.ratio.q25 == doctest::Approx(2.25));  // NumPy linear: 2 + 0.5 * (2.5 - 2)
  CHECK(car.ratio.min == doctest::Approx(2.0));
  CHECK(car.ratio.max == doctest::Approx(3.0));
  CHECK(s.classes[1].ratio.count == 1);
  CHECK(s.classes[1].ratio.mean == doctest::Approx(4.8));
  CHECK(std::isnan(s.classes[1].ratio.sd));  // one vehicle: no sample sd
  CHECK(s.all.length_m.count == 4);
  CHECK(metrics::dimension_stats(traffic::DatasetTable{}).status == Status::empty_input);
}

TEST_CASE("dimension stats: the geo-trax sample's CSV matches pandas") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.csv");
  const auto t = io::read_dataset(test::data_path("geotrax-U/results-full/U_video_cut.csv"));
  const auto s = metrics::dimension_stats(t);
  CHECK(s.vehicles.size() == 140);
  CHECK(s.vehicles_without_estimate == 4);
  REQUIRE(s.classes.size() == 4);
  const std::size_t counts[4] = {127, 2, 10, 1};
  const double mean_ratio[4] = {2.237428378267236, 4.112760942760943, 2.810538565315798, 2.4210526315789473};
  const double sd_ratio[3] = {0.08744610315276963, 0.3213645566483511, 0.9388499991321321};
  const double q25_ratio[4] = {2.1917848206839032, 3.9991414141414134, 2.3970475300954748, 2.4210526315789473};
  const double median_len[4] = {4.98, 12.28, 5.365, 2.76};
  for (int c = 0; c < 4; ++c) {
    const auto& k = s.classes[static_cast<std::size_t>(c)];
    CAPTURE(c);
    CHECK(k.cls == c);
    CHECK(k.ratio.count == counts[c]);
    CHECK(k.ratio.mean == doctest::Approx(mean_ratio[c]).epsilon(1e-12));
    if (c < 3) CHECK(k.ratio.sd == doctest::Approx(sd_ratio[c]).epsilon(1e-12));
    CHECK(k.ratio.q25 == doctest::Approx(q25_ratio[c]).epsilon(1e-12));
    CHECK(k.length_m.median == doctest::Approx(median_len[c]).epsilon(1e-12));
  }
  CHECK(s.classes[0].width_m.sd == doctest::Approx(0.10912687073200866).epsilon(1e-12));
}
