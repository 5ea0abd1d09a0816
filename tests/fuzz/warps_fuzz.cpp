// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the per-frame warp files (io/mot.hpp, `frame a00 .. a12`). Invariant: the
/// warps written back (`%.9g`) read back with the same frames and the values to 9 digits.
#include "fuzz_support.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/io/mot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_warps.txt", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const auto w = io::read_warps(path);
    const auto out = fuzz::scratch_dir() / "out_warps.txt";
    io::write_warps(out, w);
    const auto back = fuzz::must_parse("written back", [&] { return io::read_warps(out); });
    GEOTRACK_FUZZ_CHECK(back.size() == w.size(), "");
    for (const auto& [k, a] : w) {
      GEOTRACK_FUZZ_CHECK(k >= 0 && back.count(k), std::to_string(k));
      for (int i = 0; i < 6; ++i) {
        const double x = a(i / 3, i % 3), y = back.at(k)(i / 3, i % 3);
        GEOTRACK_FUZZ_CHECK(fuzz::same(x, y) || std::abs(x - y) <= 1e-8 * std::abs(x),
                            format_g(x, 17) + " vs " + format_g(y, 17));
      }
    }
  });
}
