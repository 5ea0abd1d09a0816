// SPDX-License-Identifier: MIT
/// @file The tracking concepts accept the shipped policies and a minimal user policy, and reject
/// types that do not conform.
#include "geotrack/tracking.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
/// A minimal user camera-motion policy: a constant pan per frame, input = nothing useful.
struct ConstantPan {
  struct Input {};
  double dx = 0;
  [[nodiscard]] tracking::Affine2 estimate(const Input&) const {
    tracking::Affine2 a = tracking::identity_warp();
    a(0, 2) = dx;
    return a;
  }
  void reset() {}
};
}  // namespace

static_assert(tracking::MotionModel<tracking::KalmanXywh>);
static_assert(tracking::MotionModel<tracking::KalmanXyah>);
static_assert(!tracking::MotionModel<int>);
static_assert(tracking::CameraMotion<tracking::NoGmc>);
static_assert(tracking::CameraMotion<tracking::ExternalWarps>);
static_assert(tracking::CameraMotion<tracking::RegistrarGmc>);
static_assert(tracking::CameraMotion<ConstantPan>);
static_assert(!tracking::CameraMotion<tracking::KalmanXywh>);
static_assert(tracking::Tracker<tracking::BotSort<>>);
static_assert(tracking::Tracker<tracking::BotSort<ConstantPan>>);
static_assert(tracking::Tracker<tracking::ByteTrack>);
static_assert(!tracking::Tracker<tracking::NoGmc>);
static_assert(tracking::CameraMotion<tracking::SparseOptFlowGmc>);

TEST_CASE("concepts: a user GMC policy drives the tracker") {
  tracking::BotSort<ConstantPan> t({}, ConstantPan{5.0});
  const ConstantPan::Input in;
  (void)t.update(Detections{{Box{100, 100, 40, 20}, 0, 0.9}}, &in);
  const auto r = t.update(Detections{{Box{105, 100, 40, 20}, 0, 0.9}}, &in);
  REQUIRE(r.size() == 1);
  CHECK(r[0].id == 1);
  CHECK(r[0].box.cx == doctest::Approx(105).epsilon(1e-3));
}
