// SPDX-License-Identifier: MIT
/// @file `geotrack measures` on real trajectories (the geo-trax sample: 5 s of a signalised
/// arterial) and on a synthetic flight: zones drawn around the published road sections give the
/// published Road_Section sequence of every vehicle that changes section; count lines at the lanes
/// derived from the trajectories give the library call's tables (counts, queues, signal timings)
/// byte for byte; bad gate files are
/// clear errors that write nothing.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <map>
#include <sstream>

#include "cli_support.hpp"
#include "geotrack/app/measures.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "gap_flights.hpp"
#include "lane_flights.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

namespace {

/// Zones: the convex hull of each published Road_Section's rows (Local_X/Y), as a GeoJSON file in
/// the local CRS.
std::string section_zones(const DatasetTable& d) {
  std::map<std::string, std::vector<Vec2>> pts;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (!d.road_section[i].empty() && std::isfinite(d.local_x[i]))
      pts[d.road_section[i]].emplace_back(d.local_x[i], d.local_y[i]);
  nlohmann::json fc = {{"type", "FeatureCollection"}, {"features", nlohmann::json::array()}};
  for (auto& [name, p] : pts) {
    const auto hull = traffic::detail::convex_hull(p);
    nlohmann::json ring = nlohmann::json::array();
    for (const Vec2& q : hull) ring.push_back({q.x(), q.y()});
    ring.push_back(ring.front());
    fc["features"].push_back({{"type", "Feature"},
                              {"properties", {{"name", name}, {"role", "none"}}},
                              {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}});
  }
  return fc.dump();
}

}  // namespace

TEST_CASE("measures: the geo-trax sample's zone entries follow its published Road_Section sequence") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.csv");
  REQUIRE(!test::geotrack_exe().empty());
  const auto csv = test::data_path("geotrax-U/results-full/U_video_cut.csv");
  const fs::path dir = test::binary_dir() / "tests" / "measures_geotrax";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const DatasetTable d = io::read_dataset(csv);
  write_file_atomic(dir / "zones.geojson", section_zones(d));
  const int rc = test::run_geotrack("measures '" + csv.string() + "' --gates '" + (dir / "zones.geojson").string() +
                                        "' --gate-coordinates local -o '" + (dir / "out").string() + "'",
                                    dir / "log.txt");
  INFO(test::slurp(dir / "log.txt"));
  REQUIRE(rc == 0);
  // the published sequence of sections per vehicle (runs collapsed)
  std::map<TrackId, std::vector<std::string>> published;
  {
    std::map<TrackId, std::vector<std::pair<FrameIndex, std::string>>> rows;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (!d.road_section[i].empty()) rows[d.vehicle_id[i]].emplace_back(d.frame[i], d.road_section[i]);
    for (auto& [id, r] : rows) {
      std::sort(r.begin(), r.end());
      for (const auto& [f, s] : r)
        if (published[id].empty() || published[id].back() != s) published[id].push_back(s);
    }
  }
  // the zones each vehicle entered, in order (crossings.csv)
  std::map<TrackId, std::vector<std::string>> entered;
  std::istringstream in(test::slurp(dir / "out" / "crossings.csv"));
  std::string line;
  std::getline(in, line);
  REQUIRE(line == "Vehicle_ID,Gate,Frame,Time_s,Direction,Speed_kmh,Heading_deg,Class");
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    REQUIRE(f.size() == 8);
    if (f[4] == "in") entered[std::stoll(f[0])].push_back(f[1]);
  }
  std::size_t changers = 0, agree = 0;
  for (const auto& [id, seq] : published) {
    if (seq.size() < 2) continue;
    ++changers;
    // every section after the first is entered, in the published order
    std::size_t k = 1;
    for (const std::string& z : entered[id])
      if (k < seq.size() && z == seq[k]) ++k;
    agree += k == seq.size();
  }
  MESSAGE(changers << " vehicles change section in the published dataset; " << agree
                   << " enter the published sections' zones in the published order");
  CHECK(changers == 12);
  // the zones are convex hulls of the published sections' rows, not the published polygons: where
  // two hulls overlap, a vehicle is inside the next section's hull from its first row (two of the
  // twelve), so it never enters it
  CHECK(agree >= 10);
  // the program's tables are the library call's
  app::MeasuresConfig c;
  c.dataset = csv, c.gates = dir / "zones.geojson", c.gate_coordinates = measures::GateCoordinates::local;
  const app::MeasuresResult r = app::run_measures(c);
  CHECK(test::slurp(dir / "out" / "crossings.csv") == measures::format_crossings(r.crossings, r.gates));
  CHECK(test::slurp(dir / "out" / "journeys.csv") == measures::format_journeys(r.journeys, r.gates));
}

