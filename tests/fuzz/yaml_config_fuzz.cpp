// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the YAML configuration loader of every subcommand (examples/geotrack/
/// pipeline_config.hpp). Invariants: only geotrack::Error leaves the loader (no yaml-cpp
/// exception), naming the file; the options and smoothers built from a configuration that loads
/// validate with an Error at most; it prints (`geotrack config --print`) to YAML that loads back
/// and prints the same.
#include "fuzz_support.hpp"
#include "geotrack/app/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_config.yaml", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const app::PipelineConfig c = app::load_pipeline_config(path);
    // What georeference builds from it: the post-processing options and the smoothers.
    fuzz::run("", [&] {
      (void)app::postprocess_options(c, 3840, 2160, 29.97);
      (void)traffic::smoothing::Gaussian({.sigma = c.georef.kernel_size});
      (void)traffic::smoothing::SavitzkyGolay({.window = app::savgol_window(c), .order = 2});
    });
    const std::string printed = app::to_yaml(c);
    const auto again = fuzz::scratch_dir() / "out_config.yaml";
    {
      std::ofstream o(again, std::ios::binary);
      o << printed;
    }
    const app::PipelineConfig c2 =
        fuzz::must_parse("printed configuration", [&] { return app::load_pipeline_config(again); });
    GEOTRACK_FUZZ_CHECK(app::to_yaml(c2) == printed, printed + "\n-- printed again --\n" + app::to_yaml(c2));
  });
}
