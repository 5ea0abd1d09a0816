// SPDX-License-Identifier: MIT
/// @file Parity with the reference algorithm on real images: the three Songdo scenes warped by
/// known homographies; geotrack's PaperRegistrar must give the same keypoints, matches and
/// homography as the OpenCV calls in the reference order (stabilo's, written out
/// below), and a corner error < 1 px on >= 95 % of the warps. Also the
/// Oxford graffiti pair with SIFT against its ground truth.
///
/// Warps per scene: 4 by default; GEOTRACK_REGISTRATION_WARPS=N runs N (the note's numbers use 30).
#include <doctest/doctest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "geotrack/registration.hpp"
#include "registration_scenes.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

/// The reference's per-frame feature extraction, step by step (stabilisation.md §1 steps 1-4).
struct RefFeatures {
  std::vector<cv::Point2f> pts;  ///< keypoints / ratio
  cv::Mat desc;
};

RefFeatures reference_detect(const cv::Mat& bgr, const std::vector<Box>& boxes, int k) {
  const double ratio = 0.5, margin = 0.15;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Mat mask(grey.size(), CV_8UC1, cv::Scalar(255));
  for (const Box& b : boxes) {
    const double w = b.w * (1 + margin), h = b.h * (1 + margin);
    const int x1 = static_cast<int>(b.cx - w / 2), x2 = static_cast<int>(b.cx + w / 2);  // Python int()
    const int y1 = static_cast<int>(b.cy - h / 2), y2 = static_cast<int>(b.cy + h / 2);
    const int r0 = std::max(0, y1), r1 = std::min(grey.rows, y2), c0 = std::max(0, x1), c1 = std::min(grey.cols, x2);
    if (r0 < r1 && c0 < c1) mask(cv::Range(r0, r1), cv::Range(c0, c1)).setTo(0);
  }
  cv::Mat g, m;
  cv::resize(grey, g, cv::Size(), ratio, ratio, cv::INTER_LINEAR);
  cv::resize(mask, m, cv::Size(), ratio, ratio, cv::INTER_LINEAR);
  std::vector<cv::KeyPoint> kps;
  RefFeatures out;
  cv::ORB::create(k)->detectAndCompute(g, m, kps, out.desc);
  for (const auto& kp : kps)
    out.pts.emplace_back(static_cast<float>(static_cast<double>(kp.pt.x) / ratio),
                         static_cast<float>(static_cast<double>(kp.pt.y) / ratio));
  return out;
}

struct RefResult {
  std::vector<std::pair<int, int>> matches;  ///< (query = reference, train = current)
  cv::Mat h;
};

RefResult reference_register(const RefFeatures& ref, const RefFeatures& cur) {
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_HAMMING).knnMatch(ref.desc, cur.desc, knn, 2);
  RefResult r;
  std::vector<cv::Point2f> src, dst;
  for (const auto& mn : knn) {
    if (mn.size() < 2) continue;
    if (static_cast<double>(mn[0].distance) < 0.9 * static_cast<double>(mn[1].distance)) {
      r.matches.emplace_back(mn[0].queryIdx, mn[0].trainIdx);
      src.push_back(cur.pts[static_cast<std::size_t>(mn[0].trainIdx)]);
      dst.push_back(ref.pts[static_cast<std::size_t>(mn[0].queryIdx)]);
    }
  }
  cv::Mat inliers;
  if (src.size() >= 4) r.h = cv::findHomography(src, dst, cv::USAC_MAGSAC, 2.0, inliers, 5000, 0.999999);
  return r;
}

int warps_per_scene() {
  if (const char* e = std::getenv("GEOTRACK_REGISTRATION_WARPS"); e && *e) return std::max(1, std::atoi(e));
  return 4;
}

}  // namespace

