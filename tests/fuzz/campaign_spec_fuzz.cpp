// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the sweep specification (campaign/spec.hpp, `geotrack sweep --spec`).
/// Invariants: only geotrack::Error leaves the loader; runs are numbered 1..n; every expanded
/// combination's parameters are in their documented ranges.
#include "fuzz_support.hpp"
#include "geotrack/campaign/spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_spec.json", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const auto combos = campaign::load_spec(path, 2000);  // a small limit keeps each input fast
    for (std::size_t i = 0; i < combos.size(); ++i) {
      const auto& c = combos[i];
      GEOTRACK_FUZZ_CHECK(c.run == static_cast<int>(i) + 1, "");
      GEOTRACK_FUZZ_CHECK(c.trials >= 1 && c.reg.max_features >= 1 && c.reg.ransac_max_iter >= 1, "");
      GEOTRACK_FUZZ_CHECK(c.reg.downsample_ratio > 0 && c.reg.downsample_ratio <= 1, "");
      GEOTRACK_FUZZ_CHECK(c.reg.filter_ratio > 0 && c.reg.filter_ratio <= 1, "");
      GEOTRACK_FUZZ_CHECK(
          c.reg.ransac_confidence > 0 && c.reg.ransac_confidence < 1 && c.reg.ransac_epipolar_threshold > 0, "");
      (void)c.params.dump();
    }
  });
}
