// SPDX-License-Identifier: MIT
/// @file The standstill detector (traffic/standstill.hpp) on every vehicle of a synthetic flight over
/// a real Songdo scene seen through the simulated detector (test::detector_dataset: the paper's
/// 2.2 px centre error, correlated in time, speeds with the paper's smoothing), against the
/// simulator's own speeds.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "geotrack/sim.hpp"
#include "geotrack/traffic/standstill.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("standstill: every vehicle of a synthetic flight through the simulated detector") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const sim::Scene scene = sim::load_scene(test::data_path("songdo-scenes/00003.jpg"),
                                           test::data_path("songdo-scenes/00003.txt"), {.inpaint_downscale = 4});
  sim::FlightOptions o;
  o.seconds = 40, o.frame_w = 3840, o.frame_h = 2160, o.warmup_s = 60, o.seed = 11;
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  std::map<std::pair<TrackId, FrameIndex>, double> truth_kmh;
  for (const auto& frame : plan.frames)
    for (const auto& r : frame)
      if (r.in_truth) truth_kmh[{r.id, r.frame}] = r.speed_mps * 3.6;
  const DatasetTable reference = test::detector_dataset(plan, 11);  // the reference's speeds
  DatasetTable zeroed = reference;
  const std::size_t n_zeroed = traffic::zero_standing_speeds(zeroed, o.fps);
  struct Bin {
    std::size_t rows = 0, zeroed = 0;
    double err = 0, err0 = 0;  // sum of (measured - true) km/h without / with the detector
    double abs_err = 0, abs_err0 = 0;
  };
  Bin standing, creeping, slow, moving;  // true 0, (0, 2), [2, 10), >= 10 km/h
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const double raw = reference.speed_kmh[i], z = zeroed.speed_kmh[i];
    if (!std::isfinite(raw)) continue;
    const double truth = truth_kmh.at({reference.vehicle_id[i], reference.frame[i]});
    Bin& b = truth == 0 ? standing : truth < 2 ? creeping : truth < 10 ? slow : moving;
    ++b.rows, b.zeroed += z == 0 && raw != 0;
    b.err += raw - truth, b.err0 += z - truth;
    b.abs_err += std::abs(raw - truth), b.abs_err0 += std::abs(z - truth);
  }
  const auto mean = [](double s, std::size_t n) { return n ? s / static_cast<double>(n) : 0.0; };
  for (const auto& [name, b] : {std::pair<std::string, const Bin&>{"standing", standing},
                                {"creeping", creeping},
                                {"slow", slow},
                                {"moving", moving}})
    MESSAGE(name << ": " << b.rows << " rows, " << b.zeroed << " read 0; mean error " << mean(b.err, b.rows) << " -> "
                 << mean(b.err0, b.rows) << " km/h, mean |error| " << mean(b.abs_err, b.rows) << " -> "
                 << mean(b.abs_err0, b.rows));
  CHECK(n_zeroed >= standing.zeroed + creeping.zeroed + slow.zeroed + moving.zeroed);
  REQUIRE(standing.rows > 5000);
  REQUIRE(moving.rows > 5000);
  CHECK(mean(standing.err, standing.rows) > 1.5);  // the bias it removes
  CHECK(std::abs(mean(standing.err0, standing.rows)) < 0.3);
  CHECK(moving.zeroed == 0);  // nothing at >= 10 km/h reads 0
  CHECK(mean(slow.abs_err0, slow.rows) <= mean(slow.abs_err, slow.rows) + 0.2);
}
