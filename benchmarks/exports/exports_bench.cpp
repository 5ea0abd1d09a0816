// SPDX-License-Identifier: MIT
/// @file Export throughput on the geo-trax sample (19 787 rows): rows/s of each format written to a
/// file against the baseline of writing the dataset CSV itself (io::write_dataset) in the same run,
/// plus the derived quantities (heading, lane relations) every SUMO / LevelX export computes.
/// The dataset is read once, outside the timed loops; items = dataset rows (track rows for MOT).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "geotrack/exports.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/traffic/heading.hpp"
#include "geotrack/traffic/lane_relations.hpp"
#if GEOTRACK_HAVE_GIS
#include "geotrack/exports/gdal.hpp"
#endif

namespace {
namespace fs = std::filesystem;
using namespace geotrack;
const fs::path kCsv = fs::path(GEOTRACK_DATA_DIR) / "geotrax-U/results-full/U_video_cut.csv";

struct Fixture {
  exports::DatasetInput in;
  traffic::DatasetMotion motion;
  traffic::LaneRelations rel;
  exports::Provenance prov;
  fs::path dir = fs::temp_directory_path() / "geotrack_exports_bench";
  Fixture() {
    in = exports::read_dataset_input(kCsv);
    motion = traffic::dataset_motion(in.table);
    rel = traffic::lane_relations(in.table, motion);
    prov.geotrack_version = "bench";
    exports::set_crs(prov, geo::epsg5186());
    fs::create_directories(dir);
  }
};
const Fixture* fixture(benchmark::State& st) {
  if (!fs::exists(kCsv)) {
    st.SkipWithError("geo-trax sample not found (GEOTRACK_DATA_DIR)");
    return nullptr;
  }
  static const Fixture f;
  return &f;
}
template <class F>
void timed(benchmark::State& st, F&& write) {
  const Fixture* f = fixture(st);
  if (!f) return;
  for (auto _ : st) write(*f);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * f->in.table.size()));
}

void BM_Csv(benchmark::State& st) {  // the baseline: the dataset CSV itself
  timed(st, [](const Fixture& f) { io::write_dataset(f.dir / "u.csv", f.in.table); });
}
void BM_Heading(benchmark::State& st) {
  timed(st, [](const Fixture& f) { benchmark::DoNotOptimize(traffic::dataset_motion(f.in.table).heading_deg.data()); });
}
void BM_LaneRelations(benchmark::State& st) {
  timed(st,
        [](const Fixture& f) { benchmark::DoNotOptimize(traffic::lane_relations(f.in.table, f.motion).dhw_m.data()); });
}
void BM_Kepler(benchmark::State& st) {
  timed(st, [](const Fixture& f) {
    (void)exports::write_kepler_trips(f.in, f.dir / "trips.geojson", {.utc_offset_h = 9}, f.prov);
  });
}
void BM_Sumo(benchmark::State& st) {
  timed(st,
        [](const Fixture& f) { (void)exports::write_sumo_fcd(f.in, f.motion, f.dir / "fcd.xml", {}, f.prov, &f.rel); });
}
void BM_Levelx(benchmark::State& st) {
  timed(st, [](const Fixture& f) { (void)exports::write_levelx(f.in, f.motion, f.rel, f.dir / "levelx", {}, f.prov); });
}
void BM_Mot(benchmark::State& st) {
  const fs::path txt = fs::path(GEOTRACK_DATA_DIR) / "geotrax-U/results-full/U_video_cut.txt";
  if (!fixture(st)) return;
  const TrackTable t = io::read_tracks(txt);
  const fs::path out = fixture(st)->dir / "mot.txt";
  for (auto _ : st) (void)exports::write_mot_from_tracks(t, out);
  st.SetItemsProcessed(static_cast<std::int64_t>(st.iterations() * t.size()));
}
BENCHMARK(BM_Csv)->Name("Export/csv_baseline")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Heading)->Name("Derive/heading")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LaneRelations)->Name("Derive/lane_relations")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kepler)->Name("Export/kepler")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Sumo)->Name("Export/sumo_fcd")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Levelx)->Name("Export/levelx")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mot)->Name("Export/mot")->Unit(benchmark::kMillisecond);
#if GEOTRACK_HAVE_GIS
void BM_Gis(benchmark::State& st, exports::GisOptions::Format fmt, const char* name) {
  timed(st, [&](const Fixture& f) { (void)exports::write_gis(f.in, f.motion, f.dir / name, {.format = fmt}, f.prov); });
}
BENCHMARK_CAPTURE(BM_Gis, gpkg, exports::GisOptions::Format::gpkg, "u.gpkg")
    ->Name("Export/gpkg")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Gis, geojson, exports::GisOptions::Format::geojson, "u.geojson")
    ->Name("Export/geojson")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Gis, fgb, exports::GisOptions::Format::flatgeobuf, "u.fgb")
    ->Name("Export/fgb")
    ->Unit(benchmark::kMillisecond);
#endif
}  // namespace

BENCHMARK_MAIN();
