// SPDX-License-Identifier: MIT
/// @file Degenerate geometry gives statuses, never crashes or NaN in the dataset CSV
/// (docs/security.md): singular homographies, homographies that send part of the frame to infinity
/// or flip orientation, corners near the double range, collinear correspondences and GCPs.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "geotrack/core/homography_check.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/metrics/gcp.hpp"
#include "geotrack/registration/stabilize.hpp"
#include "geotrack/robust/fitter.hpp"
#include "geotrack/robust/opencv_fitter.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "geotrack/traffic/unlocated.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
Homography mat(std::initializer_list<double> v) {
  Homography h;
  auto it = v.begin();
  for (int i = 0; i < 9; ++i) h(i / 3, i % 3) = *it++;
  return h;
}
/// Ten vehicles of 20 rows each in a 3840 x 2160 frame: nine left of x = 1900, the tenth standing
/// on the line x = 2000.
TrackTable spread_tracks() {
  TrackTable t;
  for (TrackId id = 1; id <= 10; ++id)
    for (FrameIndex k = 0; k < 20; ++k) {
      const double x = id == 10 ? 2000.0 : 100.0 + 190.0 * static_cast<double>(id - 1) + 2.0 * static_cast<double>(k);
      TrackRow r{k, id, Box{x, 1000, 40, 20}, Box{x, 1000, 40, 20}, 0, 0.9, 40, 20, false};
      t.push_back(r);
    }
  return t;
}
const geo::OrthoAffine kAffine{126.66, 37.39, 3.4e-7, -2.7e-7, 0, 0};
}  // namespace

TEST_CASE("degenerate geometry: frame homography checks name what is wrong") {
  CHECK(check_frame_homography(Homography::Identity(), 3840, 2160));
  const Homography zero = Homography::Zero();
  CHECK(check_frame_homography(zero, 3840, 2160).reason.find("singular") != std::string::npos);
  CHECK(check_frame_homography(mat({1, 2, 3, 2, 4, 6, 0, 0, 1}), 3840, 2160).status == Status::degenerate);  // rank 2
  // w = 1 - x / 2000 changes sign at x = 2000, inside the frame: points map to and beyond infinity.
  const auto horizon = check_frame_homography(mat({1, 0, 0, 0, 1, 0, -1.0 / 2000, 0, 1}), 3840, 2160);
  CHECK(horizon.status == Status::degenerate);
  CHECK(horizon.reason.find("infinity") != std::string::npos);
  // The same homography is fine on a frame that stays left of the line.
  CHECK(check_frame_homography(mat({1, 0, 0, 0, 1, 0, -1.0 / 2000, 0, 1}), 1920, 1080));
  const auto mirror = check_frame_homography(mat({-1, 0, 3840, 0, 1, 0, 0, 0, 1}), 3840, 2160);
  CHECK(mirror.reason.find("orientation") != std::string::npos);
  CHECK(check_frame_homography(-Homography::Identity(), 3840, 2160));  // -H is the same homography
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(check_frame_homography(mat({1, 0, 0, 0, 1, 0, 0, 0, nan}), 3840, 2160));
  const auto sample = test::data_path("geotrax-U/results-full/U_video_cut_geo_transf.txt");
  if (std::filesystem::exists(sample)) CHECK(check_frame_homography(io::read_geo_transf(sample), 3840, 2160));
}

TEST_CASE("degenerate geometry: points mapped to infinity are statuses and leave the CSV without NaN") {
  // The line x = 2000 of the reference frame maps to infinity (`geotrack georeference` refuses
  // such a homography for the whole frame; the library maps what it can, like cv::perspectiveTransform).
  const geo::Chain chain(mat({1, 0, 0, 0, 1, 0, -1.0 / 2000, 0, 1}), kAffine);
  CHECK_FALSE(chain.georeference(Vec2(2000, 100)).ok);
  traffic::PostprocessOptions o;
  o.visibility = {3840, 2160, 4};
  traffic::DatasetTable d = traffic::postprocess(spread_tracks(), chain, o);
  REQUIRE(d.size() == 200);
  std::size_t bad = 0;
  for (std::size_t i = 0; i < d.size(); ++i) bad += !traffic::is_located(d, i);
  CHECK(bad > 0);
  const traffic::UnlocatedRows u = traffic::drop_unlocated_rows(d);
  CHECK(u.status == Status::degenerate);
  CHECK(u.dropped == bad);
  CHECK(bad >= 20);  // every row of vehicle 10
  CHECK(u.first_vehicle >= 1);
  CHECK(d.size() == 200 - bad);
  CHECK(d.size() > 0);
  // What is written has a position in every row (dimensions, speed and acceleration may be empty).
  test::TempDir dir;
  io::write_dataset(dir / "out.csv", d);
  const traffic::DatasetTable back = io::read_dataset(dir / "out.csv");
  for (std::size_t i = 0; i < back.size(); ++i) REQUIRE(traffic::is_located(back, i));
  // A table without such rows is left alone.
  traffic::DatasetTable good = back;
  CHECK(traffic::drop_unlocated_rows(good).status == Status::ok);
  CHECK(good.size() == back.size());
}

TEST_CASE("degenerate geometry: a singular or infinite frame homography leaves the boxes unstabilised with a count") {
  const std::vector<Box> boxes{{100, 100, 40, 20}, {3000, 2000, 60, 30}};
  const auto s = registration::stabilize_boxes(boxes, Homography::Zero());
  CHECK(s.num_degenerate == 2);
  for (const Box& b : s.boxes) CHECK(b.is_finite());
  // Corners mapped near +-DBL_MAX: the box's size would overflow, so it is degenerate, not inf.
  const Homography huge = mat({1e306, 0, 0, 0, 1e306, 0, 0, 0, 1});
  const MappedBox m = map_box(huge, Box{0, 0, 1000, 1000});
  CHECK(m.status == Status::degenerate);
  CHECK(map_box(Homography::Identity(), Box{0, 0, 1e300, 1e300}).box.w == 1e300);
}

TEST_CASE("degenerate geometry: collinear correspondences and GCPs") {
  std::vector<robust::Correspondence> line;
  for (int i = 0; i < 60; ++i) line.push_back({Vec2(10.0 * i, 5.0 * i + 3), Vec2(10.0 * i + 7, 5.0 * i - 2)});
  for (const auto model : {robust::ModelKind::projective, robust::ModelKind::affine}) {
    robust::Fitter::Options fo;
    fo.model = model, fo.ransac.max_iterations = 500;
    robust::Fitter f(fo);
    const auto r = f.fit(line);
    CHECK_FALSE(r.ok());
    CHECK(r.model.allFinite());
    robust::OpenCvFitter cv_fit({.model = model});
    const auto rc = cv_fit.fit(line);
    CHECK(rc.model.allFinite());
    if (rc.ok()) CHECK(std::abs(rc.model.determinant()) > 0);  // whatever OpenCV returns is a usable matrix
  }
  // GCPs on one line still evaluate (a homography is not fitted from them).
  std::vector<metrics::Gcp> gcps;
  for (int i = 0; i < 5; ++i) gcps.push_back({Vec2(100.0 * i, 100.0 * i), Vec2(100.0 * i + 1, 100.0 * i)});
  const auto e = metrics::gcp_error(Homography::Identity(), gcps);
  CHECK(e.status == Status::ok);
  CHECK(e.mean_px == doctest::Approx(1));
  // A homography sending a GCP to infinity is a status.
  CHECK(metrics::gcp_error(mat({1, 0, 0, 0, 1, 0, -0.01, 0, 1}), gcps).status == Status::degenerate);
}
