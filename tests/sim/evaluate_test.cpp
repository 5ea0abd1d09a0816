// SPDX-License-Identifier: MIT
/// @file Tests of the evaluator: truth against itself is perfect, known perturbations give the
/// expected deviations, the corner error and HEA of known homographies, MOT of truth vs truth.
#include <doctest/doctest.h>

#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/sim.hpp"
#include "geotrack/sim/evaluate.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

/// Two straight vehicles at 10 m/s and 5 m/s along x, 3 s at 30 fps.
traffic::DatasetTable straight_truth() {
  traffic::DatasetTable t;
  for (TrackId id : {1, 2})
    for (FrameIndex k = 0; k < 90; ++k) {
      const double v = id == 1 ? 10.0 : 5.0;
      t.vehicle_id.push_back(id), t.frame.push_back(k);
      t.ortho_x.push_back(0), t.ortho_y.push_back(0);
      t.local_x.push_back(1000 + v * static_cast<double>(k) / 30.0), t.local_y.push_back(id == 1 ? 500 : 520);
      t.latitude.push_back(0), t.longitude.push_back(0);
      t.length_m.push_back(4.5), t.width_m.push_back(2.0);
      t.vehicle_class.push_back(0);
      t.speed_kmh.push_back(v * 3.6), t.accel_mps2.push_back(0);
      t.visibility.push_back(1);
    }
  return t;
}

}  // namespace

TEST_CASE("evaluate: the truth against itself is exact") {
  const auto t = straight_truth();
  const auto e = sim::evaluate_trajectories(t, t, 30);
  CHECK(e.vehicles_truth == 2);
  CHECK(e.vehicles_matched == 2);
  CHECK(e.position_dev_m.mean == doctest::Approx(0).scale(1));
  CHECK(e.speed_diff_kmh.mean == doctest::Approx(0).scale(1));
  CHECK(e.speed_diff_kmh.sd == doctest::Approx(0).scale(1));
  CHECK(e.length_err_m_median == 0);
  CHECK(e.width_err_m_median == 0);
  CHECK(e.class_accuracy == 1);
  CHECK(e.trajectory_duration_s_mean == doctest::Approx(89 / 30.0));
}

TEST_CASE("evaluate: a lateral offset and a speed bias and a size error are measured") {
  const auto t = straight_truth();
  auto x = t;
  for (std::size_t i = 0; i < x.size(); ++i) {
    x.vehicle_id[i] += 10;  // other IDs
    x.local_y[i] += 0.25;   // 0.25 m to the side
    x.speed_kmh[i] -= 0.4;  // reads 0.4 km/h slow
    x.length_m[i] += 0.2, x.width_m[i] -= 0.1;
  }
  const auto e = sim::evaluate_trajectories(x, t, 30);
  CHECK(e.vehicles_matched == 2);
  CHECK(e.position_dev_m.mean == doctest::Approx(0.25));
  CHECK(e.position_dev_m.sd == doctest::Approx(0).scale(1));
  CHECK(e.speed_diff_kmh.mean == doctest::Approx(0.4));  // true - extracted (paper eq. 11)
  CHECK(e.length_err_m_median == doctest::Approx(0.2));
  CHECK(e.width_err_m_median == doctest::Approx(0.1));
  CHECK(e.width_err_m_median_signed == doctest::Approx(-0.1));
  REQUIRE(e.matches.size() == 2);
  CHECK(e.matches[0].extracted_id == e.matches[0].truth_id + 10);
  for (auto& y : x.local_y) y += 5;  // too far away: nothing matches
  CHECK(sim::evaluate_trajectories(x, t, 30).vehicles_matched == 0);
}

TEST_CASE("evaluate: corner error and HEA of known homographies") {
  Homography h = Homography::Identity();
  h(0, 2) = 12.5;
  CHECK(sim::corner_error(h, h, 3840, 2160) == doctest::Approx(0).scale(1));
  Homography off = h;
  off(0, 2) += 0.5;
  CHECK(sim::corner_error(h, off, 3840, 2160) == doctest::Approx(0.5));
  io::FrameHomographies truth{{1, h}, {2, h}, {3, h}, {4, h}}, est{{1, h}, {2, off}, {3, h}};
  off(0, 2) += 1;
  est[4] = off;
  sim::Evaluation e;
  sim::add_stabilisation(e, est, truth, 3840, 2160);
  CHECK(e.stabilisation_frames == 4);
  CHECK(e.hea_1px == doctest::Approx(0.75));  // frame 4 is 1.5 px off, frame 2 0.5 px, 1 and 3 exact
  CHECK(e.corner_err_px_max == doctest::Approx(1.5));
  io::FrameHomographies missing{{1, h}};
  sim::add_stabilisation(e, missing, truth, 3840, 2160);
  CHECK(e.hea_1px == doctest::Approx(0.25));  // missing frames count as identity (12.5 px off)
}

TEST_CASE("evaluate: a synthetic flight's truth against itself (files and MOT)") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  static const sim::Scene scene =
      sim::load_scene(test::data_path("songdo-scenes/00003.jpg"), test::data_path("songdo-scenes/00003.txt"),
                      {.inpaint_downscale = 4});  // a coarser fill keeps the tests fast
  sim::FlightOptions o;
  o.seconds = 4, o.frame_w = 640, o.frame_h = 360, o.warmup_s = 30, o.seed = 21;
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  test::TempDir dir;
  sim::OutputOptions oo;
  oo.video = false, oo.orthophoto = false, oo.detections = false;
  (void)sim::write_flight(scene, plan, dir.path(), oo);
  const auto t = io::read_dataset(dir / "truth" / "trajectories.csv");
  auto e = sim::evaluate_trajectories(t, t, o.fps);
  CHECK(e.vehicles_matched == e.vehicles_truth);
  CHECK(e.vehicles_truth > 10);
  CHECK(e.position_dev_m.mean < 1e-9);
  CHECK(e.speed_diff_kmh.sd < 1e-9);
  const auto mot = io::read_mot(dir / "truth" / "tracks_mot.txt");
  sim::add_mot_metrics(e, mot, mot);
  CHECK(e.idf1 == doctest::Approx(1.0));
  CHECK(e.mota == doctest::Approx(1.0));
  CHECK(e.id_switches == 0);
}
