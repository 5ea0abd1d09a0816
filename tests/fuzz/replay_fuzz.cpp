// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the replayed-detection readers (detection/replay.hpp, `geotrack extract
/// --detections`): a MOTChallenge file and a geo-trax track file from the same bytes, then the
/// detections of the frames they hold. Invariants: only geotrack::Error leaves them, naming the
/// file; every frame held returns its detections.
#include "fuzz_support.hpp"
#include "geotrack/detection/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_dets.txt", fuzz::as_text(data, size));
  const cv::Mat frame(8, 8, CV_8UC3, cv::Scalar::all(0));
  for (const bool mot : {true, false}) {
    fuzz::run(path.string(), [&] {
      auto r = mot ? detection::ReplayDetector::from_mot_file(path) : detection::ReplayDetector::from_track_file(path);
      std::size_t n = 0;
      for (FrameIndex k = -2; k < 64; ++k) n += r.detect(frame, k).size();
      (void)n;
    });
  }
  return 0;
}
