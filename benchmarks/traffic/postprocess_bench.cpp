// SPDX-License-Identifier: MIT
/// @file The whole post-processing of the geo-trax sample (track file text -> dataset CSV text)
/// on one core; the NumPy/SciPy baseline is postprocess_numpy.py beside this file, which runs this
/// benchmark for the ratio. Items = input track rows (the uncertainty benchmarks: dataset rows x draws).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/geo/planar.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/error_draws.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "geotrack/traffic/uncertainty.hpp"

namespace {
const std::filesystem::path kDir = std::filesystem::path(GEOTRACK_DATA_DIR) / "geotrax-U";

bool have_data(benchmark::State& st) {
  if (std::filesystem::exists(kDir / "results-full/U_video_cut.txt")) return true;
  st.SkipWithError("geo-trax sample not found (GEOTRACK_DATA_DIR)");
  return false;
}

/// Text in memory -> CSV text in memory (parse, georeference, kinematics, format).
void BM_Postprocess_in_memory(benchmark::State& st) {
  if (!have_data(st)) return;
  const std::string text = geotrack::io::read_file(kDir / "results-full/U_video_cut.txt");
  const geotrack::geo::Chain chain(geotrack::io::read_geo_transf(kDir / "results-full/U_video_cut_geo_transf.txt"),
                                   geotrack::geo::read_ortho_text(kDir / "U_ortho_affine_refit.txt"));
  const auto stamps = geotrack::io::frame_timestamps(geotrack::io::read_flight_log(kDir / "U_video_cut_flightlog.csv"));
  std::size_t rows = 0;
  for (auto _ : st) {
    geotrack::TrackTable t = geotrack::io::parse_tracks("U_video_cut.txt", text);
    rows = t.size();
    const auto d = geotrack::traffic::postprocess(std::move(t), chain, {}, {.timestamps = &stamps});
    std::string csv = geotrack::io::format_dataset(d);
    benchmark::DoNotOptimize(csv.data());
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * rows));
}
BENCHMARK(BM_Postprocess_in_memory)->Name("Postprocess/in_memory")->Unit(benchmark::kMillisecond);

/// The same from and to files, all inputs read each time (what `geotrack georeference` does).
void BM_Postprocess_files(benchmark::State& st) {
  if (!have_data(st)) return;
  const auto out = std::filesystem::temp_directory_path() / "geotrack_postprocess_bench.csv";
  std::size_t rows = 0;
  for (auto _ : st) {
    geotrack::TrackTable t = geotrack::io::read_tracks(kDir / "results-full/U_video_cut.txt");
    rows = t.size();
    const geotrack::geo::Chain chain(geotrack::io::read_geo_transf(kDir / "results-full/U_video_cut_geo_transf.txt"),
                                     geotrack::geo::read_ortho_text(kDir / "U_ortho_affine_refit.txt"));
    const auto stamps =
        geotrack::io::frame_timestamps(geotrack::io::read_flight_log(kDir / "U_video_cut_flightlog.csv"));
    geotrack::io::write_dataset(out, geotrack::traffic::postprocess(std::move(t), chain, {}, {.timestamps = &stamps}));
  }
  std::filesystem::remove(out);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * rows));
}
BENCHMARK(BM_Postprocess_files)->Name("Postprocess/files")->Unit(benchmark::kMillisecond);

/// The stages alone, for where the time goes.
void BM_Stage(benchmark::State& st) {
  if (!have_data(st)) return;
  const std::string text = geotrack::io::read_file(kDir / "results-full/U_video_cut.txt");
  const geotrack::TrackTable t = geotrack::io::parse_tracks("U_video_cut.txt", text);
  const geotrack::geo::Chain chain(geotrack::io::read_geo_transf(kDir / "results-full/U_video_cut_geo_transf.txt"),
                                   geotrack::geo::read_ortho_text(kDir / "U_ortho_affine_refit.txt"));
  const auto d = geotrack::traffic::postprocess(t, chain, {});
  for (auto _ : st) {
    switch (st.range(0)) {
      case 0:
        benchmark::DoNotOptimize(geotrack::io::parse_tracks("U_video_cut.txt", text).size());
        break;
      case 1:
        benchmark::DoNotOptimize(geotrack::traffic::postprocess(t, chain, {}).size());
        break;
      case 2:
        benchmark::DoNotOptimize(geotrack::io::format_dataset(d).size());
        break;
      case 4: {
        double acc = 0;
        for (std::size_t i = 0; i < t.size(); ++i) acc += chain.georeference({t.cx_s[i], t.cy_s[i]}).local.x();
        benchmark::DoNotOptimize(acc);
        break;
      }
      default: {
        geotrack::TrackTable u = t;
        geotrack::traffic::estimate_dimensions(u, geotrack::traffic::AzimuthFilterEstimator{});
        benchmark::DoNotOptimize(u.length_px.data());
      }
    }
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * t.size()));
}
BENCHMARK(BM_Stage)->Name("Stage/parse")->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage)->Name("Stage/georeference_kinematics")->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage)->Name("Stage/chain_only")->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage)->Name("Stage/format_csv")->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stage)->Name("Stage/azimuth_dimensions")->Arg(3)->Unit(benchmark::kMillisecond);
/// The uncertainty columns (range 0) and the error draws (range: draws) of the sample's dataset,
/// ortho tier; items = dataset rows x max(1, draws), for the cost per row and draw against
/// Stage/georeference_kinematics in the same run.
void BM_Uncertainty(benchmark::State& st) {
  if (!have_data(st)) return;
  const geotrack::TrackTable t = geotrack::io::read_tracks(kDir / "results-full/U_video_cut.txt");
  const geotrack::geo::Chain chain(geotrack::io::read_geo_transf(kDir / "results-full/U_video_cut_geo_transf.txt"),
                                   geotrack::geo::read_ortho_text(kDir / "U_ortho_affine_refit.txt"));
  const geotrack::PositionModel model = geotrack::geo::ortho_error_model(chain, 3840, 2160);
  const geotrack::traffic::smoothing::Gaussian smoother{};
  geotrack::traffic::DatasetTable d = geotrack::traffic::postprocess(t, chain, {});
  const geotrack::traffic::RegistrationSigma reg;
  const geotrack::traffic::UncertaintyOptions uo;
  const auto draws = static_cast<std::size_t>(st.range(0));
  for (auto _ : st) {
    if (draws == 0)
      benchmark::DoNotOptimize(geotrack::traffic::add_uncertainty(d, t, model, reg, smoother, uo).rows);
    else
      benchmark::DoNotOptimize(
          geotrack::traffic::draw_errors(d, t, model, reg, smoother, uo, {.draws = draws}).dx_m.data());
  }
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * d.size() * std::max<std::size_t>(1, draws)));
}
BENCHMARK(BM_Uncertainty)->Name("Uncertainty/sigma_columns")->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Uncertainty)->Name("Uncertainty/error_draws")->Arg(20)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
