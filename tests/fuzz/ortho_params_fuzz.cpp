// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the orthophoto parameter files (geo/ortho_params.hpp): the affine text file
/// and the centre file, read from the same bytes, then combined the way `geotrack georeference`
/// does for the centre-file source. Invariant: every parameter read is finite.
#include "fuzz_support.hpp"
#include "geotrack/geo/ortho_params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_ortho.txt", fuzz::as_text(data, size));
  std::optional<geo::OrthoAffine> affine;
  fuzz::run(path.string(), [&] {
    const geo::OrthoAffine a = geo::read_ortho_text(path);
    for (double v : {a.lng0, a.lat0, a.dlng, a.dlat, a.skew_x, a.skew_y})
      GEOTRACK_FUZZ_CHECK(std::isfinite(v), "a non-finite orthophoto parameter was accepted");
    affine = a;
  });
  fuzz::run(path.string(), [&] {
    const Vec2 c = geo::read_ortho_center(path);
    GEOTRACK_FUZZ_CHECK(c.allFinite(), "a non-finite centre was accepted");
    const auto a =
        geo::affine_from_center(affine.value_or(geo::OrthoAffine{126.6, 37.4, 1e-6, -1e-6, 0, 0}), c, 15000, 7500);
    (void)a.lat_lon({100, 200});
  });
  return 0;
}
