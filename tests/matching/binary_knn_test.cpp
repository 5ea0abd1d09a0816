// SPDX-License-Identifier: MIT
/// @file Contract tests of BinaryKnnMatcher against cv::BFMatcher(NORM_HAMMING) for every path.
#include <doctest/doctest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <random>
#include <vector>

#include "geotrack/matching/binary_knn.hpp"
#include "simd_paths.hpp"
#include "test_support.hpp"

using geotrack::matching::BinaryKnnMatcher;
using geotrack::matching::KnnMatches;
using geotrack::matching::SimdPath;

namespace {

/// Random binary descriptors; `bits_per_byte_mask` < 0xff makes many equal distances (ties).
cv::Mat random_descriptors(int rows, int cols, std::mt19937& rng, unsigned mask = 0xff) {
  cv::Mat m(rows, cols, CV_8U);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(byte(rng) & mask);
  return m;
}

/// Checks distances and indices against OpenCV's knnMatch(k = 2), including the tie order.
void check_against_opencv(const KnnMatches& ours, const cv::Mat& q, const cv::Mat& t) {
  cv::BFMatcher bf(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> cv_knn;
  bf.knnMatch(q, t, cv_knn, 2);
  REQUIRE(ours.size() == cv_knn.size());
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const auto& o = ours[i];
    const auto& c = cv_knn[i];
    CHECK(o.query == static_cast<int>(i));
    REQUIRE(c.size() >= 1);
    CHECK(o.best_distance == c[0].distance);
    CHECK(o.best == c[0].trainIdx);
    if (c.size() >= 2) {
      CHECK(o.second_distance == c[1].distance);
      CHECK(o.second == c[1].trainIdx);
    } else {
      CHECK(o.second == -1);
    }
  }
}

}  // namespace

TEST_CASE("binary_knn: random descriptors match OpenCV on every path and size") {
  std::mt19937 rng(12345);
  struct Shape {
    int nq, nt, cols;
    unsigned mask;
  };
  const std::vector<Shape> shapes = {{37, 53, 32, 0xff},  {64, 1, 32, 0xff},  {5, 2, 32, 0xff},  {100, 300, 32, 0x11},
                                     {41, 129, 64, 0xff}, {33, 77, 61, 0xff}, {20, 45, 8, 0x01}, {19, 30, 200, 0xff},
                                     {10, 8, 24, 0x03},   {3, 7, 32, 0x00}};
  for (const SimdPath path : geotrack::test::supported_paths<SimdPath>()) {
    for (const int tile : {1, 32}) {
      for (const int threads : {1, 3}) {
        BinaryKnnMatcher m({.path = path, .threads = threads, .tile_kib = tile});
        for (const Shape& s : shapes) {
          CAPTURE(to_string(path));
          CAPTURE(s.nq);
          CAPTURE(s.nt);
          CAPTURE(s.cols);
          CAPTURE(tile);
          CAPTURE(threads);
          const cv::Mat q = random_descriptors(s.nq, s.cols, rng, s.mask);
          const cv::Mat t = random_descriptors(s.nt, s.cols, rng, s.mask);
          check_against_opencv(m.knn2(q, t), q, t);
        }
      }
    }
  }
}

TEST_CASE("binary_knn: ties go to the lower train index") {
  // Every train descriptor equal: best = 0, second = 1 (OpenCV's batchDistance order).
  cv::Mat t(20, 32, CV_8U, cv::Scalar(0xAA));
  cv::Mat q(3, 32, CV_8U, cv::Scalar(0x0F));
  for (const SimdPath path : geotrack::test::supported_paths<SimdPath>()) {
    BinaryKnnMatcher m({.path = path});
    const auto r = m.knn2(q, t);
    for (const auto& k : r) {
      CHECK(k.best == 0);
      CHECK(k.second == 1);
      CHECK(k.best_distance == 128.0f);
      CHECK(k.second_distance == 128.0f);
    }
  }
}

