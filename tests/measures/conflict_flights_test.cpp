// SPDX-License-Identifier: MIT
/// @file Planted conflicts on synthetic flights over the three scenes: scripted pairs of vehicles
/// (near misses at a stated PET, a crossing avoided by braking, rear ends closing at a stated
/// TTC) and decoys (a PET just above the threshold, paths crossing 10 s apart, braking well
/// before the threshold), positions with per-row noise (0.08 m); the conflicts found against the
/// simulator's own truth of every pair of scripted vehicles (sim/encounters.hpp).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "geotrack/measures/conflicts.hpp"
#include "geotrack/sim/encounters.hpp"
#include "lane_flights.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

struct PlantedFlight {
  sim::FlightPlan plan;
  DatasetTable data;
  /// The truth of every pair of scripted vehicles (i < j), those of one encounter and the others
  /// (a vehicle slowed by braking meets the next encounter's).
  std::vector<std::tuple<std::size_t, std::size_t, sim::EncounterTruth>> truth;
};

/// Route pairs whose paths cross at 60-120 deg with at least 50 m before the crossing and 20 m
/// after it on both, the most perpendicular first.
std::vector<std::pair<int, int>> crossing_pairs(const sim::Layout& layout, double gsd) {
  std::vector<std::tuple<double, int, int>> found;
  for (std::size_t i = 0; i < layout.routes.size(); ++i)
    for (std::size_t j = i + 1; j < layout.routes.size(); ++j) {
      const auto &a = layout.routes[i].path, &b = layout.routes[j].path;
      const auto c = sim::first_crossing(a, b);
      if (!c || c->angle_deg < 60 || c->angle_deg > 120) continue;
      if (c->s_a_px * gsd < 50 || c->s_b_px * gsd < 50 || (a.length() - c->s_a_px) * gsd < 20 ||
          (b.length() - c->s_b_px) * gsd < 20)
        continue;
      found.emplace_back(std::abs(c->angle_deg - 90), static_cast<int>(i), static_cast<int>(j));
    }
  std::sort(found.begin(), found.end());
  std::vector<std::pair<int, int>> out;
  for (const auto& [d, i, j] : found) out.emplace_back(i, j);
  return out;
}

/// The flight of one scene: eight encounters 16 s apart.
PlantedFlight planted_flight(const std::string& scene, std::uint32_t seed) {
  const sim::LayoutSpec spec = test::scene_spec(scene, test::source_dir());
  const sim::Layout layout = sim::build_layout(spec);
  sim::FlightOptions fo = test::flight_options(150, 0, seed);
  fo.traffic.flow_scale = 0, fo.parked = 0;
  const double gsd = fo.traffic.gsd_m_per_px, half = 4.5 / 2;
  const auto pairs = crossing_pairs(layout, gsd);
  REQUIRE(pairs.size() >= 3);
  int approach = 0;  // the longest approach: the rear ends
  for (std::size_t r = 0; r < layout.routes.size(); ++r)
    if (layout.routes[r].stop_s_px > layout.routes[static_cast<std::size_t>(approach)].stop_s_px)
      approach = static_cast<int>(r);
  const double s_ref = layout.routes[static_cast<std::size_t>(approach)].stop_s_px - 5 / gsd;
  REQUIRE(s_ref * gsd > 45);
  const auto pet_lag = [&](double pet, double va, double vb) { return pet + half / va + half / vb; };
  std::vector<std::array<sim::ScriptedDrive, 2>> e;
  const auto t = [](int k) { return 12.0 + 16.0 * k; };
  const auto [a0, b0] = pairs[0];
  const auto [a1, b1] = pairs[1];
  const auto [a2, b2] = pairs[2];
  e.push_back(sim::crossing_encounter(layout, a0, b0, t(0), pet_lag(0.6, 10, 10), 10, 10));  // near miss
  e.push_back(sim::crossing_encounter(layout, a1, b1, t(1), pet_lag(1.1, 12, 9), 12, 9));    // near miss
  e.push_back(sim::crossing_encounter(layout, a2, b2, t(2), 0, 10, 10, 1.6, 6, 4));  // collision course, braking
  e.push_back(sim::crossing_encounter(layout, b0, a0, t(3), pet_lag(1.9, 10, 10), 10, 10));  // decoy: PET 1.9 s
  e.push_back(sim::crossing_encounter(layout, a1, b1, t(4), 10, 10, 10));                    // decoy: 10 s apart
  e.push_back(sim::rear_end_encounter(approach, s_ref, t(5), 8, 14, 1.0, 4.5, gsd));         // rear end
  e.push_back(sim::rear_end_encounter(approach, s_ref, t(6), 8, 14, 2.3, 4.5, gsd));         // decoy: TTC 2.3 s
  e.push_back(sim::crossing_encounter(layout, a2, b2, t(7), 0, 10, 10, 3.8, 6, 4));          // decoy: braking early
  for (const auto& pair : e) fo.scripted.insert(fo.scripted.end(), pair.begin(), pair.end());
  PlantedFlight f;
  f.plan = sim::plan_flight(test::blank_scene(spec), layout, fo);
  f.data = test::noisy_dataset(f.plan, seed, 0, 0.08);
  for (std::size_t i = 0; i < f.plan.scripted.size(); ++i)
    for (std::size_t j = i + 1; j < f.plan.scripted.size(); ++j)
      f.truth.emplace_back(i, j, sim::encounter_truth(f.plan, i, j));
  return f;
}

}  // namespace

