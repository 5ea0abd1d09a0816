// SPDX-License-Identifier: MIT
/// @file Tests of the campaign's one-pass warp + grey (campaign/warp_grey.hpp) against OpenCV 4.6
/// itself: BGR2GRAY on every colour, cvtColor(warpPerspective(...)) on the Songdo scenes' trials
/// and on odd-sized images with strong perspective (a horizon inside the image, maps wholly
/// outside), every path; the trial image the runner gives the registrars, and whole sweeps whose
/// per-trial results do not change with grey trial images.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include <random>

#include "geotrack/campaign.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::campaign;

namespace {

cv::Mat opencv_warp_grey(const cv::Mat& src, const Homography& h) {
  cv::Mat grey;
  cv::cvtColor(warp_image(src, h), grey, cv::COLOR_BGR2GRAY);
  return grey;
}

std::vector<WarpGreyPath> paths() {
  std::vector<WarpGreyPath> p{WarpGreyPath::portable, WarpGreyPath::opencv};
  if (is_supported(WarpGreyPath::avx512)) p.push_back(WarpGreyPath::avx512);
  return p;
}

/// Number of differing pixels (0 = byte-identical).
int differing(const cv::Mat& a, const cv::Mat& b) {
  REQUIRE(a.size() == b.size());
  REQUIRE(a.type() == b.type());
  cv::Mat ne;
  cv::compare(a, b, ne, cv::CMP_NE);
  return cv::countNonZero(ne);
}

}  // namespace

TEST_CASE("the grey conversion of the warp is OpenCV 4.6's BGR2GRAY on all 2^24 colours") {
  cv::Mat img(4096, 4096, CV_8UC3);
  for (std::size_t i = 0; i < (std::size_t{1} << 24); ++i) {
    img.data[3 * i] = static_cast<std::uint8_t>(i);
    img.data[3 * i + 1] = static_cast<std::uint8_t>(i >> 8);
    img.data[3 * i + 2] = static_cast<std::uint8_t>(i >> 16);
  }
  cv::Mat want;
  cv::cvtColor(img, want, cv::COLOR_BGR2GRAY);
  // The identity warp samples each pixel with weight 1024: the grey formula alone.
  for (const WarpGreyPath p : paths()) {
    CAPTURE(to_string(p));
    WarpGreyScratch s;
    cv::Mat got;
    warp_perspective_grey(img, Homography::Identity(), got, s, p);
    CHECK(differing(got, want) == 0);
  }
}

TEST_CASE("warp and grey in one pass equal cvtColor of warpPerspective on odd sizes and strong perspective") {
  std::mt19937 gen(7);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::vector<cv::Size> sizes{{1, 1}, {2, 3}, {37, 23}, {64, 16}, {129, 65}, {301, 199}};
  std::vector<Homography> hs;
  hs.push_back(Homography::Identity());
  Homography t = Homography::Identity();
  t(0, 2) = 3.3, t(1, 2) = -1.7;
  hs.push_back(t);
  Homography rot = Homography::Identity();
  rot(0, 0) = std::cos(0.3), rot(0, 1) = -std::sin(0.3), rot(1, 0) = std::sin(0.3), rot(1, 1) = std::cos(0.3);
  rot(0, 2) = 12.5;
  hs.push_back(rot);
  Homography persp = rot;
  persp(2, 0) = -0.013, persp(2, 1) = 0.004;  // the horizon (W = 0) crosses the image
  hs.push_back(persp);
  Homography away = Homography::Identity();
  away(0, 2) = 5000;  // the whole image maps outside: all 0
  hs.push_back(away);
  Homography shrink = Homography::Identity();
  shrink(0, 0) = 0.37, shrink(1, 1) = 2.9, shrink(2, 2) = 1.1;
  hs.push_back(shrink);
  for (const cv::Size sz : sizes) {
    cv::Mat img(sz, CV_8UC3);
    for (int i = 0; i < static_cast<int>(img.total() * 3); ++i) img.data[i] = static_cast<std::uint8_t>(byte(gen));
    for (std::size_t k = 0; k < hs.size(); ++k) {
      const cv::Mat want = opencv_warp_grey(img, hs[k]);
      for (const WarpGreyPath p : paths()) {
        CAPTURE(sz);
        CAPTURE(k);
        CAPTURE(to_string(p));
        WarpGreyScratch s;
        cv::Mat got;
        warp_perspective_grey(img, hs[k], got, s, p);
        CHECK(differing(got, want) == 0);
      }
    }
  }
}

