// SPDX-License-Identifier: MIT
/// @file Contract tests of FloatKnnMatcher against cv::BFMatcher(NORM_L2) for every path: the same
/// neighbours in the same order and bit-identical distances, on SIFT and KAZE descriptors of the
/// real Songdo scenes (so every ratio-test match is the same) and on random descriptors of odd
/// widths with ties, with 1 and 3 threads.
#include <doctest/doctest.h>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <vector>

#include "geotrack/campaign/scenes.hpp"
#include "geotrack/matching/brute_force.hpp"
#include "geotrack/matching/float_knn.hpp"
#include "simd_paths.hpp"
#include "test_support.hpp"

using geotrack::matching::FloatKnnMatcher;
using geotrack::matching::KnnMatches;
using geotrack::matching::SimdPath;

namespace {

/// Every field of every query equal to OpenCV's knnMatch(k = 2) (bitwise distances).
void check_against_opencv(const KnnMatches& ours, const cv::Mat& q, const cv::Mat& t) {
  geotrack::features::Features fq, ft;
  fq.kind = ft.kind = geotrack::features::DescriptorKind::floating;
  fq.descriptors = q;
  ft.descriptors = t;
  const KnnMatches want = geotrack::matching::BruteForceMatcher().knn2(fq, ft);
  REQUIRE(ours.size() == want.size());
  std::size_t bad = 0, first = ours.size();
  for (std::size_t i = 0; i < ours.size(); ++i) {
    const auto &a = ours[i], &b = want[i];
    const bool same = a.query == b.query && a.best == b.best && a.second == b.second &&
                      std::memcmp(&a.best_distance, &b.best_distance, sizeof(float)) == 0 &&
                      std::memcmp(&a.second_distance, &b.second_distance, sizeof(float)) == 0;
    if (!same && first == ours.size()) first = i;
    bad += !same;
  }
  CAPTURE(first);
  CHECK(bad == 0);
}

cv::Mat random_descriptors(int rows, int cols, cv::RNG& rng, bool coarse) {
  cv::Mat m(rows, cols, CV_32F);
  rng.fill(m, cv::RNG::UNIFORM, 0.0, 1.0);
  if (coarse) {  // few distinct values -> many equal distances
    m *= 3;
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) m.at<float>(r, c) = std::floor(m.at<float>(r, c));
  }
  return m;
}

}  // namespace

TEST_CASE("float knn: equal to cv::BFMatcher(NORM_L2) on SIFT and KAZE descriptors of the Songdo scenes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  const auto scenes = geotrack::campaign::load_scenes(geotrack::test::data_path("songdo-scenes"));
  REQUIRE(!scenes.empty());
  const auto& scene = scenes.back();
  cv::Mat grey, small, warped;
  cv::cvtColor(scene.image, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, small, {}, 0.25, 0.25, cv::INTER_LINEAR);
  const cv::Mat H = (cv::Mat_<double>(3, 3) << 0.99, -0.05, 20, 0.05, 0.99, -12, 1e-5, -2e-5, 1);
  cv::warpPerspective(small, warped, H, small.size());
  std::vector<cv::KeyPoint> k;
  struct Set {
    const char* name;
    cv::Mat ref, cur;
  };
  std::vector<Set> sets(2);
  sets[0].name = "SIFT (128)";
  cv::SIFT::create(2000)->detectAndCompute(small, cv::noArray(), k, sets[0].ref);
  cv::SIFT::create(1000)->detectAndCompute(warped, cv::noArray(), k, sets[0].cur);
  sets[1].name = "KAZE (64)";
  cv::KAZE::create()->detectAndCompute(small, cv::noArray(), k, sets[1].ref);
  cv::KAZE::create()->detectAndCompute(warped, cv::noArray(), k, sets[1].cur);
  for (const auto& s : sets) {
    CAPTURE(s.name);
    REQUIRE(s.ref.rows > 500);
    REQUIRE(s.cur.rows > 300);
    REQUIRE(s.ref.type() == CV_32F);
    for (const SimdPath path : geotrack::test::supported_paths<SimdPath>())
      for (const int threads : {1, 3}) {
        CAPTURE(to_string(path));
        CAPTURE(threads);
        check_against_opencv(FloatKnnMatcher({.path = path, .threads = threads}).knn2(s.ref, s.cur), s.ref, s.cur);
      }
  }
}

TEST_CASE("float knn: odd widths and ties and duplicate rows and tiny train sets on every path") {
  cv::RNG rng(19);
  for (const int cols : {1, 7, 16, 17, 61, 64, 100, 128, 130}) {
    for (const bool coarse : {false, true}) {
      cv::Mat q = random_descriptors(37, cols, rng, coarse);
      cv::Mat t = random_descriptors(53, cols, rng, coarse);
      q.row(3).copyTo(t.row(10));  // exact duplicates: distance 0, twice
      q.row(3).copyTo(t.row(40));
      for (const SimdPath path : geotrack::test::supported_paths<SimdPath>()) {
        CAPTURE(cols);
        CAPTURE(coarse);
        CAPTURE(to_string(path));
        check_against_opencv(FloatKnnMatcher({.path = path}).knn2(q, t), q, t);
        check_against_opencv(FloatKnnMatcher({.path = path}).knn2(q, t.rowRange(0, 1)), q, t.rowRange(0, 1));
        check_against_opencv(FloatKnnMatcher({.path = path}).knn2(q, t.rowRange(0, 5)), q, t.rowRange(0, 5));
      }
    }
  }
  // no train descriptors: every query without neighbours; no queries: nothing
  const cv::Mat q = random_descriptors(4, 32, rng, false);
  const KnnMatches none = FloatKnnMatcher().knn2(q, cv::Mat(0, 32, CV_32F));
  REQUIRE(none.size() == 4);
  CHECK(none[2].query == 2);
  CHECK(none[2].best == -1);
  CHECK(none[2].second == -1);
  CHECK(FloatKnnMatcher().knn2(cv::Mat(0, 32, CV_32F), q).empty());
  CHECK_THROWS_AS(FloatKnnMatcher({.threads = 0}), geotrack::Error);
}
