// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the road segmentation CSV (io/segmentation.hpp) and of the lane lookup the
/// dataset's Road_Section / Lane_Number columns come from. Invariant: every corner read is finite.
#include "fuzz_support.hpp"
#include "geotrack/io/segmentation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_segmentation.csv", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const traffic::RoadSegmentation seg = io::read_segmentation(path);
    for (const auto& l : seg.lanes) {
      GEOTRACK_FUZZ_CHECK(!l.section.empty(), "");
      for (const auto& c : l.corners) GEOTRACK_FUZZ_CHECK(c.allFinite(), "a non-finite corner was accepted");
    }
    for (const Vec2& p : {Vec2(0, 0), Vec2(6000, 2000), Vec2(-1, 1e9), Vec2(std::nan(""), 1)}) {
      const std::int64_t k = seg.find(p);
      GEOTRACK_FUZZ_CHECK(k >= -1 && k < static_cast<std::int64_t>(seg.lanes.size()), "");
    }
  });
}
