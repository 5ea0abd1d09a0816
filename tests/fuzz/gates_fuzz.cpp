// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the GeoJSON gate files (measures/gate_file.hpp), placed on a small dataset
/// in WGS84, the local CRS and orthophoto px, and of the crossings and journeys on them.
/// Invariants: every gate read has finite points and a unit inward normal (lines) or a simple
/// polygon (zones); every crossing lies between the rows that make it and names a gate read.
#include "fuzz_support.hpp"
#include "geotrack/measures/counts.hpp"
#include "geotrack/measures/gate_file.hpp"

namespace {

/// Three vehicles crossing a 100 m square site at lon 127, lat 37 (1e-5 deg per m).
const geotrack::DatasetTable& site() {
  static const geotrack::DatasetTable d = [] {
    geotrack::DatasetTable t;
    const auto row = [&](geotrack::TrackId id, geotrack::FrameIndex f, double x, double y) {
      t.vehicle_id.push_back(id), t.frame.push_back(f), t.local_x.push_back(x), t.local_y.push_back(y);
      t.ortho_x.push_back(x * 10), t.ortho_y.push_back(-y * 10);
      t.longitude.push_back(127 + x * 1e-5), t.latitude.push_back(37 + y * 1e-5);
      t.vehicle_class.push_back(0), t.speed_kmh.push_back(36);
    };
    for (int k = 0; k < 100; ++k) row(1, k, -50.0 + k, 0), row(2, k, 0, 50.0 - k), row(3, k + 20, -50.0 + k, -50.0 + k);
    return t;
  }();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_gates.geojson", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    for (const auto coords : {measures::GateCoordinates::automatic, measures::GateCoordinates::local,
                              measures::GateCoordinates::ortho_px}) {
      const std::vector<measures::Gate> gates = measures::read_gates(path, site(), coords);
      GEOTRACK_FUZZ_CHECK(!gates.empty(), "a gate file without gates was accepted");
      for (const auto& g : gates) {
        for (const Vec2& p : g.points) GEOTRACK_FUZZ_CHECK(p.allFinite(), "a non-finite gate point was accepted");
        if (g.kind == measures::GateKind::line)
          GEOTRACK_FUZZ_CHECK(std::abs(g.inward.norm() - 1) < 1e-6, "a line without a unit inward normal");
        measures::validate(g);
      }
      const auto cs = measures::find_crossings(site(), gates, {.fps = 10});
      for (const auto& c : cs) {
        GEOTRACK_FUZZ_CHECK(c.gate < gates.size(), "a crossing of a gate that was not read");
        GEOTRACK_FUZZ_CHECK(c.frame >= 0 && c.frame <= 120 && std::isfinite(c.heading_deg), "a crossing off the rows");
      }
      const auto js = measures::build_journeys(site(), gates, cs, {.fps = 10});
      GEOTRACK_FUZZ_CHECK(js.journeys.size() == 3, "a vehicle without a journey");
      (void)measures::count_journeys(js);
    }
  });
}
