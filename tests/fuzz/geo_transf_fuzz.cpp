// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the `_geo_transf.txt` reader (io/transforms.hpp) and of the master-frame
/// homography cache (io/homography_cache.hpp). Invariants: a homography read is finite (the format
/// has no missing values), and one written back (`%.20g`) reads back bit for bit.
#include "fuzz_support.hpp"
#include "geotrack/io/homography_cache.hpp"
#include "geotrack/io/transforms.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_geo_transf.txt", fuzz::as_text(data, size));
  fuzz::run(path.string(), [&] {
    const Homography h = io::read_geo_transf(path);
    GEOTRACK_FUZZ_CHECK(h.allFinite(), "a homography with a non-finite value was accepted");
    const auto out = fuzz::scratch_dir() / "out_geo_transf.txt";
    io::write_geo_transf(out, h);
    const Homography back = fuzz::must_parse("written back", [&] { return io::read_geo_transf(out); });
    for (int i = 0; i < 9; ++i) GEOTRACK_FUZZ_CHECK(fuzz::same(h(i / 3, i % 3), back(i / 3, i % 3), true), "");
  });
  fuzz::run(path.string(), [&] {
    const auto c = io::read_homography_cache(path);
    GEOTRACK_FUZZ_CHECK(c.has_value(), "");
    GEOTRACK_FUZZ_CHECK(c->matrix.allFinite(), "a cached homography with a non-finite value was accepted");
    const auto out = fuzz::scratch_dir() / "out_cache.txt";
    io::write_homography_cache(out, *c);
    const auto back = fuzz::must_parse("cache written back", [&] { return io::read_homography_cache(out); });
    GEOTRACK_FUZZ_CHECK(back && back->key == c->key && back->stats == c->stats, "");
    for (int i = 0; i < 9; ++i)
      GEOTRACK_FUZZ_CHECK(fuzz::same(c->matrix(i / 3, i % 3), back->matrix(i / 3, i % 3), true), "");
  });
  return 0;
}
