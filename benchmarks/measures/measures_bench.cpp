// SPDX-License-Identifier: MIT
/// @file The measures stage on a 30-minute synthetic flight over scene 03936 (about a million
/// rows: its exact truth with lane changes, lateral wander and noise, 10 frames/s), each measure
/// against reading the same dataset from its CSV text in the same run. Items = dataset rows. The
/// count lines are the cordon at the lanes derived from the trajectories, derived once.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/measures.hpp"
#include "geotrack/traffic/standstill.hpp"
#include "lane_flights.hpp"

namespace {

using namespace geotrack;

struct Site {
  DatasetTable data;
  std::vector<measures::Gate> gates;
  std::vector<measures::EdieRegion> regions;
  std::vector<measures::GateCrossing> crossings;
  measures::JourneySet journeys;
  std::vector<measures::VehicleStop> stops;
};

const Site& site() {
  static const Site s = [] {
    Site x;
    x.data = test::fly(test::scene_spec("03936", GEOTRACK_SOURCE_DIR), 1800, 0, 11).data;
    const auto lanes = traffic::derive_lanes(x.data);
    x.gates = measures::gates_from_lanes(lanes, x.data);
    x.regions = measures::regions_from_lanes(lanes, x.data);
    x.crossings = measures::find_crossings(x.data, x.gates, {.fps = 10});
    x.journeys = measures::build_journeys(x.data, x.gates, x.crossings, {.fps = 10});
    x.stops = measures::find_stops(x.data, {.fps = 10});
    return x;
  }();
  return s;
}

void rows(benchmark::State& st) {
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * site().data.size()));
  st.counters["rows"] = static_cast<double>(site().data.size());
}

void BM_Measures_find_crossings(benchmark::State& st) {
  const Site& s = site();
  for (auto _ : st) benchmark::DoNotOptimize(measures::find_crossings(s.data, s.gates, {.fps = 10}).size());
  rows(st);
  st.counters["crossings"] = static_cast<double>(s.crossings.size());
}
BENCHMARK(BM_Measures_find_crossings)->Unit(benchmark::kMillisecond);

void BM_Measures_build_journeys(benchmark::State& st) {
  const Site& s = site();
  for (auto _ : st)
    benchmark::DoNotOptimize(measures::build_journeys(s.data, s.gates, s.crossings, {.fps = 10}).journeys.size());
  rows(st);
  st.counters["journeys"] = static_cast<double>(s.journeys.journeys.size());
}
BENCHMARK(BM_Measures_build_journeys)->Unit(benchmark::kMillisecond);

void BM_Measures_count_journeys(benchmark::State& st) {
  const Site& s = site();
  for (auto _ : st) benchmark::DoNotOptimize(measures::count_journeys(s.journeys).cells.size());
  rows(st);
}
BENCHMARK(BM_Measures_count_journeys)->Unit(benchmark::kMillisecond);

void BM_Measures_find_stops(benchmark::State& st) {
  const Site& s = site();
  for (auto _ : st) benchmark::DoNotOptimize(measures::find_stops(s.data, {.fps = 10}).size());
  rows(st);
}
BENCHMARK(BM_Measures_find_stops)->Unit(benchmark::kMillisecond);

void BM_Measures_queue_lengths(benchmark::State& st) {
  const Site& s = site();
  for (auto _ : st)
    benchmark::DoNotOptimize(measures::queue_lengths(s.data, s.gates, s.journeys, s.stops, {.fps = 10}).samples.size());
  rows(st);
}
BENCHMARK(BM_Measures_queue_lengths)->Unit(benchmark::kMillisecond);

void BM_Measures_signal_timings(benchmark::State& st) {
  const Site& s = site();
  std::size_t greens = 0;
  for (auto _ : st) {
    const auto t = measures::signal_timings(s.data, s.gates, s.crossings, s.journeys, s.stops, {.fps = 10});
    greens = t.greens.size();
    benchmark::DoNotOptimize(greens);
  }
  rows(st);
  st.counters["greens"] = static_cast<double>(greens);
}
BENCHMARK(BM_Measures_signal_timings)->Unit(benchmark::kMillisecond);

void BM_Measures_edie_sections(benchmark::State& st) {
  const Site& s = site();
  for (auto _ : st)
    benchmark::DoNotOptimize(measures::section_cells(s.regions, measures::edie(s.data, s.regions, {.fps = 10})).size());
  rows(st);
  st.counters["regions"] = static_cast<double>(s.regions.size());
}
BENCHMARK(BM_Measures_edie_sections)->Unit(benchmark::kMillisecond);

void BM_Measures_find_conflicts(benchmark::State& st) {
  const Site& s = site();
  std::size_t n = 0, pairs = 0;
  for (auto _ : st) {
    const auto cs = measures::find_conflicts(s.data, {.fps = 10});
    n = cs.list.size(), pairs = cs.pair_frames;
    benchmark::DoNotOptimize(n);
  }
  rows(st);
  st.counters["conflicts"] = static_cast<double>(n);
  st.counters["pair_frames"] = static_cast<double>(pairs);
}
BENCHMARK(BM_Measures_find_conflicts)->Unit(benchmark::kMillisecond);

/// The standstill detector the measures stage runs first (on a copy, which the timing includes).
void BM_Measures_zero_standing_speeds(benchmark::State& st) {
  const Site& s = site();
  std::size_t zeroed = 0;
  for (auto _ : st) {
    DatasetTable d = s.data;
    zeroed = traffic::zero_standing_speeds(d, 10);
    benchmark::DoNotOptimize(zeroed);
  }
  rows(st);
  st.counters["zeroed"] = static_cast<double>(zeroed);
}
BENCHMARK(BM_Measures_zero_standing_speeds)->Unit(benchmark::kMillisecond);

/// Copying the table alone: what the previous benchmark spends outside the detector.
void BM_Measures_copy_table_baseline(benchmark::State& st) {
  const Site& s = site();
  for (auto _ : st) {
    DatasetTable d = s.data;
    benchmark::DoNotOptimize(d.vehicle_id.data());
  }
  rows(st);
}
BENCHMARK(BM_Measures_copy_table_baseline)->Unit(benchmark::kMillisecond);

/// The baseline: parsing the same rows from the dataset CSV text (what any use of the file costs).
void BM_Measures_read_csv_baseline(benchmark::State& st) {
  const Site& s = site();
  const auto path = std::filesystem::temp_directory_path() / "geotrack_measures_bench.csv";
  io::write_dataset(path, s.data);
  for (auto _ : st) benchmark::DoNotOptimize(io::read_dataset(path).size());
  std::filesystem::remove(path);
  rows(st);
}
BENCHMARK(BM_Measures_read_csv_baseline)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