TEST_CASE("warp and grey in one pass equal OpenCV on the campaign's trials of the Songdo scenes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto scenes = load_scenes(test::data_path("songdo-scenes"));
  REQUIRE(scenes.size() == 3);
  Rng rng(0);  // run 9's stream: 3 trials of each scene in turn
  TrialScratch colour, grey;
  for (const Scene& s : scenes)
    for (int t = 0; t < 3; ++t) {
      CAPTURE(s.name);
      CAPTURE(t);
      const DistortionDraw d = draw_distortion(rng, s.image.cols, s.image.rows);
      const cv::Mat& c = make_trial_image(s.image, d, TrialImage::colour, colour);
      cv::Mat want;
      cv::cvtColor(c, want, cv::COLOR_BGR2GRAY);
      CHECK(differing(make_trial_image(s.image, d, TrialImage::grey, grey), want) == 0);
      if (t == 0 && s.name == "00972.jpg") {  // the portable path once (it is ~3x slower)
        WarpGreyScratch ws;
        cv::Mat got;
        warp_perspective_grey(colour.distorted, true_homography(d, s.image.cols, s.image.rows), got, ws,
                              WarpGreyPath::portable);
        CHECK(differing(got, want) == 0);
      }
    }
}

TEST_CASE("warp and grey refuse what they cannot do") {
  WarpGreyScratch s;
  cv::Mat out;
  CHECK_THROWS_AS(warp_perspective_grey(cv::Mat(), Homography::Identity(), out, s), Error);
  CHECK_THROWS_AS(warp_perspective_grey(cv::Mat(4, 4, CV_8UC1), Homography::Identity(), out, s), Error);
  if (!is_supported(WarpGreyPath::avx512))
    CHECK_THROWS_AS(warp_perspective_grey(cv::Mat(4, 4, CV_8UC3), Homography::Identity(), out, s, WarpGreyPath::avx512),
                    Error);
}

TEST_CASE("a sweep with grey trial images gives every trial's result of the colour sweep") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  auto scenes = load_scenes(test::data_path("songdo-scenes"));
  REQUIRE(!scenes.empty());
  scenes.resize(1);
  const auto combos =
      expand_spec(Json::parse(R"({"N": [3], "seed": [0], "detector_name": ["orb"], "filter_ratio": [0.5, 0.9]})"));
  test::TempDir a, b;
  RunnerOptions oc{.threads = 2};
  RunnerOptions og{.threads = 2};
  og.trial_image = TrialImage::grey;
  const SweepReport rc = run_sweep(combos, scenes, opencv_registrar_factory(), a.path(), oc);
  const SweepReport rg = run_sweep(combos, scenes, opencv_registrar_factory(), b.path(), og);
  REQUIRE(rc.computed == 2);
  REQUIRE(rg.computed == 2);
  for (const char* file : {"0000001.json", "0000002.json"}) {
    CAPTURE(file);
    const auto ca = read_combination(a.path() / file), cb = read_combination(b.path() / file);
    REQUIRE(ca.scenes.size() == 1);
    REQUIRE(cb.scenes.size() == 1);
    CHECK(ca.scenes[0].mean_corner_error == cb.scenes[0].mean_corner_error);
    CHECK(ca.scenes[0].homography_error_norm == cb.scenes[0].homography_error_norm);
    CHECK(ca.scenes[0].mean_iou == cb.scenes[0].mean_iou);
    CHECK(ca.scenes[0].mean_corner_error.size() == 3);
  }
}
