// SPDX-License-Identifier: MIT
/// @file StabilizationRunner: same output for 1 and N threads, failure policy in frame order; the
/// fast policy set (SIMD matcher + geotrack MAGSAC++) registers real warped scenes accurately.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include "geotrack/core/rng.hpp"
#include "geotrack/metrics/registration.hpp"
#include "geotrack/registration/fast_registrar.hpp"
#include "registration_scenes.hpp"
#include "test_support.hpp"

namespace gr = geotrack::registration;
using geotrack::Box;
using geotrack::Homography;
using geotrack::Status;

namespace {

struct Batch {
  cv::Mat ref;
  std::vector<Box> ref_boxes;
  std::vector<cv::Mat> frames;
  std::vector<std::vector<Box>> boxes;
  std::vector<Homography> truth;  ///< cur_from_ref
};

/// Half-size scene, 5 warps; frame 2 is blank (a failure) and frame 0 too (no history yet).
Batch make_batch() {
  Batch b;
  auto s = geotrack::test::load_scene(geotrack::test::data_path("songdo-scenes"), "00972");
  cv::resize(s.image, s.image, {}, 0.5, 0.5, cv::INTER_AREA);
  for (auto& x : s.boxes) x = {x.cx / 2, x.cy / 2, x.w / 2, x.h / 2};
  b.ref = s.image;
  b.ref_boxes = s.boxes;
  geotrack::Rng rng(3);
  for (int i = 0; i < 6; ++i) {
    const Homography h = geotrack::test::random_homography(rng, s.image.cols, s.image.rows, 0.5);
    auto w = geotrack::test::make_warp(s, h);
    if (i == 0 || i == 3) w.image = cv::Mat::zeros(s.image.size(), s.image.type());
    b.frames.push_back(w.image);
    b.boxes.push_back(w.boxes);
    b.truth.push_back(h);
  }
  return b;
}

template <class R>
std::vector<gr::RegistrationReport> run(const Batch& b, int threads) {
  gr::StabilizationRunner<R> runner({.threads = threads});
  (void)runner.set_reference(b.ref, b.ref_boxes);
  return runner.register_frames(b.frames, b.boxes);
}

}  // namespace

template <class R>
void check_runner() {
  const Batch b = make_batch();
  const auto one = run<R>(b, 1);
  const auto three = run<R>(b, 3);
  REQUIRE(one.size() == b.frames.size());
  REQUIRE(three.size() == b.frames.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    CAPTURE(i);
    CHECK(one[i].status == three[i].status);
    CHECK(one[i].ref_from_cur == three[i].ref_from_cur);
    CHECK(one[i].good_matches == three[i].good_matches);
    CHECK(one[i].inliers == three[i].inliers);
    CHECK(one[i].fallback == three[i].fallback);
  }
  // Failure policy in frame order: frame 0 fails with no history, frame 3 takes frame 2's estimate.
  CHECK(one[0].status != Status::ok);
  CHECK(one[0].fallback == gr::Fallback::unchanged);
  CHECK(one[3].status != Status::ok);
  CHECK(one[3].fallback == gr::Fallback::last_good);
  CHECK(one[3].ref_from_cur == one[2].estimate);
  const double w = b.ref.cols, h = b.ref.rows;
  for (const std::size_t i : {1u, 2u, 4u, 5u}) {
    CAPTURE(i);
    REQUIRE(one[i].ok());
    CHECK(geotrack::metrics::mean_corner_error(b.truth[i], one[i].ref_from_cur, w, h) < 1.0);
  }
}

TEST_CASE("registration: StabilizationRunner with the fast policies gives the same output for 1 and 3 threads") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  check_runner<gr::FastRegistrar>();
}

TEST_CASE("registration: StabilizationRunner with the OpenCV policies gives the same output for 1 and 3 threads") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  check_runner<gr::PaperRegistrar>();
}

TEST_CASE("registration: StabilizationRunner argument checks") {
  CHECK_THROWS_AS(gr::StabilizationRunner<gr::FastRegistrar>({.threads = 0}), geotrack::Error);
  gr::StabilizationRunner<gr::FastRegistrar> r({.threads = 2});
  const std::vector<cv::Mat> frames(2, cv::Mat::zeros(64, 64, CV_8UC3));
  const std::vector<std::vector<Box>> boxes(1);
  CHECK_THROWS_AS((void)r.register_frames(frames, boxes), geotrack::Error);
  CHECK_THROWS_AS((void)r.register_frames(frames), std::logic_error);  // no reference yet: asserted
}
