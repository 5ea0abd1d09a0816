// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the dataset CSV reader (io/dataset_csv.hpp) and of the header-driven CSV
/// table (core/csv_table.hpp) on the same bytes. Invariant: the table written back (rounded like
/// np.round, printed like repr) and read again is stable: the second and third generations are
/// equal column for column.
#include "fuzz_support.hpp"
#include "geotrack/core/csv_table.hpp"
#include "geotrack/io/dataset_csv.hpp"

namespace {
void check_same(const geotrack::traffic::DatasetTable& a, const geotrack::traffic::DatasetTable& b) {
  using geotrack::fuzz::same;
  GEOTRACK_FUZZ_CHECK(a.size() == b.size(), "");
  GEOTRACK_FUZZ_CHECK(
      a.has_timestamp == b.has_timestamp && a.has_road == b.has_road && a.has_interpolated == b.has_interpolated, "");
  GEOTRACK_FUZZ_CHECK(
      same(a.vehicle_id, b.vehicle_id) && same(a.frame, b.frame) && same(a.vehicle_class, b.vehicle_class), "");
  GEOTRACK_FUZZ_CHECK(same(a.timestamp, b.timestamp) && same(a.road_section, b.road_section) && same(a.lane, b.lane),
                      "");
  GEOTRACK_FUZZ_CHECK(same(a.visibility, b.visibility) && same(a.interpolated, b.interpolated), "");
  GEOTRACK_FUZZ_CHECK(same(a.ortho_x, b.ortho_x) && same(a.ortho_y, b.ortho_y) && same(a.local_x, b.local_x), "");
  GEOTRACK_FUZZ_CHECK(same(a.local_y, b.local_y) && same(a.latitude, b.latitude) && same(a.longitude, b.longitude), "");
  GEOTRACK_FUZZ_CHECK(same(a.length_m, b.length_m) && same(a.width_m, b.width_m), "");
  GEOTRACK_FUZZ_CHECK(same(a.speed_kmh, b.speed_kmh) && same(a.accel_mps2, b.accel_mps2), "");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_dataset.csv", fuzz::as_text(data, size));
  fuzz::run(path.string(), [&] {
    const traffic::DatasetTable t1 = io::read_dataset(path);
    const auto out = fuzz::scratch_dir() / "out_dataset.csv";
    io::write_dataset(out, t1);
    const auto t2 = fuzz::must_parse("written back", [&] { return io::read_dataset(out); });
    io::write_dataset(out, t2);
    const auto t3 = fuzz::must_parse("written twice", [&] { return io::read_dataset(out); });
    check_same(t2, t3);
  });
  fuzz::run(path.string(), [&] {
    const io::CsvTable t(path);
    for (const auto& name : t.header()) {
      if (name.empty()) continue;
      fuzz::run(path.string(), [&] { (void)t.numbers(name); });
      fuzz::run(path.string(), [&] { (void)t.integers(name); });
    }
  });
  return 0;
}
