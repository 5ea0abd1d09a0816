// SPDX-License-Identifier: MIT
/// @file The signal flights of the measures' tests: 10 minutes over one of the three scenes with
/// 25-s greens (queues of about ten vehicles a lane at the red, so that saturation is reached),
/// measured at the cordon of its derived lanes: one definition for the queue, signal and delay
/// tests, flown and measured once per scene per process (ctest runs each test case in its own).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "geotrack/measures.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

namespace geotrack::test {

struct SignalFlight {
  Flight flight;
  std::vector<measures::Gate> gates;
  std::vector<measures::GateCrossing> crossings;
  measures::JourneySet journeys;  ///< with their stops attached
  std::vector<measures::VehicleStop> stops;
};

/// The scene's signal flight (seed 11, frames at 10 /s), built on first use.
inline const SignalFlight& signal_flight(const std::string& scene) {
  static std::map<std::string, SignalFlight> cache;
  if (const auto it = cache.find(scene); it != cache.end()) return it->second;
  SignalFlight s;
  s.flight = fly(scene_spec(scene, source_dir()), 600, 0, 11, 0.25, 0.25, 0.08, 25);
  const auto& d = s.flight.data;
  s.gates = measures::gates_from_lanes(traffic::derive_lanes(d, {}), d);
  s.crossings = measures::find_crossings(d, s.gates, {.fps = 10});
  s.journeys = measures::build_journeys(d, s.gates, s.crossings, {.fps = 10});
  s.stops = measures::find_stops(d, {.fps = 10});
  measures::attach_stops(s.journeys, s.stops);
  return cache.emplace(scene, std::move(s)).first->second;
}

}  // namespace geotrack::test
