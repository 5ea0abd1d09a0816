// SPDX-License-Identifier: MIT
/// @file Benchmarks of the core types: stabilising boxes by a homography, table sorting.
#include <benchmark/benchmark.h>

#include <vector>

#include "geotrack/core/homography.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/core/tables.hpp"

namespace {

std::vector<geotrack::Box> random_boxes(std::size_t n) {
  geotrack::Rng rng(1);
  std::vector<geotrack::Box> boxes(n);
  for (auto& b : boxes) b = {rng.uniform(0, 3840), rng.uniform(0, 2160), rng.uniform(10, 80), rng.uniform(10, 80)};
  return boxes;
}

void BM_MapBoxes(benchmark::State& state) {
  const auto boxes = random_boxes(static_cast<std::size_t>(state.range(0)));
  geotrack::Homography h;
  h << 1.001, 0.01, 3.5, -0.01, 0.999, -2.0, 1e-6, -2e-6, 1.0;
  for (auto _ : state) {
    double acc = 0;
    for (const auto& b : boxes) acc += geotrack::map_box(h, b).box.cx;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_MapBoxes)->Arg(130)->Arg(20000);

void BM_SortIdFrame(benchmark::State& state) {
  geotrack::TrackTable base;
  geotrack::Rng rng(2);
  for (int f = 0; f < 150; ++f)
    for (int i = 0; i < 130; ++i) {
      geotrack::TrackRow r;
      r.frame = f;
      r.id = rng.randint(1, 200);
      base.push_back(r);
    }
  for (auto _ : state) {
    auto t = base;
    t.sort_id_frame();
    benchmark::DoNotOptimize(t.id.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(base.size()));
}
BENCHMARK(BM_SortIdFrame);

}  // namespace

BENCHMARK_MAIN();
