// SPDX-License-Identifier: MIT
/// @file Robust fitters side by side on the registration campaign's trials (identical
/// correspondences): OpenCV 4.6 USAC_MAGSAC and RANSAC vs geotrack's MAGSAC++ and MSAC.
/// Counters: hea_1px, hea_2px, median_ce_px (accuracy over all trials), ms_per_fit.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>

#include "campaign_trials.hpp"
#include "geotrack/robust/fitter.hpp"
#include "geotrack/robust/opencv_fitter.hpp"

namespace {

using geotrack::bench::campaign_trials;
using geotrack::bench::trial_error;

template <class F>
void run_fitter(benchmark::State& state, F& fitter) {
  const auto& trials = campaign_trials();
  if (trials.empty()) {
    state.SkipWithError("songdo-scenes not found");
    return;
  }
  std::vector<double> ce(trials.size());
  double iters = 0, corr = 0;
  for (auto _ : state) {
    iters = 0;
    corr = 0;
    for (std::size_t i = 0; i < trials.size(); ++i) {
      const auto r = fitter.fit(trials[i].corr);
      ce[i] = trial_error(trials[i], r);
      iters += static_cast<double>(r.iterations);
      corr += static_cast<double>(trials[i].corr.size());
    }
  }
  state.counters["mean_iterations"] = iters / static_cast<double>(trials.size());
  state.counters["mean_matches"] = corr / static_cast<double>(trials.size());
  state.counters["hea_1px"] = geotrack::metrics::hea(ce, 1.0);
  state.counters["hea_2px"] = geotrack::metrics::hea(ce, 2.0);
  state.counters["median_ce_px"] = geotrack::metrics::median(ce);
  state.counters["trials"] = static_cast<double>(trials.size());
  state.counters["ms_per_fit"] =
      benchmark::Counter(static_cast<double>(trials.size()) * 1e-3,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_OpenCV(benchmark::State& state) {
  geotrack::robust::OpenCvFitter f({.method = static_cast<int>(state.range(0))});
  run_fitter(state, f);
  state.SetLabel(state.range(0) == 38 ? "USAC_MAGSAC" : "RANSAC");
}
BENCHMARK(BM_OpenCV)->Arg(38)->Arg(8)->ArgName("method")->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Geotrack(benchmark::State& state) {
  namespace gr = geotrack::robust;
  gr::Fitter::Options o;
  o.scorer = state.range(0) == 0 ? gr::ScorerKind::magsac : gr::ScorerKind::msac;
  o.ransac.sprt = state.range(1) != 0;
  if (const char* e = std::getenv("GT_MAXTHR")) o.magsac_max_threshold_px = std::atof(e);
  if (const char* e = std::getenv("GT_LO")) o.ransac.lo_iterations = std::atoi(e);
  if (const char* e = std::getenv("GT_DELTA")) o.ransac.sprt_delta = std::atof(e);
  if (std::getenv("GT_NOLO")) o.ransac.local_optimization = false;
  if (const char* e = std::getenv("GT_DOF")) o.magsac_dof = std::atoi(e);
  if (const char* e = std::getenv("GT_THR")) o.threshold_px = std::atof(e);
  gr::Fitter f(o);
  run_fitter(state, f);
  state.SetLabel(std::string(state.range(0) == 0 ? "MAGSAC++" : "MSAC") + (o.ransac.sprt ? "+SPRT" : ""));
}
BENCHMARK(BM_Geotrack)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"msac", "sprt"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
