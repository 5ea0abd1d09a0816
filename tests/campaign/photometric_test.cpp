// SPDX-License-Identifier: MIT
/// @file Tests of the strip-wise photometric change (campaign/photometric.hpp): byte equality with
/// the plain OpenCV chain on the Songdo scenes for drawn trials (k = 1, 3, 5), on random images of
/// odd sizes, on every path, with reused scratch and output, in place, and against
/// cv::GaussianBlur directly.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cstring>
#include <filesystem>
#include <vector>

#include "geotrack/campaign/distortion.hpp"
#include "geotrack/campaign/photometric.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::campaign;

namespace {

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int y = 0; y < a.rows; ++y)
    if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize()) != 0) return false;
  return true;
}

std::vector<PhotometricPath> paths() {
  std::vector<PhotometricPath> p{PhotometricPath::portable};
  if (is_supported(PhotometricPath::avx512)) p.push_back(PhotometricPath::avx512);
  return p;
}

}  // namespace

TEST_CASE("the strips equal the OpenCV chain on the three Songdo scenes for drawn trials with k = 1 / 3 / 5") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const char* names[] = {"00003.jpg", "00972.jpg", "03936.jpg"};
  PhotometricScratch scratch;  // one scratch and one output reused across every trial
  cv::Mat out;
  std::array<int, 6> kernels{};
  int trials = 0;
  for (const char* name : names) {
    const cv::Mat img =
        cv::imread(test::data_path(std::filesystem::path("songdo-scenes") / name).string(), cv::IMREAD_COLOR);
    REQUIRE_FALSE(img.empty());
    Rng rng(42);
    for (int t = 0; t < 21; ++t) {
      DistortionDraw d = draw_distortion(rng, img.cols, img.rows);
      if (t < 3) d.blur_draw = 2 * t;  // every kernel on every scene, whatever the draws
      const cv::Mat want = campaign::detail::apply_photometric_reference(img, photometric_change(d));
      const auto path = paths()[static_cast<std::size_t>(t) % paths().size()];
      scratch.options.path = path;
      scratch.options.hsv = t % 4 == 3 ? HsvMode::opencv : t % 4 == 1 ? HsvMode::own : HsvMode::automatic;
      const PhotometricStatus st = apply_photometric_into(img, d, out, scratch);
      INFO(name, " trial ", t, " k ", d.blur_kernel(), " path ", static_cast<int>(path));
      CHECK(st == PhotometricStatus::strips);
      CHECK(same_bytes(out, want));
      ++kernels[static_cast<std::size_t>(d.blur_kernel())];
      ++trials;
    }
  }
  CHECK(trials == 63);
  CHECK(kernels[1] > 0);
  CHECK(kernels[3] > 0);
  CHECK(kernels[5] > 0);
  CHECK(scratch.fallbacks == 0);
  MESSAGE("trials with k = 1 / 3 / 5: ", kernels[1], " / ", kernels[3], " / ", kernels[5]);
}

TEST_CASE("the strips equal the OpenCV chain on random images of odd sizes on every path and strip height") {
  cv::RNG cvrng(12345);
  Rng rng(7);
  PhotometricScratch scratch;
  const int sizes[][2] = {{1, 1},  {1, 7},   {7, 1},    {2, 3},     {3, 2},    {5, 5},
                          {17, 9}, {63, 31}, {129, 67}, {331, 197}, {1001, 45}};
  for (const auto& sz : sizes) {
    cv::Mat img(sz[1], sz[0], CV_8UC3);
    cvrng.fill(img, cv::RNG::UNIFORM, 0, 256);
    for (int k : {1, 3, 5}) {
      for (int strip : {1, 3, 16}) {
        for (const PhotometricPath path : paths()) {
          for (const HsvMode hsv : {HsvMode::own, HsvMode::opencv}) {
            DistortionDraw d = draw_distortion(rng, img.cols, img.rows);
            const PhotometricChange p{d.brightness, d.saturation, k, d.fog};
            scratch.options = {.strip_rows = strip, .path = path, .hsv = hsv};
            cv::Mat out;
            INFO(sz[0], " x ", sz[1], " k ", k, " strip ", strip, " path ", static_cast<int>(path), " hsv ",
                 static_cast<int>(hsv));
            CHECK(apply_photometric_into(img, p, out, scratch) == PhotometricStatus::strips);
            CHECK(same_bytes(out, campaign::detail::apply_photometric_reference(img, p)));
          }
        }
      }
    }
  }
  CHECK(scratch.fallbacks == 0);
}