TEST_CASE("conflict flights: planted conflicts are found with the PET and TTC of the truth and decoys are not") {
  std::size_t planted = 0, found = 0, measured = 0, true_positive = 0, pets = 0, ttcs = 0;
  double worst_pet = 0, worst_ttc = 0;
  for (const std::string scene : {"00003", "00972", "03936"})
    for (const std::uint32_t seed : {5u, 6u}) {
      CAPTURE(scene);
      CAPTURE(seed);
      const PlantedFlight f = planted_flight(scene, seed);
      const measures::Conflicts cs = measures::find_conflicts(f.data, {.fps = 10});
      measured += cs.list.size();
      for (const auto& entry : f.truth) {
        const std::size_t i = std::get<0>(entry), j = std::get<1>(entry);
        const sim::EncounterTruth& tr = std::get<2>(entry);
        CAPTURE(i);
        CAPTURE(j);
        const bool is_planted = tr.pet_s <= 1.5 || (tr.min_ttc_s >= 0 && tr.min_ttc_s <= 1.5);
        CHECK(tr.min_ttc_s != -1);  // the scripts never collide
        const TrackId ia = f.plan.scripted[i].id, ib = f.plan.scripted[j].id;
        std::vector<const measures::Conflict*> mine;
        for (const auto& c : cs.list)
          if ((c.vehicle_a == ia && c.vehicle_b == ib) || (c.vehicle_a == ib && c.vehicle_b == ia)) mine.push_back(&c);
        planted += is_planted;
        CHECK(mine.size() == (is_planted ? 1u : 0u));
        if (!is_planted || mine.size() != 1) continue;
        ++found, ++true_positive;
        const measures::Conflict& c = *mine[0];
        CAPTURE(tr.pet_s);
        CAPTURE(tr.min_ttc_s);
        CAPTURE(c.pet_s);
        CAPTURE(c.min_ttc_s);
        CHECK(std::isfinite(c.pet_s) == (tr.pet_s <= 1.5));
        CHECK(std::isfinite(c.min_ttc_s) == (tr.min_ttc_s <= 1.5));
        if (std::isfinite(c.pet_s) && tr.pet_s <= 1.5) {
          ++pets, worst_pet = std::max(worst_pet, std::abs(c.pet_s - tr.pet_s));
          CHECK(c.vehicle_a == tr.first);
          CHECK(std::abs(c.pet_s - tr.pet_s) <= 0.1);
        }
        if (std::isfinite(c.min_ttc_s) && tr.min_ttc_s <= 1.5) {
          ++ttcs, worst_ttc = std::max(worst_ttc, std::abs(c.min_ttc_s - tr.min_ttc_s));
          CHECK(std::abs(c.min_ttc_s - tr.min_ttc_s) <= 0.1);
        }
      }
    }
  MESSAGE("planted " << planted << ", found " << found << "; measured " << measured << " (true " << true_positive
                     << "); worst PET error " << worst_pet << " s over " << pets << ", worst TTC error " << worst_ttc
                     << " s over " << ttcs);
  CHECK(found == planted);
  CHECK(true_positive == measured);
}
