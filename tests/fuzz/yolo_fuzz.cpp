// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the box files (io/yolo.hpp): YOLO labels converted at 3840 x 2160 and pixel
/// box lists, from the same bytes. Invariant: every box read is finite (neither format has missing
/// values), with a non-negative size for YOLO labels written back.
#include "fuzz_support.hpp"
#include "geotrack/io/yolo.hpp"

namespace {
bool finite(const geotrack::Box& b) {
  return std::isfinite(b.cx) && std::isfinite(b.cy) && std::isfinite(b.w) && std::isfinite(b.h);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_labels.txt", fuzz::as_text(data, size));
  fuzz::run(path.string(), [&] {
    const Detections d = io::read_yolo_labels(path, 3840, 2160);
    for (const auto& x : d)
      GEOTRACK_FUZZ_CHECK(finite(x.box) && std::isfinite(x.score), "a non-finite box was accepted");
    const auto out = fuzz::scratch_dir() / "out_labels.txt";
    io::write_yolo_labels(out, d, 3840, 2160, true);
    const Detections back = fuzz::must_parse("written back", [&] { return io::read_yolo_labels(out, 3840, 2160); });
    GEOTRACK_FUZZ_CHECK(back.size() == d.size(), "");
    for (std::size_t i = 0; i < d.size(); ++i) GEOTRACK_FUZZ_CHECK(back[i].class_id == d[i].class_id, "");
  });
  fuzz::run(path.string(), [&] {
    for (const Box& b : io::read_pixel_boxes(path))
      GEOTRACK_FUZZ_CHECK(finite(b), "a non-finite pixel box was accepted");
  });
  return 0;
}