TEST_CASE("the blur equals cv::GaussianBlur on random odd-sized images for k = 3 and 5 (identity colour stages)") {
  cv::RNG cvrng(99);
  PhotometricScratch scratch;
  for (int i = 0; i < 12; ++i) {
    const int w = 2 * cvrng.uniform(0, 200) + 1, h = 2 * cvrng.uniform(0, 120) + 1;
    cv::Mat img(h, w, CV_8UC3);
    cvrng.fill(img, cv::RNG::UNIFORM, 0, 256);
    // the HSV round trip is not the identity, so blur its output on both sides
    cv::Mat hsv, rt;
    cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
    cv::cvtColor(hsv, rt, cv::COLOR_HSV2BGR);
    for (int k : {3, 5}) {
      for (const PhotometricPath path : paths()) {
        scratch.options.path = path;
        cv::Mat want, out;
        cv::GaussianBlur(rt, want, cv::Size(k, k), 0);
        INFO(w, " x ", h, " k ", k);
        CHECK(apply_photometric_into(img, {.blur_kernel = k}, out, scratch) == PhotometricStatus::strips);
        CHECK(same_bytes(out, want));
      }
    }
  }
}

TEST_CASE(
    "apply_photometric and in-place calls and views give the reference bytes and other kernels fall back and bad input "
    "throws") {
  cv::RNG cvrng(5);
  cv::Mat big(90, 130, CV_8UC3);
  cvrng.fill(big, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat view = big(cv::Rect(3, 5, 101, 77));  // not continuous
  const PhotometricChange p{.brightness = 1.2, .saturation = 0.97, .blur_kernel = 5, .fog = 0.05};
  const cv::Mat want = campaign::detail::apply_photometric_reference(view, p);
  PhotometricScratch scratch;
  cv::Mat out;
  CHECK(apply_photometric_into(view, p, out, scratch) == PhotometricStatus::strips);
  CHECK(same_bytes(out, want));
  cv::Mat inplace = view.clone();
  CHECK(apply_photometric_into(inplace, p, inplace, scratch) == PhotometricStatus::strips);
  CHECK(same_bytes(inplace, want));
  const DistortionDraw d{.brightness = 0.8, .saturation = 1.04, .blur_draw = 3, .fog = 0.09};
  CHECK(same_bytes(apply_photometric(view, d),
                   campaign::detail::apply_photometric_reference(view, photometric_change(d))));
  // a 7 x 7 kernel (blur_draw_max > 5) takes the reference chain, with its status
  const PhotometricChange p7{.brightness = 1.0, .saturation = 1.0, .blur_kernel = 7, .fog = 0.0};
  CHECK(apply_photometric_into(view, p7, out, scratch) == PhotometricStatus::reference_fallback);
  CHECK(same_bytes(out, campaign::detail::apply_photometric_reference(view, p7)));
  CHECK(scratch.fallbacks == 1);
  CHECK_THROWS_AS((void)apply_photometric_into(cv::Mat(2, 2, CV_8UC1), p, out, scratch), Error);
  CHECK_THROWS_AS((void)apply_photometric_into(cv::Mat(), p, out, scratch), Error);
  scratch.options.strip_rows = 0;
  CHECK_THROWS_AS((void)apply_photometric_into(view, p, out, scratch), Error);
}

TEST_CASE("the tables are OpenCV's own values for every input") {
  PhotometricScratch s;
  for (const double alpha : {0.75, 0.9687936056313462, 1.0, 1.2223344585247919, 1.25}) {
    REQUIRE(campaign::detail::probe_table(
        [&](const cv::Mat& in, cv::Mat& o) { cv::convertScaleAbs(in, o, alpha, 0.0); }, s.brightness_lut, s));
    cv::Mat all(1, 256, CV_8UC1), o;
    for (int v = 0; v < 256; ++v) all.at<std::uint8_t>(0, v) = static_cast<std::uint8_t>(v);
    cv::convertScaleAbs(all, o, alpha, 0.0);
    for (int v = 0; v < 256; ++v) CHECK(s.brightness_lut[static_cast<std::size_t>(v)] == o.at<std::uint8_t>(0, v));
  }
}

TEST_CASE("geotrack's BGR2HSV and HSV2BGR equal cv::cvtColor on all 2^24 BGR and all 180 x 256 x 256 HSV inputs") {
  for (const PhotometricPath path : paths()) {
    INFO("path ", static_cast<int>(path));
    CHECK(campaign::detail::own_hsv_verified(path == PhotometricPath::avx512));  // verify_own_hsv, once per process
  }
  // OpenCV's HSV2BGR runs a vector prefix of each row and scalar code after it (different bytes):
  // the probe finds the prefix, a multiple of the block
  const int block = campaign::detail::hsv2bgr_vector_end(4096);
  CHECK(block == 4096);
  const int ve = campaign::detail::hsv2bgr_vector_end(3839);
  CHECK(ve > 0);
  CHECK(ve < 3839);
  CHECK(campaign::detail::hsv2bgr_vector_end(3839 - ve) == 0);
  MESSAGE("HSV2BGR vector prefix of a 3839 px row: ", ve, " px");
}
