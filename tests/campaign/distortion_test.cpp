// SPDX-License-Identifier: MIT
/// @file Tests of the campaign's distortion generator: draws and their order for a fixed seed
/// (stabilo-optimize's order), the homography's composition, the photometric details
/// that decide bit-exactness, and the warped, clipped boxes.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

#include "geotrack/campaign/distortion.hpp"

using namespace geotrack;
using namespace geotrack::campaign;

TEST_CASE("the first three trials with seed 0 on a 3840 x 2160 scene draw the reference values") {
  Rng rng(0);
  struct Row {
    double tx, ty, angle, s, p1, p2, br, sat;
    int b;
    double fog;
  };
  const Row want[3] = {
      {37.48877101618541, 92.961806272885212, 3.0829012821493151, 1.0044883182996898, -7.6345200661095299e-06,
       1.4589411306665619e-05, 0.9687936056313462, 1.0391773000782081, 0, 0.027265629458011323},
      {-17.153189897203333, 134.85689083101306, -0.60068482874828, 0.98927847961008297, 3.3607876353737759e-05,
       -1.6260383958273165e-05, 1.0740859360255985, 0.98682415398405476, 0, 0.097861834223276406},
      {229.75377731844378, -16.64091550673345, 8.4158752885936643, 0.96182744258689334, 1.3992102132752387e-05,
       -3.5664671259095362e-05, 1.2223344585247919, 1.0021848321750071, 4, 0.047360041934665746}};
  for (const Row& w : want) {
    const DistortionDraw d = draw_distortion(rng, 3840, 2160);
    CHECK(d.tx == doctest::Approx(w.tx).epsilon(1e-14));
    CHECK(d.ty == doctest::Approx(w.ty).epsilon(1e-14));
    CHECK(d.angle_deg == doctest::Approx(w.angle).epsilon(1e-14));
    CHECK(d.scale == doctest::Approx(w.s).epsilon(1e-15));
    CHECK(d.p1 == doctest::Approx(w.p1).epsilon(1e-12));
    CHECK(d.p2 == doctest::Approx(w.p2).epsilon(1e-12));
    CHECK(d.brightness == doctest::Approx(w.br).epsilon(1e-15));
    CHECK(d.saturation == doctest::Approx(w.sat).epsilon(1e-15));
    CHECK(d.blur_draw == w.b);
    CHECK(d.fog == doctest::Approx(w.fog).epsilon(1e-14));
  }
  CHECK(DistortionDraw{.blur_draw = 0}.blur_kernel() == 1);
  CHECK(DistortionDraw{.blur_draw = 1}.blur_kernel() == 1);
  CHECK(DistortionDraw{.blur_draw = 2}.blur_kernel() == 3);
  CHECK(DistortionDraw{.blur_draw = 3}.blur_kernel() == 3);
  CHECK(DistortionDraw{.blur_draw = 4}.blur_kernel() == 5);
}

TEST_CASE("the stream continues across trials and the ranges are options") {
  Rng a(7), b(7);
  (void)draw_distortion(a, 100, 50);
  const DistortionDraw second = draw_distortion(a, 100, 50);
  // the same stream consumed by hand: 8 uniforms, randint(0, 5), the fog uniform
  for (int i = 0; i < 8; ++i) (void)b.uniform01();
  (void)b.randint(0, 5);
  (void)b.uniform01();
  CHECK(second.tx == b.uniform(-10, 10));
  DistortionOptions none{.translation_frac = 0,
                         .max_angle_deg = 0,
                         .scale_min = 1,
                         .scale_max = 1,
                         .max_perspective = 0,
                         .brightness_min = 1,
                         .brightness_max = 1,
                         .saturation_min = 1,
                         .saturation_max = 1,
                         .blur_draw_max = 1,
                         .fog_max = 0};
  Rng c(3);
  const DistortionDraw d = draw_distortion(c, 640, 480, none);
  CHECK(d.tx == 0);
  CHECK(d.angle_deg == 0);
  CHECK(d.blur_kernel() == 1);
  CHECK(true_homography(d, 640, 480).isApprox(Homography::Identity(), 1e-15));
  CHECK_THROWS_AS(validate(DistortionOptions{.scale_min = 1.1, .scale_max = 1.0}), Error);
  CHECK_THROWS_AS(validate(DistortionOptions{.fog_max = 2}), Error);
}

TEST_CASE("the true homography is T R S P with the rotation about the image centre") {
  DistortionDraw d{.tx = 10, .ty = -5, .angle_deg = 30, .scale = 1.02, .p1 = 1e-5, .p2 = -2e-5};
  const Homography h = true_homography(d, 200, 100);
  const double a = 30 * std::numbers::pi / 180, c = std::cos(a), s = std::sin(a);
  Homography t = Homography::Identity(), r = Homography::Identity(), sc = Homography::Identity(),
             p = Homography::Identity();
  t(0, 2) = 10, t(1, 2) = -5;
  // OpenCV's positive angle turns counter-clockwise on screen: [c s; -s c] about the centre
  r(0, 0) = c, r(0, 1) = s, r(1, 0) = -s, r(1, 1) = c;
  r(0, 2) = (1 - c) * 100 - s * 50;
  r(1, 2) = s * 100 + (1 - c) * 50;
  sc(0, 0) = sc(1, 1) = 1.02;
  p(2, 0) = 1e-5, p(2, 1) = -2e-5;
  CHECK(h.isApprox(t * r * sc * p, 1e-12));
  CHECK(h(2, 2) == 1.0);
}

