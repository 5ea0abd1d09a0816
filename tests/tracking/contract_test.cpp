// SPDX-License-Identifier: MIT
/// @file Contract suites of the tracking concepts, run over every shipped policy: the
/// camera-motion policies (finite warps, identity where they have nothing to go on, reset) and
/// the trackers (unique live IDs, finite boxes, detection indices in range, empty frames, reset),
/// a user GMC policy included.
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <set>

#include "geotrack/core/rng.hpp"
#include "geotrack/tracking.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

/// A textured 8-bit image shifted by (dx, dy) px (for the optical-flow policy).
cv::Mat textured(double dx, double dy) {
  static const cv::Mat base = [] {
    cv::Mat m(360, 480, CV_8UC3);
    cv::RNG rng(5);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(m, m, {7, 7}, 2.0);
    return m;
  }();
  cv::Mat out;
  const cv::Mat t = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(base, out, t, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

/// Per policy: how to build it, the input of frame k for a camera panning 3 px per frame, and
/// the pan it should then report (0 for policies that cannot know).
template <class G>
struct GmcCase;
template <>
struct GmcCase<tracking::NoGmc> {
  static tracking::NoGmc make() { return {}; }
  static tracking::NoGmc::Input input(int) { return {}; }
  static constexpr double kPan = 0;
};
template <>
struct GmcCase<tracking::ExternalWarps> {
  static tracking::ExternalWarps make() {
    std::map<FrameIndex, tracking::Affine2> w;
    for (int k = 1; k < 10; ++k) {
      w[k] = tracking::identity_warp();
      w[k](0, 2) = 3;
    }
    return tracking::ExternalWarps(w);
  }
  static FrameIndex input(int k) { return k; }
  static constexpr double kPan = 3;
};
template <>
struct GmcCase<tracking::RegistrarGmc> {
  static tracking::RegistrarGmc make() { return {}; }
  static Homography input(int k) {
    Homography h = Homography::Identity();
    h(0, 2) = -3.0 * k;  // ref_from_cur of a camera moving 3 px per frame
    return h;
  }
  static constexpr double kPan = 3;
};
template <>
struct GmcCase<tracking::SparseOptFlowGmc> {
  static tracking::SparseOptFlowGmc make() { return tracking::SparseOptFlowGmc(); }
  static cv::Mat input(int k) { return textured(3.0 * k, 0); }
  static constexpr double kPan = 3;
};

}  // namespace

TEST_CASE_TEMPLATE_DEFINE("tracking: CameraMotion contract", G, gmc_contract) {
  static_assert(tracking::CameraMotion<G>);
  G g = GmcCase<G>::make();
  // The first frame has no predecessor: identity.
  const tracking::Affine2 first = g.estimate(GmcCase<G>::input(0));
  CHECK(first.isApprox(tracking::identity_warp(), 1e-9));
  for (int k = 1; k < 5; ++k) {
    const tracking::Affine2 w = g.estimate(GmcCase<G>::input(k));
    REQUIRE(w.allFinite());
    CHECK(w(0, 2) == doctest::Approx(GmcCase<G>::kPan).epsilon(0.05));
    CHECK(std::abs(w(1, 2)) < 0.2);
    CHECK(w.leftCols<2>().isApprox(Eigen::Matrix2d::Identity(), 1e-2));
  }
  g.reset();  // forgets the previous frame: identity again
  CHECK(g.estimate(GmcCase<G>::input(0)).isApprox(tracking::identity_warp(), 1e-9));
}
TEST_CASE_TEMPLATE_INVOKE(gmc_contract, tracking::NoGmc, tracking::ExternalWarps, tracking::RegistrarGmc,
                          tracking::SparseOptFlowGmc);

namespace {
/// A user GMC policy (tracking::CameraMotion): a constant pan, nothing to read from the input.
struct ConstantPan {
  struct Input {};
  [[nodiscard]] tracking::Affine2 estimate(const Input&) const {
    tracking::Affine2 a = tracking::identity_warp();
    a(0, 2) = 1.0;
    return a;
  }
  void reset() {}
};
template <class T>
T make_tracker() {
  if constexpr (std::is_same_v<typename T::Gmc, tracking::ExternalWarps>)
    return T({}, GmcCase<tracking::ExternalWarps>::make());
  else
    return T();
}
/// The tracker's GMC input for frame k (nullptr: no compensation).
template <class T>
const typename T::Input* input_for(int k, typename T::Input& storage) {
  if constexpr (std::is_same_v<typename T::Input, FrameIndex>) {
    storage = k;
    return &storage;
  } else if constexpr (std::is_same_v<typename T::Input, ConstantPan::Input>) {
    return &storage;
  } else {
    (void)k;
    return nullptr;
  }
}
}  // namespace

TEST_CASE_TEMPLATE_DEFINE("tracking: Tracker contract", T, tracker_contract) {
  static_assert(tracking::Tracker<T>);
  T t = make_tracker<T>();
  Rng rng(17);
  std::vector<Eigen::Vector2d> pos(40);
  for (auto& p : pos) p = {rng.uniform(50, 1850), rng.uniform(50, 1030)};
  typename T::Input storage{};
  std::set<TrackId> all_ids;
  for (int k = 0; k < 120; ++k) {
    Detections dets;
    for (std::size_t i = 0; i < pos.size(); ++i) {
      pos[i] += Eigen::Vector2d(rng.uniform(-2, 2), rng.uniform(-2, 2));
      if (rng.uniform01() < 0.1) continue;  // missed detections
      dets.push_back({Box{pos[i].x(), pos[i].y(), 30.0 + static_cast<double>(i % 7), 15.0 + static_cast<double>(i % 5)},
                      static_cast<ClassId>(i % 3), rng.uniform(0.05, 1.0)});
    }
    if (k % 17 == 5) dets.clear();  // an empty frame now and then
    const auto rows = t.update(dets, input_for<T>(k, storage));
    std::set<TrackId> live;
    for (const auto& r : rows) {
      REQUIRE(r.id >= 1);
      REQUIRE(live.insert(r.id).second);  // an ID appears once per frame
      REQUIRE(r.box.is_valid());          // finite, positive size
      REQUIRE(r.det_index < dets.size());
      all_ids.insert(r.id);
    }
  }
  CHECK(all_ids.size() >= 30);
  CHECK(all_ids.size() < 120);  // tracks persist: not one ID per detection
  // The explicit-warp overload and reset.
  tracking::Affine2 w = tracking::identity_warp();
  w(0, 2) = 2;
  const Detections one{{Box{500, 500, 40, 20}, 0, 0.9}};
  (void)t.update(one, w);
  t.reset();
  const auto rows = t.update(one, input_for<T>(0, storage));
  REQUIRE(rows.size() == 1);
  CHECK(rows[0].id == 1);  // IDs restart
}
TEST_CASE_TEMPLATE_INVOKE(tracker_contract, tracking::BotSort<>, tracking::BotSort<tracking::ExternalWarps>,
                          tracking::BotSort<ConstantPan>, tracking::ByteTrack, tracking::OcSort,
                          tracking::DeepOcSort<tracking::ExternalWarps>,
                          tracking::DeepOcSort<ConstantPan, tracking::EmbeddingTable>, tracking::FastTracker<>,
                          tracking::FastTracker<ConstantPan>, tracking::TrackTrack<>,
                          tracking::TrackTrack<tracking::ExternalWarps>);
