// SPDX-License-Identifier: MIT
/// @file A consumer of the standard policy sets: registers a shifted synthetic frame with the
/// fast registrar and a runtime-configured one, and tracks a box with BoT-SORT. Built twice: with
/// geotrack::instances (compiled in the library) and header-only (instantiated here).
#include <geotrack/registration/make_registrar.hpp>
#include <geotrack/registration/fast_registrar.hpp>
#include <geotrack/tracking/tracker.hpp>
#include <geotrack/version.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#if defined(GEOTRACK_EXPECT_INSTANCES) && !defined(GEOTRACK_INSTANCES)
#error "linking geotrack::instances defines GEOTRACK_INSTANCES"
#endif
#if !defined(GEOTRACK_EXPECT_INSTANCES) && defined(GEOTRACK_INSTANCES)
#error "the header-only consumer must not see GEOTRACK_INSTANCES"
#endif

int main() {
  using namespace geotrack;
  cv::Mat ref(480, 640, CV_8UC3), cur;
  cv::RNG rng(1);
  rng.fill(ref, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(ref, ref, {5, 5}, 1.5);
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 6, 0, 1, -4);
  cv::warpAffine(ref, cur, shift, ref.size());
  registration::FastRegistrar fast;
  auto configured = registration::make_registrar({});
  (void)fast.set_reference(ref, {});
  (void)configured.set_reference(ref, {});
  const auto a = fast.register_frame(cur, {});
  const auto b = configured.register_frame(cur, {});
  if (!a.ok() || !b.ok() || std::abs(a.ref_from_cur(0, 2) + 6) > 0.5 || std::abs(b.ref_from_cur(1, 2) - 4) > 0.5)
    return 1;
  tracking::BotSort<> tracker;
  (void)tracker.update(Detections{{Box{100, 100, 40, 20}, 0, 0.9}});
  if (tracker.update(Detections{{Box{103, 100, 40, 20}, 0, 0.9}}).size() != 1) return 2;
#ifdef GEOTRACK_INSTANCES
  std::printf("geotrack consumer ok (instances, version %s)\n", GEOTRACK_VERSION_STRING);
#else
  std::printf("geotrack consumer ok (header-only, version %s)\n", GEOTRACK_VERSION_STRING);
#endif
  return 0;
}