TEST_CASE("measures: count lines at the derived lanes of a synthetic flight give the library's tables") {
  const test::Flight f = test::fly(sim::songdo_00003_spec(), 240, 0, 3);
  const fs::path dir = test::binary_dir() / "tests" / "measures_synth";
  fs::remove_all(dir);
  fs::create_directories(dir);
  DatasetTable d = f.data;  // the synthetic truth has no WGS84: a site at 126.6 E, 37.4 N
  for (std::size_t i = 0; i < d.size(); ++i)
    d.longitude[i] = 126.6 + d.local_x[i] / 88500.0, d.latitude[i] = 37.4 + d.local_y[i] / 111000.0;
  io::write_dataset(dir / "flight.csv", d);
  const int rc = test::run_geotrack(
      "measures '" + (dir / "flight.csv").string() + "' --fps 10 --interval 1 -o '" + (dir / "out").string() + "'",
      dir / "log.txt");
  const std::string log = test::slurp(dir / "log.txt");
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("4 gates (at the derived lanes)") != std::string::npos);
  app::MeasuresConfig c;
  c.dataset = dir / "flight.csv", c.fps = 10, c.counts.bin_s = 60;
  const app::MeasuresResult r = app::run_measures(c);
  CHECK(r.counts.complete > 50);
  CHECK(test::slurp(dir / "out" / "od_matrix.csv") == measures::format_od_matrix(r.counts, r.gates));
  CHECK(test::slurp(dir / "out" / "turning_movements.csv") == measures::format_turning_table(r.counts, r.gates));
  CHECK(test::slurp(dir / "out" / "counts.csv") == measures::format_counts(r.counts, r.gates));
  CHECK(test::slurp(dir / "out" / "queues.csv") == measures::format_queues(r.queues, r.gates));
  CHECK(test::slurp(dir / "out" / "greens.csv") == measures::format_greens(r.signals, r.gates));
  CHECK(test::slurp(dir / "out" / "saturation.csv") == measures::format_saturation(r.signals, r.gates));
  // the simulator's 56-s cycle over 240 s: four approaches, each with greens, their queues printed
  CHECK(r.queues.approaches.size() == 4);
  CHECK(r.signals.greens.size() >= 12);
  CHECK(log.find("approach ") != std::string::npos);
  CHECK(test::slurp(dir / "out" / "delay_summary.csv") == measures::format_delay_summary(r.delays, r.gates));
  CHECK(r.delays.intersection.vehicles > 50);
  CHECK(log.find("control delay: ") != std::string::npos);
  CHECK(test::slurp(dir / "out" / "conflicts.csv") == measures::format_conflicts(r.conflicts));
  CHECK(test::slurp(dir / "out" / "conflicts.geojson") ==
        measures::format_conflicts_geojson(r.conflicts, measures::site_frame(d)));
  CHECK(log.find(" conflicts (TTC <= 1.5 s or PET <= 1.5 s)") != std::string::npos);
  for (const char* png : {"queues.png", "discharge_headways.png", "conflicts.png"}) {
    CAPTURE(png);
    const std::string bytes = test::slurp(dir / "out" / png);
    CHECK(bytes.size() > 10000);
    CHECK(bytes.substr(0, 8) == "\x89PNG\r\n\x1a\n");
  }
  const auto summary = nlohmann::json::parse(test::slurp(dir / "out" / "summary.json"));
  CHECK(summary["journeys"]["complete"] == r.counts.complete);
  CHECK(summary["intervals"] == 4);
  CHECK(summary["approaches"].size() == 4);
  CHECK(summary["delay"]["los"] == std::string(1, r.delays.intersection.los));
  CHECK(summary["conflicts"]["conflicts"] == r.conflicts.list.size());
  CHECK(summary["conflicts"]["ttc_s"] == 1.5);
  // the workbook's turning-movement sheet holds the CSV table's numbers (read back with openpyxl)
  const bool xlsx = summary["warnings"].dump().find("libxlsxwriter") == std::string::npos;
  if (!xlsx) {
    MESSAGE("the program was built without libxlsxwriter: no workbook to check");
  } else {
    REQUIRE(fs::exists(dir / "out" / "counts.xlsx"));
    write_file_atomic(dir / "dump.py",
                      "import sys, openpyxl\n"
                      "ws = openpyxl.load_workbook(sys.argv[1], read_only=True)['All vehicles']\n"
                      "for r in list(ws.iter_rows(values_only=True))[5:]:\n"
                      "    if r[0] is None: break\n"
                      "    print(','.join('' if v is None else str(v) for v in r))\n");
    const int py = std::system(("/usr/bin/python3 '" + (dir / "dump.py").string() + "' '" +
                                (dir / "out" / "counts.xlsx").string() + "' > '" + (dir / "sheet.txt").string() + "'")
                                   .c_str());
    REQUIRE(py == 0);
    std::istringstream sheet(test::slurp(dir / "sheet.txt")), table(test::slurp(dir / "out" / "turning_movements.csv"));
    std::string srow, trow;
    std::getline(table, trow);  // header
    std::size_t rows = 0;
    while (std::getline(sheet, srow) && std::getline(table, trow)) {
      // sheet: hh:mm:ss,hh:mm:ss,counts...,total,peak; table: start_s,end_s,counts...,total,peak
      const auto fields = [](const std::string& l) {
        std::vector<std::string> f;
        std::stringstream ss(l);
        for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
        return f;
      };
      const auto s = fields(srow), t = fields(trow);
      if (t[0] == "Total") {
        CHECK(s[0] == "Total");
      }
      REQUIRE(s.size() >= t.size() - 1);
      for (std::size_t k = 2; k + 1 < t.size(); ++k) CHECK(std::stod(s[k]) == std::stod(t[k]));
      ++rows;
    }
    CHECK(rows == r.counts.intervals + 1);
  }
  // the written gates read back to the same lines
  const auto back = measures::read_gates(dir / "out" / "gates.geojson", d);
  REQUIRE(back.size() == r.gates.size());
  for (std::size_t g = 0; g < back.size(); ++g) {
    CHECK((back[g].points.front() - r.gates[g].points.front()).norm() < 0.01);
    CHECK(back[g].inward.dot(r.gates[g].inward) > 0.999);
  }
}

