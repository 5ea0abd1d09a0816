// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the homography files of `georegister --truth` and `gcp-error` (examples/
/// geotrack/georegister_common.hpp): OpenCV XML / YAML (cv::FileStorage) and the text format.
/// Invariant: only geotrack::Error leaves the reader (no cv::Exception), naming the file.
#include "fuzz_support.hpp"
#include "georegister_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  for (const char* name : {"in_h.xml", "in_h.yml", "in_h.txt"}) {
    const auto path = fuzz::write_scratch(name, fuzz::as_text(data, size));
    fuzz::run(path.string(), [&] { (void)cli::read_homography_any(path.string()); });
  }
  return 0;
}
