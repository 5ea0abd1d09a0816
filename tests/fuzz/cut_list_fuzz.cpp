// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the cut list (wrangling/clips.hpp, `geotrack cut`). Invariants: starts are
/// 1-based, ends are -1 or not before the start, rotations are finite.
#include "fuzz_support.hpp"
#include "geotrack/wrangling/clips.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_cuts.csv", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    for (const auto& c : wrangling::read_cut_list(path)) {
      GEOTRACK_FUZZ_CHECK(c.start >= 1, std::to_string(c.start));
      GEOTRACK_FUZZ_CHECK(c.end == -1 || c.end >= c.start, std::to_string(c.end));
      GEOTRACK_FUZZ_CHECK(std::isfinite(c.rotation_deg), "a non-finite rotation was accepted");
    }
  });
}