TEST_CASE("paper registrar is identical to the reference OpenCV sequence on warped Songdo scenes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto dir = test::data_path("songdo-scenes");
  const int n = warps_per_scene();
  Rng rng(0);
  int total = 0, below_1px = 0, identical = 0;
  std::vector<double> errors;
  double max_rel = 0;
  for (const std::string& name : test::songdo_scene_names()) {
    const test::Scene scene = test::load_scene(dir, name);
    REQUIRE(!scene.image.empty());
    registration::PaperRegistrar reg;
    const auto ref_rep = reg.set_reference(scene.image, scene.boxes);
    REQUIRE(ref_rep.status == Status::ok);
    const RefFeatures ref = reference_detect(scene.image, scene.boxes, 4000);
    // Same reference keypoints and descriptors.
    const auto& rf = reg.reference()->features;
    REQUIRE(rf.size() == ref.pts.size());
    for (std::size_t i = 0; i < ref.pts.size(); ++i) {
      CHECK(rf.keypoints[i].pt.x == ref.pts[i].x);
      CHECK(rf.keypoints[i].pt.y == ref.pts[i].y);
    }
    CHECK(cv::norm(rf.descriptors, ref.desc, cv::NORM_HAMMING) == 0);

    for (int t = 0; t < n; ++t) {
      const Homography h = test::random_homography(rng, scene.image.cols, scene.image.rows);
      const test::Warp w = test::make_warp(scene, h);
      registration::RegistrationTrace trace;
      const auto rep = reg.register_frame(w.image, w.boxes, &trace);
      const RefFeatures cur = reference_detect(w.image, w.boxes, 2000);
      const RefResult expect = reference_register(ref, cur);
      INFO("scene " << name << " warp " << t);
      REQUIRE(trace.current.size() == cur.pts.size());
      bool same_kp = true;
      for (std::size_t i = 0; i < cur.pts.size(); ++i) same_kp = same_kp && trace.current.keypoints[i].pt == cur.pts[i];
      CHECK(same_kp);
      REQUIRE(trace.matches.size() == expect.matches.size());
      bool same_matches = true;
      for (std::size_t i = 0; i < expect.matches.size(); ++i)
        same_matches = same_matches && trace.matches[i].query == expect.matches[i].first &&
                       trace.matches[i].train == expect.matches[i].second;
      CHECK(same_matches);
      REQUIRE(rep.status == Status::ok);
      REQUIRE(!expect.h.empty());
      double rel = 0;
      bool bit_identical = true;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const double a = rep.estimate(i, j), b = expect.h.at<double>(i, j);
          bit_identical = bit_identical && a == b;
          rel = std::max(rel, std::abs(a - b) / std::max(std::abs(b), 1e-300));
        }
      max_rel = std::max(max_rel, rel);
      identical += bit_identical;
      CHECK(rel <= 1e-9);
      const double e = metrics::mean_corner_error(h, rep.ref_from_cur, scene.image.cols, scene.image.rows);
      errors.push_back(e);
      ++total;
      below_1px += e < 1.0;
    }
  }
  std::sort(errors.begin(), errors.end());
  std::printf(
      "songdo parity: %d warps, %d bit-identical, max relative difference %.3g; corner error < 1 px: %d "
      "(%.1f %%), median %.3f px, max %.3f px\n",
      total, identical, max_rel, below_1px, 100.0 * below_1px / total, errors[errors.size() / 2], errors.back());
  CHECK(identical == total);
  CHECK(below_1px >= 0.95 * total);
}

TEST_CASE("SIFT registers the Oxford graffiti pair within 2 px of the ground truth") {
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  GEOTRACK_REQUIRE_FILE(dir + "graf1.png");
  GEOTRACK_REQUIRE_FILE(dir + "graf3.png");
  GEOTRACK_REQUIRE_FILE(dir + "H1to3p.xml");
  const cv::Mat g1 = cv::imread(dir + "graf1.png"), g3 = cv::imread(dir + "graf3.png");
  cv::Mat gt;
  cv::FileStorage(dir + "H1to3p.xml", cv::FileStorage::READ).getFirstTopLevelNode() >> gt;
  REQUIRE(gt.rows == 3);
  gt.convertTo(gt, CV_64F);
  Homography cur_from_ref;  // graf3 <- graf1
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cur_from_ref(i, j) = gt.at<double>(i, j);

  registration::RegistrarOptions o;
  o.downsample = 1.0;  // 800 x 640 images: no downscaling
  o.use_masks = false;
  registration::Registrar<features::Sift, matching::BruteForceMatcher, robust::OpenCvFitter> reg(o);
  CHECK(reg.set_reference(g1, {}).status == Status::ok);
  const auto rep = reg.register_frame(g3, {});
  REQUIRE(rep.status == Status::ok);
  const double e = metrics::mean_corner_error(cur_from_ref, rep.ref_from_cur, g1.cols, g1.rows);
  std::printf("graf1/graf3 SIFT: %zu/%zu keypoints, %zu matches, %zu inliers, mean corner error %.3f px\n",
              rep.keypoints_ref, rep.keypoints_cur, rep.good_matches, rep.inliers, e);
  CHECK(e < 2.0);
}