TEST_CASE("photometric distortions: rounding brightness and truncated saturation") {
  cv::Mat img(2, 2, CV_8UC3, cv::Scalar(100, 150, 200));
  // brightness 1.005: convertScaleAbs rounds 100.5 -> 100 (even), 150.75 -> 151, 201 -> 201
  DistortionDraw d{.brightness = 1.005, .saturation = 1.0, .blur_draw = 0, .fog = 0};
  cv::Mat out = apply_photometric(img, d);
  cv::Mat want;
  cv::convertScaleAbs(img, want, 1.005, 0);
  cv::Mat hsv;
  cv::cvtColor(want, hsv, cv::COLOR_BGR2HSV);
  cv::cvtColor(hsv, want, cv::COLOR_HSV2BGR);
  CHECK(cv::norm(out, want, cv::NORM_INF) == 0);
  // saturation: S * factor is truncated: S = 127 (approx) * 1.0079 -> floor, never rounded up
  cv::Mat grey_blue(1, 1, CV_8UC3, cv::Scalar(200, 100, 100));
  cv::Mat hsv1;
  cv::cvtColor(grey_blue, hsv1, cv::COLOR_BGR2HSV);
  const int s0 = hsv1.at<cv::Vec3b>(0, 0)[1];
  const double f = (s0 + 0.9) / s0;  // s0 * f = s0 + 0.9 -> truncated to s0
  cv::Mat same = apply_photometric(grey_blue, {.brightness = 1, .saturation = f, .blur_draw = 0, .fog = 0});
  cv::Mat ref;
  cv::cvtColor(hsv1, ref, cv::COLOR_HSV2BGR);
  CHECK(cv::norm(same, ref, cv::NORM_INF) == 0);
  // fog 1 turns everything white; blur leaves a constant image unchanged
  cv::Mat white = apply_photometric(img, {.brightness = 1, .saturation = 1, .blur_draw = 4, .fog = 1.0});
  CHECK(cv::countNonZero(white.reshape(1) != 255) == 0);
  CHECK_THROWS_AS((void)apply_photometric(cv::Mat(2, 2, CV_8UC1), d), Error);
  // blur: 2 * (b // 2) + 1; the skipped 1 x 1 kernel equals OpenCV's result
  cv::Mat noise(16, 16, CV_8UC3);
  cv::randu(noise, 0, 256);
  for (int b : {0, 1, 2, 4}) {
    // apply_photometric blurs after the HSV round trip; rebuild that order here
    cv::Mat rt;
    cv::cvtColor(noise, rt, cv::COLOR_BGR2HSV);
    cv::cvtColor(rt, rt, cv::COLOR_HSV2BGR);
    cv::Mat blurred;
    cv::GaussianBlur(rt, blurred, cv::Size(2 * (b / 2) + 1, 2 * (b / 2) + 1), 0);
    const cv::Mat got = apply_photometric(noise, {.brightness = 1, .saturation = 1, .blur_draw = b, .fog = 0});
    CHECK_MESSAGE(cv::norm(got, blurred, cv::NORM_INF) == 0, "b = ", b);
  }
  // saturation against a per-pixel double computation on random S values
  cv::Mat hsv_r;
  cv::cvtColor(noise, hsv_r, cv::COLOR_BGR2HSV);
  cv::Mat hsv_w = hsv_r.clone();
  for (int y = 0; y < hsv_w.rows; ++y)
    for (int x = 0; x < hsv_w.cols; ++x) {
      auto& px = hsv_w.at<cv::Vec3b>(y, x);
      px[1] = static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, px[1] * 1.0391773000782081)));
    }
  cv::Mat want_s;
  cv::cvtColor(hsv_w, want_s, cv::COLOR_HSV2BGR);
  const cv::Mat got_s =
      apply_photometric(noise, {.brightness = 1, .saturation = 1.0391773000782081, .blur_draw = 0, .fog = 0});
  CHECK(cv::norm(got_s, want_s, cv::NORM_INF) == 0);
}

TEST_CASE("warped boxes are the axis-aligned boxes of the mapped corners with centre and size clipped independently") {
  Homography h = Homography::Identity();
  h(0, 2) = 30;  // shift right by 30 px
  const std::vector<Box> boxes = {{50, 20, 10, 4}, {95, 20, 30, 4}, {-10, 20, 200, 8}};
  const auto out = warp_boxes(boxes, h, 100, 50);
  REQUIRE(out.size() == 3);
  CHECK(out[0] == Box{80, 20, 10, 4});
  CHECK(out[1] == Box{100, 20, 30, 4});  // centre 125 clipped to W, size kept: not an intersection
  CHECK(out[2] == Box{20, 20, 100, 8});  // size 200 clipped to W
  // rotation by 90 degrees about the box centre swaps width and height
  DistortionDraw r{.angle_deg = 90, .scale = 1};
  const auto rot = warp_boxes(std::vector<Box>{{50, 25, 20, 10}}, true_homography(r, 100, 50), 100, 50);
  CHECK(rot[0].w == doctest::Approx(10).epsilon(1e-9));
  CHECK(rot[0].h == doctest::Approx(20).epsilon(1e-9));
  CHECK(warp_boxes({}, h, 100, 50).empty());
}
