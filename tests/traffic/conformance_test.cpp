// SPDX-License-Identifier: MIT
/// @file Conformance with the published geo-trax output on its real sample:
/// the whole chain from U_video_cut.txt to the CSV, column by column against U_video_cut.csv.
#include <doctest/doctest.h>

#include <map>
#include <set>
#include <sstream>

#include "geotrack/geo/chain.hpp"
#include "geotrack/geo/ortho_params.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
std::vector<std::vector<std::string>> csv_fields(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    rows.push_back(std::move(f));
  }
  return rows;
}
/// |a - b| in units of the last decimal (empty == empty is 0; one empty -> huge).
double last_digit_units(const std::string& a, const std::string& b, int decimals) {
  if (a.empty() && b.empty()) return 0;
  if (a.empty() || b.empty()) return 1e9;
  return std::abs(std::stod(a) - std::stod(b)) * std::pow(10.0, decimals);
}
}  // namespace

TEST_CASE("Post-processing of the geo-trax sample reproduces the published CSV") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.csv");
  const auto dir = test::data_path("geotrax-U");
  const TrackTable tracks = io::read_tracks(dir / "results-full/U_video_cut.txt");
  REQUIRE(tracks.size() == 19817);
  const geo::Chain chain(io::read_geo_transf(dir / "results-full/U_video_cut_geo_transf.txt"),
                         geo::read_ortho_text(dir / "U_ortho_affine_refit.txt"), geo::epsg5186());
  const io::FlightLog log = io::read_flight_log(dir / "U_video_cut_flightlog.csv");
  const traffic::FrameTimestamps stamps = io::frame_timestamps(log);
  const traffic::DatasetTable d =
      traffic::postprocess(tracks, chain, traffic::PostprocessOptions{}, {.timestamps = &stamps});
  const auto ours = csv_fields(io::format_dataset(d));
  const auto ref = csv_fields(io::read_file(dir / "results-full/U_video_cut.csv"));
  // The reference has Road_Section/Lane_Number (from an unpublished segmentation): drop them.
  std::vector<std::string> ref_header = ref[0];
  REQUIRE(ref_header.size() == 17);
  REQUIRE(ours[0].size() == 15);
  std::map<std::string, std::size_t> rc, oc;
  for (std::size_t i = 0; i < ref_header.size(); ++i) rc[ref_header[i]] = i;
  for (std::size_t i = 0; i < ours[0].size(); ++i) oc[ours[0][i]] = i;
  REQUIRE(ours.size() == ref.size());  // 19787 rows + header
  struct Stat {
    std::size_t equal = 0;
    double worst_units = 0;
  };
  std::map<std::string, Stat> st;
  const std::map<std::string, int> decimals = {
      {"Ortho_X", 1},   {"Ortho_Y", 1},        {"Local_X", 2},       {"Local_Y", 2},       {"Latitude", 7},
      {"Longitude", 7}, {"Vehicle_Length", 2}, {"Vehicle_Width", 2}, {"Vehicle_Speed", 1}, {"Vehicle_Acceleration", 2}};
  for (std::size_t r = 1; r < ref.size(); ++r) {
    REQUIRE(ref[r].size() == 17);
    REQUIRE(ours[r].size() == 15);
    for (const auto& [name, i] : oc) {
      const std::string& a = ours[r][i];
      const std::string& b = ref[r][rc.at(name)];
      auto& s = st[name];
      if (a == b)
        ++s.equal;
      else if (auto it = decimals.find(name); it != decimals.end())
        s.worst_units = std::max(s.worst_units, last_digit_units(a, b, it->second));
      else
        s.worst_units = 1e9;
    }
  }
  const auto n = static_cast<double>(ref.size() - 1);
  for (const auto& [name, s] : st)
    MESSAGE(name << ": " << s.equal << " / " << ref.size() - 1 << " equal (" << 100.0 * static_cast<double>(s.equal) / n
                 << " %), worst " << s.worst_units << " last-decimal units");
  for (const char* exact : {"Vehicle_ID", "Timestamp", "Frame_Number", "Ortho_X", "Ortho_Y", "Vehicle_Class",
                            "Visibility", "Vehicle_Length", "Vehicle_Width"}) {
    INFO(std::string(exact));
    CHECK(st[exact].equal == ref.size() - 1);
  }
  for (const char* k : {"Vehicle_Speed", "Vehicle_Acceleration"}) {
    INFO(std::string(k));
    CHECK(static_cast<double>(st[k].equal) >= 0.9999 * n);
    CHECK(st[k].worst_units <= 1.0 + 1e-6);
  }
  for (const char* k : {"Latitude", "Longitude"}) {
    INFO(std::string(k));
    CHECK(static_cast<double>(st[k].equal) >= 0.995 * n);
    CHECK(st[k].worst_units <= 1.0 + 1e-6);  // 1e-7 degrees
  }
  for (const char* k : {"Local_X", "Local_Y"}) {
    INFO(std::string(k));
    CHECK(st[k].worst_units <= 1.0 + 1e-6);  // 0.01 m
  }
}

