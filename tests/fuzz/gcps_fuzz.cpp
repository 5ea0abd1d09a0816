// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the ground-control-point CSV (metrics/gcp.hpp, `geotrack gcp-error`) and of
/// the error statistics on it. Invariants: every GCP read is finite; the statistics are finite or
/// the status says why not.
#include "fuzz_support.hpp"
#include "geotrack/metrics/gcp.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_gcps.csv", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const auto gcps = metrics::read_gcps(path);
    Homography h;
    h << 2, 0.1, 30, -0.05, 2, 40, 1e-6, 0, 1;
    const auto e = metrics::gcp_error(h, gcps);
    if (e.status == Status::ok)
      GEOTRACK_FUZZ_CHECK(std::isfinite(e.mean_px) && std::isfinite(e.sd_px) && std::isfinite(e.max_px),
                          "gcp_error is ok with a non-finite statistic");
  });
}
