// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the COCO JSON readers (io/coco.hpp): the bytes read as a data set and as a
/// results file against that data set (`geotrack det-eval --format coco`). Invariants: only
/// geotrack::Error leaves the readers (no nlohmann exception), and every box read is finite.
#include "fuzz_support.hpp"
#include "geotrack/io/coco.hpp"

namespace {
void check_boxes(const geotrack::io::DetectionSet& s) {
  for (const auto& [name, im] : s.images)
    for (const auto& d : im.boxes)
      GEOTRACK_FUZZ_CHECK(std::isfinite(d.box.cx) && std::isfinite(d.box.cy) && std::isfinite(d.box.w) &&
                              std::isfinite(d.box.h) && std::isfinite(d.score),
                          "a non-finite box was accepted in image " + name);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_coco.json", fuzz::as_text(data, size));
  for (const bool zero_based : {false, true}) {
    fuzz::run(path.string(), [&] {
      const io::CocoOptions opt{.zero_based_categories = zero_based};
      const io::CocoDataset ds = io::read_coco_dataset(path, opt);
      check_boxes(ds.set);
      check_boxes(io::read_coco_results(path, ds, opt));
    });
  }
  return 0;
}
