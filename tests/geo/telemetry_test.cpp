// SPDX-License-Identifier: MIT
/// @file The telemetry tier (geo/telemetry.hpp, geo/camera.hpp): the camera table, the pinhole
/// ground homography against an independent projection, the local CRS and WGS84 placement, the
/// image frame without a yaw, the error model against Monte Carlo, the real Mavic 3 SRT parsed
/// into the tier's inputs, and telemetry speeds against the orthophoto chain on the geo-trax sample.
#include <doctest/doctest.h>

#include <GeographicLib/LocalCartesian.hpp>

#include <random>

#include "geotrack/core/rng.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/geo/telemetry.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
geo::CameraPose nadir(double h = 100, double f = 1000, double w = 1000, double hh = 800) {
  geo::CameraPose p;
  p.height_m = h, p.focal_px = f, p.cx_px = w / 2, p.cy_px = hh / 2;
  return p;
}
Vec2 map(const Homography& h, const Vec2& p) {
  const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1);
  return {q.x() / q.z(), q.y() / q.z()};
}
}  // namespace

TEST_CASE("camera table: 35 mm equivalents give the specified field of view and unknown names list the table") {
  const geo::CameraModel m3 = geo::camera_by_name("Mavic 3");
  CHECK(m3.name == "mavic3");
  CHECK(m3.real_focal_mm(24) == doctest::Approx(12.0).epsilon(0.002));  // 4/3 sensor: crop factor 2.0
  const double dfov = 2 * std::atan(std::hypot(m3.sensor_w_mm, m3.sensor_h_mm) / 2 / m3.real_focal_mm(24)) * 180 / M_PI;
  CHECK(dfov == doctest::Approx(84.0).epsilon(0.003));  // DJI's specified 84 degrees
  CHECK(m3.equivalent_focal_mm(m3.real_focal_mm(24)) == doctest::Approx(24));
  CHECK(m3.focal_px(12.0, 3840) == doctest::Approx(12.0 * 3840 / 17.3));
  const auto p4 = geo::camera_by_name("phantom4pro");
  CHECK(p4.real_focal_mm(24) == doctest::Approx(8.8).epsilon(0.01));  // the FC6310's 8.8 mm lens
  for (const auto& c : geo::builtin_cameras()) CHECK_NOTHROW(geo::validate(c));
  try {
    (void)geo::camera_by_name("mavic9");
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("mavic9") != std::string::npos);
    CHECK(std::string(e.what()).find("mavic3") != std::string::npos);
  }
}

TEST_CASE("telemetry: the ground homography inverts an independent pinhole projection for any yaw and pitch and roll") {
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    geo::CameraPose p = nadir(rng.uniform(40, 300), rng.uniform(800, 4000), 3840, 2160);
    p.pitch_deg = -90 + rng.uniform(-20, 20), p.roll_deg = rng.uniform(-10, 10);
    const double yaw = rng.uniform(-180, 180);
    const Homography g = geo::ground_from_pixel(p, yaw);
    // independent projection of a ground point X (E, N, -h relative to the camera): x = K R^T X
    const Eigen::Matrix3d r = geo::camera_rotation(yaw, p.pitch_deg, p.roll_deg);
    Eigen::Matrix3d k;
    k << p.focal_px, 0, p.cx_px, 0, p.focal_px, p.cy_px, 0, 0, 1;
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d x(rng.uniform(-60, 60), rng.uniform(-60, 60), -p.height_m);
      const Eigen::Vector3d c = r.transpose() * x;
      if (c.z() <= 0) continue;
      const Eigen::Vector3d px = k * c;
      const Vec2 back = map(g, Vec2(px.x() / px.z(), px.y() / px.z()));
      CAPTURE(trial);
      CHECK((back - Vec2(x.x(), x.y())).norm() < 1e-7);
    }
  }
}

