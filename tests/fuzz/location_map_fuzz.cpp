// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the location map (`{"A": [lat, lon], ...}`, examples/geotrack/
/// wrangling_common.hpp, `geotrack cut --locations`) and of the nearest-location naming of clips.
/// Invariants: only geotrack::Error leaves the reader; every location read is finite; the nearest
/// location of a position is one of them.
#include "fuzz_support.hpp"
#include "wrangling_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_locations.json", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const auto locs = cli::read_location_map(path);
    for (const auto& l : locs)
      GEOTRACK_FUZZ_CHECK(std::isfinite(l.lat_deg) && std::isfinite(l.lon_deg),
                          "a non-finite location was accepted: " + l.label);
    const auto* n = wrangling::nearest_location(locs, 37.39, 126.66);
    GEOTRACK_FUZZ_CHECK((n == nullptr) == locs.empty(), "no nearest location among " + std::to_string(locs.size()));
  });
}