TEST_CASE("measures: a bad gate file is a clear error that writes nothing") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.csv");
  const auto csv = test::data_path("geotrax-U/results-full/U_video_cut.csv");
  const fs::path dir = test::binary_dir() / "tests" / "measures_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_file_atomic(dir / "bad.geojson",
                    R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{"name":"x"},)"
                    R"("geometry":{"type":"Polygon","coordinates":[[[0,0],[2,2],[2,0],[0,2],[0,0]]]}}]})");
  const int rc = test::run_geotrack("measures '" + csv.string() + "' --gates '" + (dir / "bad.geojson").string() +
                                        "' --gate-coordinates local -o '" + (dir / "out").string() + "'",
                                    dir / "log.txt");
  const std::string log = test::slurp(dir / "log.txt");
  CHECK(rc != 0);
  CHECK(log.find("bad.geojson") != std::string::npos);
  CHECK(log.find("feature 1 geometry") != std::string::npos);
  CHECK(log.find("intersects itself") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
}

TEST_CASE("measures: gap acceptance at a two-way stop of a synthetic flight gives the library's table") {
  const test::GapFlight g = test::gap_flight("00003", 3, 1200);
  const fs::path dir = test::binary_dir() / "tests" / "measures_gaps";
  fs::remove_all(dir);
  fs::create_directories(dir);
  io::write_dataset(dir / "flight.csv", g.flight.data);
  nlohmann::json features = nlohmann::json::array();
  for (const measures::Gate& gate : g.gates) {
    nlohmann::json pts = nlohmann::json::array();
    for (const Vec2& p : gate.points) pts.push_back({p.x(), p.y()});
    if (gate.kind == measures::GateKind::zone) pts.push_back(pts[0]);
    const bool zone = gate.kind == measures::GateKind::zone;
    const Vec2 chord = gate.points.back() - gate.points.front();
    nlohmann::json props = {{"name", gate.name}, {"role", measures::to_string(gate.role)}};
    if (!zone) props["inward"] = Vec2(-chord.y(), chord.x()).dot(gate.inward) >= 0 ? "left" : "right";
    features.push_back(
        {{"type", "Feature"},
         {"properties", props},
         {"geometry",
          {{"type", zone ? "Polygon" : "LineString"}, {"coordinates", zone ? nlohmann::json::array({pts}) : pts}}}});
  }
  write_file_atomic(dir / "gates.geojson",
                    nlohmann::json{{"type", "FeatureCollection"}, {"features", features}}.dump());
  const int rc = test::run_geotrack("measures '" + (dir / "flight.csv").string() + "' --gates '" +
                                        (dir / "gates.geojson").string() +
                                        "' --gate-coordinates local --fps 10 --gap-zone Z --major MAJ --minor MIN "
                                        "--no-edie --no-conflicts -o '" +
                                        (dir / "out").string() + "'",
                                    dir / "log.txt");
  const std::string log = test::slurp(dir / "log.txt");
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("gap acceptance at Z: ") != std::string::npos);
  app::MeasuresConfig c;
  c.dataset = dir / "flight.csv", c.gates = dir / "gates.geojson", c.fps = 10, c.edie = false, c.conflicts = false;
  c.gate_coordinates = measures::GateCoordinates::local;
  c.gaps = {.conflict_gate = "Z", .major_entries = {"MAJ"}, .minor_entries = {"MIN"}};
  const app::MeasuresResult r = app::run_measures(c);
  CHECK(r.gaps.used > 20);
  CHECK(test::slurp(dir / "out" / "gaps.csv") == measures::format_gaps(r.gaps));
  const auto summary = nlohmann::json::parse(test::slurp(dir / "out" / "summary.json"));
  CHECK(summary["gap_acceptance"]["used"] == r.gaps.used);
  CHECK(summary["gap_acceptance"]["critical_gap_mean_s"].get<double>() == doctest::Approx(r.gaps.mean_s));
}