TEST_CASE("telemetry: nadir scale and yaw and tilt conventions") {
  const geo::CameraPose p = nadir(100, 1000);
  // 100 px right of the centre at 0.1 m/px; yaw 0: image up = north, right = east
  CHECK((map(geo::ground_from_pixel(p, 0), Vec2(600, 400)) - Vec2(10, 0)).norm() < 1e-9);
  CHECK((map(geo::ground_from_pixel(p, 0), Vec2(500, 300)) - Vec2(0, 10)).norm() < 1e-9);  // above the centre: north
  // yaw 90: image up points east
  CHECK((map(geo::ground_from_pixel(p, 90), Vec2(500, 300)) - Vec2(10, 0)).norm() < 1e-9);
  CHECK((map(geo::ground_from_pixel(p, 90), Vec2(600, 400)) - Vec2(0, -10)).norm() < 1e-9);  // image right: south
  // pitch -80 tilts the view 10 degrees toward image up: the centre sees h tan(10) to the north
  geo::CameraPose t = p;
  t.pitch_deg = -80;
  CHECK((map(geo::ground_from_pixel(t, 0), Vec2(500, 400)) - Vec2(0, 100 * std::tan(10 * M_PI / 180))).norm() < 1e-9);
  t.pitch_deg = -90, t.roll_deg = 5;  // roll: toward image right
  CHECK((map(geo::ground_from_pixel(t, 0), Vec2(500, 400)) - Vec2(100 * std::tan(5 * M_PI / 180), 0)).norm() < 1e-9);
  // a camera looking at the horizon does not see the ground at its centre
  t.roll_deg = 0, t.pitch_deg = 0;
  CHECK(geo::telemetry_tier(t, geo::epsg5186()).status == Status::degenerate);
  geo::CameraPose bad = p;
  bad.height_m = 0;
  CHECK_THROWS_AS((void)geo::telemetry_tier(bad, geo::epsg5186()), Error);
}

TEST_CASE(
    "telemetry: with a yaw and a position the plane is the local CRS and latitude/longitude agree with a local tangent "
    "plane") {
  geo::CameraPose p = nadir(146, 2664.4, 3840, 2160);
  p.lat_deg = 37.38892, p.lon_deg = 126.66295, p.yaw_deg = 35.0;
  const geo::TransverseMercatorCrs crs = geo::epsg5186();
  const geo::TelemetryTier t = geo::telemetry_tier(p, crs);
  REQUIRE(t.status == Status::ok);
  CHECK(t.frame == geo::LocalFrame::crs);
  CHECK(t.gsd_m_per_px == doctest::Approx(146 / 2664.4));
  const GeographicLib::LocalCartesian lc(*p.lat_deg, *p.lon_deg, 0);
  const Homography g = geo::ground_from_pixel(p, 35.0);
  for (const Vec2& px : {Vec2(1920, 1080), Vec2(0, 0), Vec2(3839, 2159), Vec2(3000, 300)}) {
    const traffic::GeoPoint gp = t.georeferencer.georeference(px);
    const Vec2 enu = map(g, px);
    double lat = 0, lon = 0, h = 0;
    lc.Reverse(enu.x(), enu.y(), 0, lat, lon, h);
    const Vec2 want = crs.forward(lat, lon);
    CAPTURE(px);
    CHECK((gp.local - want).norm() < 2e-3);  // the affine ENU -> grid over +-110 m
    CHECK(gp.lat_deg == doctest::Approx(lat).epsilon(1e-10));
    CHECK(gp.lon_deg == doctest::Approx(lon).epsilon(1e-10));
    CHECK(std::isnan(gp.ortho.x()));
  }
  const traffic::GeoPoint c = t.georeferencer.georeference(Vec2(1920, 1080));
  CHECK(c.lat_deg == doctest::Approx(*p.lat_deg).epsilon(1e-11));
}

TEST_CASE(
    "telemetry: without a yaw the local axes are the image's with latitude/longitude empty and the origin at the "
    "centre's ground point") {
  geo::CameraPose p = nadir(120, 2000, 3840, 2160);
  p.lat_deg = 37.4, p.lon_deg = 126.6;
  const geo::TelemetryTier t = geo::telemetry_tier(p, geo::epsg5186());
  CHECK(t.frame == geo::LocalFrame::image);
  CHECK(t.note.find("yaw") != std::string::npos);
  const auto c = t.georeferencer.georeference(Vec2(1920, 1080));
  CHECK(c.local.norm() < 1e-9);
  CHECK(std::isnan(c.lat_deg));
  const auto r = t.georeferencer.georeference(Vec2(1920 + 100, 1080 - 50));  // right and up
  CHECK(r.local.x() == doctest::Approx(100 * 0.06));
  CHECK(r.local.y() == doctest::Approx(50 * 0.06));
}

