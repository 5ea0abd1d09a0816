// SPDX-License-Identifier: MIT
/// @file The gcp and scale tiers (geo/gcp.hpp, geo/planar.hpp, io/gcp.hpp): exact fits of 2, 3
/// and 4 points, degenerate and too-few sets, residuals and leave-one-out errors, the fit's
/// covariance against Monte Carlo, known distances, the control-point file, and control points
/// taken from the geo-trax sample's orthophoto chain against that chain.
#include <doctest/doctest.h>

#include <fstream>

#include "geotrack/core/rng.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/gcp.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/io/gcp.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
Vec2 map(const Homography& h, const Vec2& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1);
  return {q.x() / q.z(), q.y() / q.z()};
}
Homography truth() {  // a perspective ref px -> metres
  Homography h;
  h << 0.05, 0.012, 170000, -0.011, -0.049, 532300, 2e-7, -3e-7, 1;
  return h;
}
std::vector<geo::ControlPoint> points_of(const Homography& h, std::initializer_list<Vec2> px) {
  std::vector<geo::ControlPoint> out;
  for (const Vec2& p : px) out.push_back({p, map(h, p)});
  return out;
}
}  // namespace

TEST_CASE("gcp: 2 points fit a similarity and 3 an affine and 4 a homography exactly through them") {
  // an image seen from above: x right, y down -> east, north is a mirrored similarity
  Homography sim;
  sim << 0.04, 0.02, 170000, 0.02, -0.04, 532000, 0, 0, 1;  // rotation + scale + mirror + shift
  const auto s2 = points_of(sim, {Vec2(100, 200), Vec2(3500, 1900)});
  const geo::GcpFit f2 = geo::fit_gcp(s2);
  REQUIRE(f2.status == Status::ok);
  CHECK(f2.model == geo::GcpModel::similarity);
  CHECK(f2.reflected);
  CHECK(f2.rms_m < 1e-6);
  CHECK(f2.check_errors_m.empty());  // no redundancy
  CHECK((map(f2.local_from_ref, Vec2(2000, 500)) - map(sim, Vec2(2000, 500))).norm() < 1e-6);
  // a proper (unmirrored) similarity from 3 points: the handedness of the smaller residual
  Homography proper;
  proper << 0.04, -0.02, 170000, 0.02, 0.04, 532000, 0, 0, 1;
  const auto p3 = points_of(proper, {Vec2(100, 200), Vec2(3500, 1900), Vec2(3000, 100)});
  const geo::GcpFit fp = geo::fit_gcp(p3, {.model = geo::GcpModel::similarity});
  REQUIRE(fp.status == Status::ok);
  CHECK_FALSE(fp.reflected);
  CHECK(fp.rms_m < 1e-6);
  CHECK((map(fp.local_from_ref, Vec2(2000, 500)) - map(proper, Vec2(2000, 500))).norm() < 1e-6);
  const Homography sim_ = proper;  // the affine case below perturbs the proper similarity

  Homography aff = sim_;
  aff(0, 1) = 0.01;
  const auto s3 = points_of(aff, {Vec2(100, 200), Vec2(3500, 1900), Vec2(3000, 100)});
  const geo::GcpFit f3 = geo::fit_gcp(s3);
  REQUIRE(f3.status == Status::ok);
  CHECK(f3.model == geo::GcpModel::affine);
  CHECK((map(f3.local_from_ref, Vec2(700, 1500)) - map(aff, Vec2(700, 1500))).norm() < 1e-6);

  const auto s4 = points_of(truth(), {Vec2(100, 200), Vec2(3500, 1900), Vec2(3000, 100), Vec2(300, 2000)});
  const geo::GcpFit f4 = geo::fit_gcp(s4);
  REQUIRE(f4.status == Status::ok);
  CHECK(f4.model == geo::GcpModel::homography);
  CHECK((map(f4.local_from_ref, Vec2(1920, 1080)) - map(truth(), Vec2(1920, 1080))).norm() < 1e-5);
  // the tier: a CRS plane, so latitude/longitude follow
  const geo::PlanarGeoreferencer g(f4.local_from_ref, geo::epsg5186());
  const auto gp = g.georeference(Vec2(1920, 1080));
  CHECK(gp.lat_deg == doctest::Approx(geo::epsg5186().inverse(gp.local).x()));
}