TEST_CASE("binary_knn: empty inputs and bad descriptors") {
  BinaryKnnMatcher m;
  CHECK(m.knn2(cv::Mat(), cv::Mat(5, 32, CV_8U, cv::Scalar(1))).empty());
  const auto r = m.knn2(cv::Mat(2, 32, CV_8U, cv::Scalar(1)), cv::Mat());
  REQUIRE(r.size() == 2);
  CHECK(r[1].query == 1);
  CHECK(r[0].best == -1);
  CHECK(r[0].second == -1);
  CHECK(std::isinf(r[0].best_distance));
  CHECK_THROWS_AS((void)m.knn2(cv::Mat(2, 32, CV_32F, cv::Scalar(1)), cv::Mat(2, 32, CV_32F, cv::Scalar(1))),
                  geotrack::Error);
  CHECK_THROWS_AS((void)m.knn2(cv::Mat(2, 32, CV_8U, cv::Scalar(1)), cv::Mat(2, 64, CV_8U, cv::Scalar(1))),
                  geotrack::Error);
  geotrack::features::Features f;
  f.kind = geotrack::features::DescriptorKind::floating;
  CHECK_THROWS_AS((void)m.knn2(f, f), geotrack::Error);
  CHECK_THROWS_AS(BinaryKnnMatcher({.threads = 0}), geotrack::Error);
  CHECK_THROWS_AS(BinaryKnnMatcher({.tile_kib = 0}), geotrack::Error);
  CHECK(m.path() != SimdPath::automatic);
}

TEST_CASE("binary_knn: defaults") {
  const BinaryKnnMatcher::Options o;
  CHECK(o.path == SimdPath::automatic);
  CHECK(o.threads == 1);
  CHECK(o.tile_kib == 32);
}

TEST_CASE("binary_knn: ORB on the Songdo scenes gives OpenCV's ratio-test matches on every path") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  for (const char* scene : {"songdo-scenes/00003.jpg", "songdo-scenes/00972.jpg", "songdo-scenes/03936.jpg"}) {
    CAPTURE(scene);
    const cv::Mat img = cv::imread(geotrack::test::data_path(scene).string(), cv::IMREAD_GRAYSCALE);
    REQUIRE(!img.empty());
    cv::Mat small, warped;
    cv::resize(img, small, {}, 0.5, 0.5, cv::INTER_LINEAR);
    const cv::Mat H = (cv::Mat_<double>(3, 3) << 0.99, -0.05, 40, 0.05, 0.99, -25, 1e-5, -2e-5, 1);
    cv::warpPerspective(small, warped, H, small.size());
    std::vector<cv::KeyPoint> kr, kc;
    cv::Mat dr, dc;
    cv::ORB::create(4000)->detectAndCompute(small, cv::noArray(), kr, dr);
    cv::ORB::create(2000)->detectAndCompute(warped, cv::noArray(), kc, dc);
    REQUIRE(dr.rows > 1000);
    cv::BFMatcher bf(cv::NORM_HAMMING);
    std::vector<std::vector<cv::DMatch>> cv_knn;
    bf.knnMatch(dr, dc, cv_knn, 2);
    std::vector<std::pair<int, int>> cv_good;
    for (const auto& m : cv_knn)
      if (m.size() == 2 && m[0].distance < 0.9f * m[1].distance) cv_good.emplace_back(m[0].queryIdx, m[0].trainIdx);
    for (const SimdPath path : geotrack::test::supported_paths<SimdPath>()) {
      CAPTURE(to_string(path));
      BinaryKnnMatcher m({.path = path, .threads = 2});
      const auto ours = m.knn2(dr, dc);
      std::vector<std::pair<int, int>> good;
      for (const auto& k : ours)
        if (k.second >= 0 && k.best_distance < 0.9f * k.second_distance) good.emplace_back(k.query, k.best);
      CHECK(good == cv_good);
      check_against_opencv(ours, dr, dc);
    }
  }
}
