// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the dataset aggregation (io/aggregate.hpp, `geotrack aggregate`): the input
/// holds two per-video CSVs separated by a `----` line. Invariants: one id offset per input, the
/// merged CSV has its header and one line per row counted.
#include <algorithm>

#include "fuzz_support.hpp"
#include "geotrack/io/aggregate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto parts = fuzz::split_parts(fuzz::as_text(data, size), 2);
  std::vector<io::AggregateInput> in;
  for (std::size_t i = 0; i < parts.size(); ++i)
    in.push_back(
        {fuzz::write_scratch("in_agg" + std::to_string(i) + ".csv", parts[i]), static_cast<std::int64_t>(i + 1)});
  return fuzz::run(fuzz::scratch_dir().string(), [&] {
    const io::AggregateResult r = io::aggregate_csvs(in);
    GEOTRACK_FUZZ_CHECK(r.id_offsets.size() == in.size(), "");
    GEOTRACK_FUZZ_CHECK(static_cast<std::size_t>(std::count(r.csv.begin(), r.csv.end(), '\n')) == r.rows + 1, "");
  });
}