TEST_CASE("gcp: too few or coincident or collinear points are statuses and not crashes") {
  CHECK(geo::fit_gcp(points_of(truth(), {Vec2(1, 2)})).status == Status::too_few_matches);
  CHECK(geo::fit_gcp(std::vector<geo::ControlPoint>{}).status == Status::too_few_matches);
  CHECK(geo::fit_gcp(points_of(truth(), {Vec2(5, 5), Vec2(5, 5)})).status == Status::degenerate);
  CHECK(geo::fit_gcp(points_of(truth(), {Vec2(0, 0), Vec2(100, 100), Vec2(200, 200)})).status == Status::degenerate);
  CHECK(geo::fit_gcp(points_of(truth(), {Vec2(0, 0), Vec2(100, 100), Vec2(200, 200), Vec2(300, 300)})).status ==
        Status::degenerate);
  // a homography needs 4 points: forcing it on 3 is too few
  CHECK(
      geo::fit_gcp(points_of(truth(), {Vec2(0, 0), Vec2(100, 10), Vec2(20, 300)}), {.model = geo::GcpModel::homography})
          .status == Status::too_few_matches);
}

TEST_CASE("gcp: residuals and leave-one-out errors and the fit's covariance against Monte Carlo") {
  const std::vector<Vec2> px = {Vec2(200, 150),  Vec2(3600, 180),  Vec2(3650, 2000),
                                Vec2(150, 2050), Vec2(1900, 1000), Vec2(1000, 1700)};
  const geo::GcpOptions opt{
      .sigma_px = 1.0, .sigma_m = 0.05, .prior_dof = 1e9};  // the prior only: what Monte Carlo draws
  Rng rng(5);
  const Vec2 probe(2900, 600), probe_far(4500, 2600);  // inside, and extrapolated beyond the points
  Eigen::Matrix2d emp = Eigen::Matrix2d::Zero(), emp_far = Eigen::Matrix2d::Zero();
  const int n = 2000;
  const double gsd = std::sqrt(std::abs(traffic::PositionModel::jacobian_of(truth(), Vec2(1500, 1100)).determinant()));
  std::vector<geo::ControlPoint> pts;
  for (int i = 0; i < n; ++i) {
    pts.clear();
    for (const Vec2& p : px) {
      const Vec2 noisy_px = p + opt.sigma_px * Vec2(rng.standard_normal(), rng.standard_normal());
      // the surveyed position's error, plus the click error as the pixel would have put it
      pts.push_back({noisy_px, map(truth(), p) + opt.sigma_m * Vec2(rng.standard_normal(), rng.standard_normal())});
    }
    const geo::GcpFit f = geo::fit_gcp(pts, opt);
    REQUIRE(f.status == Status::ok);
    const Vec2 d = map(f.local_from_ref, probe) - map(truth(), probe),
               e = map(f.local_from_ref, probe_far) - map(truth(), probe_far);
    emp += d * d.transpose(), emp_far += e * e.transpose();
  }
  emp /= n, emp_far /= n;
  const geo::GcpFit f = geo::fit_gcp(pts, opt);
  CHECK(f.residuals_m.size() == px.size());
  CHECK(f.check_errors_m.size() == px.size());
  CHECK(f.redundancy == 4);
  CHECK(f.sigma_m == doctest::Approx(std::sqrt(0.05 * 0.05 + gsd * gsd)).epsilon(0.02));
  CAPTURE(emp);
  CAPTURE(f.error.covariance(probe));
  CHECK(std::sqrt(f.error.covariance(probe).trace()) == doctest::Approx(std::sqrt(emp.trace())).epsilon(0.12));
  CHECK(std::sqrt(f.error.covariance(probe_far).trace()) == doctest::Approx(std::sqrt(emp_far.trace())).epsilon(0.15));
  CHECK(emp_far.trace() > emp.trace());  // extrapolation costs
  double loo = 0, res = 0;
  for (std::size_t i = 0; i < px.size(); ++i) loo += f.check_errors_m[i], res += f.residuals_m[i];
  CHECK(loo > res);  // a point predicted by the others misses by more than the fit through it
}

TEST_CASE("gcp: known distances fit a metres-per-pixel scale with residuals") {
  const std::vector<geo::KnownDistance> d = {{Vec2(0, 0), Vec2(300, 400), 25.0},
                                             {Vec2(1000, 1000), Vec2(1000, 1600), 30.0}};
  const geo::DistanceFit f = geo::fit_distances(d);
  REQUIRE(f.status == Status::ok);
  CHECK(f.m_per_px == doctest::Approx(0.05));
  CHECK(f.rms_m < 1e-9);
  CHECK(f.rel_sigma > 0);
  CHECK(geo::fit_distances(std::vector<geo::KnownDistance>{{Vec2(1, 1), Vec2(1, 1), 3.0}}).status ==
        Status::too_few_matches);
  const geo::ScaleTier s = geo::scale_tier(f.m_per_px, 3840, 2160, f.rel_sigma);
  CHECK(s.georeferencer.frame() == geo::LocalFrame::image);
  const auto g = s.georeferencer.georeference(Vec2(1920 + 100, 1080 - 20));
  CHECK(g.local.x() == doctest::Approx(5.0));
  CHECK(g.local.y() == doctest::Approx(1.0));
  CHECK(std::isnan(g.lat_deg));
  CHECK(s.error.scale_sigma(Vec2(10, 10)) == doctest::Approx(f.rel_sigma));
  CHECK_THROWS_AS((void)geo::scale_tier(0, 3840, 2160), Error);
}

