// SPDX-License-Identifier: MIT
/// @file Must-not-compile snippet (tests/pipeline/compile_fail_test.cpp): a Pipeline whose detector
/// is not an ObjectDetector. With -DGEOTRACK_POSITIVE_CONTROL it uses a valid detector and compiles.
#include "geotrack/detection/replay.hpp"
#include "geotrack/pipeline/pipeline.hpp"
#include "geotrack/tracking/tracker.hpp"

using Tracker = geotrack::tracking::ByteTrack;
struct Registrar {  // a minimal FrameRegistrar (the real ones pull in all of OpenCV's features2d)
  geotrack::registration::RegistrationReport set_reference(const cv::Mat&, std::span<const geotrack::Box>) {
    return {};
  }
  geotrack::registration::RegistrationReport register_frame(const cv::Mat&, std::span<const geotrack::Box>) {
    return {};
  }
};
/// Looks like a detector but takes the wrong argument: a file name instead of a frame.
struct NotADetector {
  geotrack::Detections detect(const std::string& file, geotrack::FrameIndex k);
};

#ifdef GEOTRACK_POSITIVE_CONTROL
using D = geotrack::detection::ReplayDetector;
#else
using D = NotADetector;
#endif

int main() {
  geotrack::pipeline::Pipeline<D, Tracker, Registrar>* p = nullptr;
  return p == nullptr ? 0 : 1;
}
