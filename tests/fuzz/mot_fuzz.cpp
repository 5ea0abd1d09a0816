// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the MOTChallenge reader (io/mot.hpp), its grouping by frame and the
/// CLEAR-MOT / identity evaluation of the file against itself (`geotrack mot-eval`). Invariants:
/// frames are 0-based and non-negative; the grouping keeps every row.
#include "fuzz_support.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/metrics/mot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_mot.txt", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const io::MotTable t = io::read_mot(path);
    std::size_t n = 0;
    for (const auto& [k, dets] : io::detections_by_frame(t)) {
      GEOTRACK_FUZZ_CHECK(k >= 0, std::to_string(k));
      n += dets.size();
    }
    GEOTRACK_FUZZ_CHECK(n == t.size(), "");
    // The evaluation's own errors (an id repeated in a frame) name no file: mot-eval adds them.
    fuzz::run("", [&] { (void)metrics::evaluate_mot(t, t); });
  });
}