TEST_CASE("gcp file: headers name the columns and errors name the line and column") {
  test::TempDir dir;
  std::ofstream(dir / "ll.csv")
      << "# two points\nx_px,y_px,lon_deg,lat_deg\n100,200,126.66,37.39\n\n3000,1800,126.661,37.388\n";
  const auto ll = io::read_gcp_file(dir / "ll.csv");
  REQUIRE(ll.points.size() == 2);
  CHECK(ll.points[0].lonlat);
  CHECK(ll.points[1].position.x() == doctest::Approx(126.661));
  std::ofstream(dir / "en.csv") << "easting_m,northing_m,x,y\n170000,532000,10,20\n";
  const auto en = io::read_gcp_file(dir / "en.csv");
  REQUIRE(en.points.size() == 1);
  CHECK_FALSE(en.points[0].lonlat);
  CHECK(en.points[0].px.x() == 10);
  CHECK(en.points[0].position.x() == 170000);
  std::ofstream(dir / "d.csv") << "1,2,3,4,5.5\n";  // no header, 5 fields: a distance
  const auto d = io::read_gcp_file(dir / "d.csv");
  REQUIRE(d.distances.size() == 1);
  CHECK(d.distances[0].metres == 5.5);
  std::ofstream(dir / "bad.csv") << "x_px,y_px,lon_deg,lat_deg\n100,200,126.66,abc\n";
  try {
    (void)io::read_gcp_file(dir / "bad.csv");
    FAIL("no error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK(m.find("bad.csv:2") != std::string::npos);
    CHECK(m.find("lat_deg") != std::string::npos);
    CHECK(m.find("abc") != std::string::npos);
  }
  std::ofstream(dir / "hdr.csv") << "a,b,c\n1,2,3\n";
  CHECK_THROWS_AS((void)io::read_gcp_file(dir / "hdr.csv"), Error);
  std::ofstream(dir / "lat.csv") << "1,2,3,95\n";
  CHECK_THROWS_AS((void)io::read_gcp_file(dir / "lat.csv"), Error);
  std::ofstream(dir / "dist0.csv") << "1,2,3,4,0\n";
  CHECK_THROWS_AS((void)io::read_gcp_file(dir / "dist0.csv"), Error);
}

TEST_CASE("gcp: 2 or 3 or 4 control points from the geo-trax sample's orthophoto chain against that chain") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  const auto dir = test::data_path("geotrax-U");
  const geo::Chain chain(io::read_geo_transf(dir / "results-full/U_video_cut_geo_transf.txt"),
                         geo::read_ortho_text(dir / "U_ortho_affine_refit.txt"));
  const TrackTable tracks = io::read_tracks(dir / "results-full/U_video_cut.txt");
  const std::vector<Vec2> corners = {Vec2(300, 250), Vec2(3550, 300), Vec2(3500, 1900), Vec2(350, 1850)};
  double prev = 1e9;
  for (std::size_t n : {2u, 3u, 4u}) {
    std::vector<geo::ControlPoint> cps;
    for (std::size_t i = 0; i < n; ++i) cps.push_back({corners[i], chain.georeference(corners[i]).local});
    const geo::GcpFit f = geo::fit_gcp(cps);
    REQUIRE(f.status == Status::ok);
    const geo::PlanarGeoreferencer g(f.local_from_ref, geo::epsg5186());
    double worst = 0;
    for (std::size_t i = 0; i < tracks.size(); i += 7) {
      const Vec2 p(tracks.cx_s[i], tracks.cy_s[i]);
      worst = std::max(worst, (g.georeference(p).local - chain.georeference(p).local).norm());
    }
    MESSAGE(n << " control points (" << geo::to_string(f.model) << "): worst position difference " << worst << " m");
    // 2 (mirrored similarity) and 3 points (affine) miss the view's perspective: about a metre at
    // the frame's far side (0.75 m and 1.04 m measured); 4 points are the homography itself
    if (n < 4) CHECK(worst < 1.5);
    prev = worst;
  }
  CHECK(prev < 0.01);  // 4 points: the chain is a homography to within the TM's curvature
}
