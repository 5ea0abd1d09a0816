// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the Pascal VOC reader (io/voc.hpp, pugixml). Invariants: only
/// geotrack::Error leaves it, naming the file; every box read is finite and not inverted; every
/// score is finite.
#include "fuzz_support.hpp"
#include "geotrack/io/voc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_voc.xml", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    for (const bool difficult : {false, true}) {
      const io::LabeledImage im = io::read_voc_file(path, {.skip_difficult = difficult});
      GEOTRACK_FUZZ_CHECK(std::isfinite(im.width) && std::isfinite(im.height), "");
      for (const auto& d : im.boxes) {
        GEOTRACK_FUZZ_CHECK(std::isfinite(d.box.cx) && std::isfinite(d.box.cy) && std::isfinite(d.box.w) &&
                                std::isfinite(d.box.h) && std::isfinite(d.score),
                            "a non-finite box was accepted");
        GEOTRACK_FUZZ_CHECK(d.box.w >= 0 && d.box.h >= 0, "an inverted box was accepted");
      }
    }
  });
}
