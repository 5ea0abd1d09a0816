// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the GeoTIFF tag reader (geo/geotiff.hpp) and the affine derived from the
/// tags (geo/ortho.hpp), as `geotrack georeference --ortho-format metadata-tif` uses them.
/// Invariants: only geotrack::Error leaves the reader, naming the file.
#include "fuzz_support.hpp"
#include "geotrack/geo/geotiff.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in.tif", fuzz::as_text(data, size));
  geo::GeoTiffTags tags;
  bool ok = false;
  fuzz::run(path.string(), [&] {
    tags = geo::read_geotiff_tags(path);
    ok = true;
  });
  if (ok) {
    fuzz::run("", [&] {
      for (const bool shift : {false, true}) (void)geo::affine_from_geotiff(tags, shift).lat_lon({10, 20});
    });
  }
  return 0;
}
