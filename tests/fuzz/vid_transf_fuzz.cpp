// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the `_vid_transf.txt` reader (io/transforms.hpp). Invariants: the frames are
/// non-negative and unique; the file written back (`%.16g`) reads back with the same frames and
/// values to the format's 16 significant digits; every homography maps a 4K frame's boxes either
/// to finite boxes or to a `degenerate` status (core/homography.hpp).
#include "fuzz_support.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/io/transforms.hpp"

namespace {
bool close16(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return a == b || std::abs(a - b) <= 1e-15 * std::max(std::abs(a), std::abs(b)) * 10;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_vid_transf.txt", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const io::FrameHomographies hs = io::read_vid_transf(path);
    const auto out = fuzz::scratch_dir() / "out_vid_transf.txt";
    io::write_vid_transf(out, hs);
    const io::FrameHomographies back = fuzz::must_parse("written back", [&] { return io::read_vid_transf(out); });
    GEOTRACK_FUZZ_CHECK(back.size() == hs.size(), "");
    for (const auto& [k, h] : hs) {
      GEOTRACK_FUZZ_CHECK(k >= 0, std::to_string(k));
      const auto it = back.find(k);
      GEOTRACK_FUZZ_CHECK(it != back.end(), std::to_string(k));
      for (int i = 0; i < 9; ++i)
        GEOTRACK_FUZZ_CHECK(close16(h(i / 3, i % 3), it->second(i / 3, i % 3)),
                            format_g(h(i / 3, i % 3), 17) + " vs " + format_g(it->second(i / 3, i % 3), 17));
      for (const Box& b : {Box{1920, 1080, 3840, 2160}, Box{10, 10, 4, 3}, Box{3000, 2000, 90, 40}}) {
        const MappedBox m = map_box(h, b);
        if (m)
          GEOTRACK_FUZZ_CHECK(std::isfinite(m.box.cx) && std::isfinite(m.box.cy) && std::isfinite(m.box.w) &&
                                  std::isfinite(m.box.h) && m.box.w >= 0 && m.box.h >= 0,
                              "map_box returned ok with a non-finite box");
      }
    }
  });
}