TEST_CASE("telemetry: the error model's covariance matches Monte Carlo draws of the camera's inputs") {
  geo::CameraPose p = nadir(146, 2664.4, 3840, 2160);
  p.lat_deg = 37.38892, p.lon_deg = 126.66295, p.yaw_deg = 20.0;
  const geo::TelemetryTolerances tol{};  // 1 m, 1.5 %, 2 deg, 0.3 deg, 1.5 m
  const geo::TransverseMercatorCrs crs = geo::epsg5186();
  const geo::TelemetryTier t = geo::telemetry_tier(p, crs, tol);
  Rng rng(11);
  const Vec2 px(3500, 300);
  const Vec2 ref = t.georeferencer.georeference(px).local;
  Eigen::Matrix2d emp = Eigen::Matrix2d::Zero();
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    geo::CameraPose q = p;
    q.height_m += tol.height_m * rng.standard_normal();
    q.focal_px *= 1 + tol.focal_rel * rng.standard_normal();
    q.pitch_deg += tol.tilt_deg * rng.standard_normal();
    q.roll_deg += tol.tilt_deg * rng.standard_normal();
    q.yaw_deg = *p.yaw_deg + tol.yaw_deg * rng.standard_normal();
    const Vec2 d = geo::telemetry_tier(q, crs, tol).georeferencer.georeference(px).local - ref +
                   Vec2(tol.position_m * rng.standard_normal(), tol.position_m * rng.standard_normal());
    emp += d * d.transpose();
  }
  emp /= n;
  const Eigen::Matrix2d model = t.error.covariance(px);
  CAPTURE(emp);
  CAPTURE(model);
  CHECK(std::sqrt(model.trace()) == doctest::Approx(std::sqrt(emp.trace())).epsilon(0.05));
  CHECK(t.error.scale_sigma(Vec2(1920, 1080)) == doctest::Approx(std::hypot(1.0 / 146, 0.015)).epsilon(0.02));
}

TEST_CASE("telemetry: the real Mavic 3 SRT parses into the tier's inputs") {
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  const io::FlightLog log = io::read_dji_srt(test::data_path("dji-srt/U_video_cut.srt"));
  REQUIRE(log.size() == 151);  // frames 0..150, as the published flight-log CSV
  const geo::TelemetryInputs in = geo::telemetry_inputs(log, 0, 3840, 2160);
  REQUIRE(in.status == Status::ok);
  CHECK(in.camera.name == "mavic3");
  CHECK(*in.pose.lat_deg == doctest::Approx(37.38892));
  CHECK(*in.pose.lon_deg == doctest::Approx(126.66295));
  CHECK(in.pose.height_m == doctest::Approx(146.0));
  CHECK(in.focal_mm == doctest::Approx(12.0).epsilon(0.002));  // the logged 24.00 mm is a 35 mm equivalent
  CHECK(in.pose.focal_px == doctest::Approx(in.focal_mm * 3840 / 17.3));
  CHECK(in.pose.cx_px == 1920);
  CHECK(!in.pose.yaw_deg);  // this layout logs no gimbal angles
  CHECK(in.pose.pitch_deg == -90);
  CHECK(in.position_decimals == 5);
  // overrides win over the log; a frame without a record has no height
  const auto o = geo::telemetry_inputs(log, 0, 3840, 2160, {.camera = "air2s", .height_m = 120.0, .yaw_deg = 10.0});
  CHECK(o.camera.name == "air2s");
  CHECK(o.pose.height_m == 120);
  CHECK(*o.pose.yaw_deg == 10);
  CHECK(geo::telemetry_inputs(log, 999, 3840, 2160).status == Status::not_available);
}

TEST_CASE("telemetry: speeds on the geo-trax sample within 3 percent of the orthophoto chain's") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  const auto dir = test::data_path("geotrax-U");
  const TrackTable tracks = io::read_tracks(dir / "results-full/U_video_cut.txt");
  const geo::Chain chain(io::read_geo_transf(dir / "results-full/U_video_cut_geo_transf.txt"),
                         geo::read_ortho_text(dir / "U_ortho_affine_refit.txt"));
  const geo::TelemetryInputs in =
      geo::telemetry_inputs(io::read_flight_log(dir / "U_video_cut_flightlog.csv"), 0, 3840, 2160);
  const geo::TelemetryTier tele = geo::telemetry_tier(in.pose, geo::epsg5186());
  traffic::PostprocessOptions o;
  o.visibility = {3840, 2160, 4};
  const auto a = traffic::postprocess(tracks, chain, o);
  const auto b = traffic::postprocess(tracks, tele.georeferencer, o);
  REQUIRE(a.size() == b.size());
  std::vector<double> ratio;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.speed_kmh[i] > 5 && std::isfinite(b.speed_kmh[i])) ratio.push_back(b.speed_kmh[i] / a.speed_kmh[i]);
  REQUIRE(ratio.size() > 10000);
  std::nth_element(ratio.begin(), ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2), ratio.end());
  const double med = ratio[ratio.size() / 2];
  MESSAGE("telemetry / ortho speed, median over " << ratio.size() << " rows: " << med);
  CHECK(std::abs(med - 1) < 0.03);
  // the same columns, what the tier cannot know is empty
  CHECK(std::isnan(b.ortho_x[0]));
  CHECK(std::isnan(b.latitude[0]));
  CHECK(std::isfinite(b.local_x[0]));
}