TEST_CASE("Recomputed pixel dimensions match the track file on every track") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  const TrackTable t = io::read_tracks(test::data_path("geotrax-U/results-full/U_video_cut.txt"));
  const traffic::AzimuthFilterEstimator est;
  std::size_t tracks = 0, exact = 0, nan_both = 0;
  double worst = 0;
  traffic::for_each_track(t, [&](const traffic::TrackView& v, std::span<const std::size_t> rows) {
    ++tracks;
    const traffic::Dimensions d = est.estimate(v);
    const double fl = t.length_px[rows[0]], fw = t.width_px[rows[0]];
    INFO("track " << t.id[rows[0]]);
    CHECK(std::isnan(d.length_px) == std::isnan(fl));
    CHECK(std::isnan(d.width_px) == std::isnan(fw));
    if (std::isnan(fl)) {
      ++nan_both;
      return;
    }
    if (format_g_float32(d.length_px) == format_g_float32(fl) && format_g_float32(d.width_px) == format_g_float32(fw))
      ++exact;
    // The file's boxes carry 6 significant digits (%g), so a quartile of them can differ from the
    // reference's (computed from the unrounded boxes) by one unit of the 6th digit at most.
    for (auto [a, b] : {std::pair{d.length_px, fl}, std::pair{d.width_px, fw}}) {
      const double unit = std::pow(10.0, std::floor(std::log10(std::abs(b))) - 5);
      worst = std::max(worst, std::abs(a - b) / unit);
      CHECK(std::abs(a - b) <= 1.0001 * unit);
    }
  });
  MESSAGE(tracks << " tracks: " << exact << " identical at %g, " << nan_both << " NaN in both, worst " << worst
                 << " units of the 6th significant digit");
  CHECK(tracks == 147);
}

TEST_CASE("min_traj_length boundary on the sample") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  const TrackTable t = io::read_tracks(test::data_path("geotrax-U/results-full/U_video_cut.txt"));
  std::map<TrackId, int> count;
  for (auto id : t.id) ++count[id];
  // Dropped by the reference: 6 (14 rows), 140 (9), 155 (7); its shortest kept track has 19 rows,
  // so the sample is consistent with "< 15" (the code's reading, our default) and with "<= 15".
  CHECK(count[6] == 14);
  CHECK(count[140] == 9);
  CHECK(count[155] == 7);
  int shortest_kept = 1 << 30;
  for (auto [id, n] : count)
    if (id != 6 && id != 140 && id != 155) shortest_kept = std::min(shortest_kept, n);
  CHECK(shortest_kept == 19);
  const auto keep = traffic::long_track_rows(t.id, {}, {.min_rows = 15});
  std::set<TrackId> kept;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (keep[i]) kept.insert(t.id[i]);
  CHECK(kept.size() == 144);
  CHECK(!kept.count(6));
}
