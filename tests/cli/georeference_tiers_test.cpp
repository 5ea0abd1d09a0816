// SPDX-License-Identifier: MIT
/// @file `geotrack georeference --geo-source ...` on the geo-trax sample: the ortho tier's output
/// byte for byte as before, the telemetry tier from the real Mavic 3 SRT (speeds within 3 % of
/// the ortho tier's, positions in the image frame without a yaw and in the CRS with one), the gcp
/// and scale tiers, the uncertainty columns, the provenance and the errors; `geotrack synth
/// --layout` over another Songdo scene with its flight log; `geotrack layout`.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "geotrack/app/georeference.hpp"
#include "geotrack/core/md5.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/sim/layout_file.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

namespace {
struct Sample {
  fs::path dir = test::data_path("geotrax-U");
  fs::path tracks = dir / "results-full/U_video_cut.txt";
  [[nodiscard]] std::string ortho_args() const {
    return "--vid-transf '" + (dir / "results-full/U_video_cut_vid_transf.txt").string() + "' --geo-transf '" +
           (dir / "results-full/U_video_cut_geo_transf.txt").string() + "' --ortho-params '" +
           (dir / "U_ortho_affine_refit.txt").string() + "' --flight-log '" +
           (dir / "U_video_cut_flightlog.csv").string() + "'";
  }
};
int georef(const std::string& args, const fs::path& log) { return test::run_geotrack("-q georeference " + args, log); }
/// Median of b / a over rows with a > 5 km/h (speeds), matched by vehicle and frame.
double median_speed_ratio(const traffic::DatasetTable& a, const traffic::DatasetTable& b) {
  std::map<std::pair<TrackId, FrameIndex>, double> sa;
  for (std::size_t i = 0; i < a.size(); ++i) sa[{a.vehicle_id[i], a.frame[i]}] = a.speed_kmh[i];
  std::vector<double> r;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const auto it = sa.find({b.vehicle_id[i], b.frame[i]});
    if (it != sa.end() && it->second > 5 && std::isfinite(b.speed_kmh[i])) r.push_back(b.speed_kmh[i] / it->second);
  }
  REQUIRE(r.size() > 1000);
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
  return r[r.size() / 2];
}
nlohmann::json provenance(const fs::path& csv) {
  return nlohmann::json::parse(test::slurp(csv.parent_path() / (csv.stem().string() + ".georef.json")));
}
}  // namespace

TEST_CASE("cli: georeference tiers on the geo-trax sample") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  const Sample s;
  const std::string tr = "'" + s.tracks.string() + "'";
  // ortho: the default when its inputs are given, byte for byte the output before the tiers
  // existed (MD5 of main's `georeference` on the same arguments)
  REQUIRE(georef(tr + " " + s.ortho_args() + " -o '" + (dir / "ortho.csv").string() + "'", dir / "o.log") == 0);
  CHECK(md5_hex(test::slurp(dir / "ortho.csv")) == "a73967eebffb1d849a09ef70d3fda6df");
  CHECK(provenance(dir / "ortho.csv")["geo_source"] == "ortho");
  const auto ortho = io::read_dataset(dir / "ortho.csv");

  // telemetry from the real SRT, no yaw in it: image axes, latitude/longitude empty, speeds within 3 %
  const std::string srt = "'" + test::data_path("dji-srt/U_video_cut.srt").string() + "'";
  REQUIRE(georef(tr + " --flight-log " + srt + " -o '" + (dir / "tele.csv").string() + "'", dir / "t.log") == 0);
  const auto tele = io::read_dataset(dir / "tele.csv");
  const std::string th = test::slurp(dir / "tele.csv").substr(0, 200),
                    oh = test::slurp(dir / "ortho.csv").substr(0, 200);
  CHECK(th.substr(0, th.find('\n')) == oh.substr(0, oh.find('\n')));  // the same columns
  REQUIRE(tele.size() == ortho.size());
  CHECK(std::isnan(tele.ortho_x[0]));
  CHECK(std::isnan(tele.latitude[0]));
  CHECK(std::isfinite(tele.local_x[0]));
  const auto tp = provenance(dir / "tele.csv");
  CHECK(tp["geo_source"] == "telemetry");
  CHECK(tp["chosen_because"].get<std::string>().find("flight log") != std::string::npos);
  CHECK(tp["lat_lon"].get<std::string>().find("yaw") != std::string::npos);
  CHECK(tp["camera"]["name"] == "mavic3");
  const double ratio = median_speed_ratio(ortho, tele);
  MESSAGE("telemetry / ortho speed (median): " << ratio);
  CHECK(std::abs(ratio - 1) < 0.03);
  // a wrong altitude scales every speed by the same factor
  REQUIRE(georef(tr + " --flight-log " + srt + " --altitude 160.6 -o '" + (dir / "tele_high.csv").string() + "'",
                 dir / "th.log") == 0);
  CHECK(median_speed_ratio(tele, io::read_dataset(dir / "tele_high.csv")) == doctest::Approx(1.1).epsilon(0.002));

  // with the camera yaw (-52 deg: the sample's image up points north-west) the CRS and WGS84 follow
  REQUIRE(georef(tr + " --flight-log " + srt + " --yaw -52 -o '" + (dir / "tele_yaw.csv").string() + "'",
                 dir / "ty.log") == 0);
  const auto ty = io::read_dataset(dir / "tele_yaw.csv");
  CHECK(std::isfinite(ty.latitude[0]));
  std::vector<double> dpos;
  for (std::size_t i = 0; i < ty.size(); ++i)
    dpos.push_back(std::hypot(ty.local_x[i] - ortho.local_x[i], ty.local_y[i] - ortho.local_y[i]));
  std::sort(dpos.begin(), dpos.end());
  MESSAGE("telemetry with yaw vs ortho, median position difference " << dpos[dpos.size() / 2] << " m, 95 % "
                                                                     << dpos[dpos.size() * 95 / 100]);
  CHECK(dpos[dpos.size() / 2] < 8.0);  // the drone's GNSS position (5 logged decimals) and the model's scale

  // uncertainty columns, with the constant registration error (the sample has no _reg_sigma.txt)
  REQUIRE(georef(tr + " --flight-log " + srt + " --uncertainty -o '" + (dir / "tu.csv").string() + "'",
                 dir / "tu.log") == 0);
  const auto tu = io::read_dataset(dir / "tu.csv");
  CHECK(tu.has_uncertainty);
  std::size_t finite = 0;
  for (std::size_t i = 0; i < tu.size(); ++i)
    finite += std::isfinite(tu.position_sigma_m[i]) && tu.position_sigma_m[i] > 0;
  CHECK(finite == tu.size());
  const auto up = provenance(dir / "tu.csv");
  CHECK(up["uncertainty"]["registration"].get<std::string>().find("constant") != std::string::npos);

  // gcp: four points of the published CSV (the stabilised centre and its lon/lat), a homography
  const TrackTable t = io::read_tracks(s.tracks);
  {
    std::ofstream g(dir / "gcp.csv");
    g.precision(12);
    g << "x_px,y_px,lon_deg,lat_deg\n";
    std::map<std::pair<TrackId, FrameIndex>, std::size_t> row;
    for (std::size_t i = 0; i < ortho.size(); ++i) row[{ortho.vehicle_id[i], ortho.frame[i]}] = i;
    const Vec2 want[4] = {Vec2(400, 300), Vec2(3400, 300), Vec2(3400, 1850), Vec2(400, 1850)};
    for (const Vec2& w : want) {
      std::size_t best = 0;
      double bd = 1e300;
      for (std::size_t i = 0; i < t.size(); ++i)
        if (t.frame[i] == 0 && row.count({t.id[i], 0}) && (Vec2(t.cx_s[i], t.cy_s[i]) - w).norm() < bd)
          bd = (Vec2(t.cx_s[i], t.cy_s[i]) - w).norm(), best = i;
      const std::size_t r = row[{t.id[best], 0}];
      g << t.cx_s[best] << "," << t.cy_s[best] << "," << ortho.longitude[r] << "," << ortho.latitude[r] << "\n";
    }
  }
  REQUIRE(georef(tr + " --gcp '" + (dir / "gcp.csv").string() + "' -o '" + (dir / "gcp_out.csv").string() + "'",
                 dir / "g.log") == 0);
  const auto gc = io::read_dataset(dir / "gcp_out.csv");
  const auto gp = provenance(dir / "gcp_out.csv");
  CHECK(gp["geo_source"] == "gcp");
  CHECK(gp["model"] == "homography");
  double worst = 0;
  for (std::size_t i = 0; i < gc.size(); ++i)
    worst = std::max(worst, std::hypot(gc.local_x[i] - ortho.local_x[i], gc.local_y[i] - ortho.local_y[i]));
  MESSAGE("gcp (4 points of the published CSV) vs ortho: worst position difference " << worst << " m");
  CHECK(worst < 0.2);  // the points' 7-decimal latitude/longitude
  CHECK(std::abs(median_speed_ratio(ortho, gc) - 1) < 0.01);

  // scale
  REQUIRE(georef(tr + " --geo-source scale --scale 0.05605 -o '" + (dir / "scale.csv").string() + "'", dir / "s.log") ==
          0);
  const auto sc = io::read_dataset(dir / "scale.csv");
  CHECK(std::abs(median_speed_ratio(ortho, sc) - 1) < 0.02);
  CHECK(provenance(dir / "scale.csv")["lat_lon"].get<std::string>().find("empty") == 0);

  // errors: nothing to georeference with; a control-point file that cannot be fitted; a tier without its inputs
  CHECK(georef(tr + " -o '" + (dir / "x.csv").string() + "'", dir / "e1.log") == 1);
  CHECK(test::slurp(dir / "e1.log").find("--gcp") != std::string::npos);
  std::ofstream(dir / "one.csv") << "x_px,y_px,lon_deg,lat_deg\n1,2,126.6,37.3\n";
  CHECK(georef(tr + " --gcp '" + (dir / "one.csv").string() + "' -o '" + (dir / "x.csv").string() + "'",
               dir / "e2.log") == 1);
  CHECK(test::slurp(dir / "e2.log").find("one.csv") != std::string::npos);
  CHECK(georef(tr + " --geo-source scale -o '" + (dir / "x.csv").string() + "'", dir / "e3.log") == 1);
  CHECK(test::slurp(dir / "e3.log").find("--scale") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "x.csv"));
}

TEST_CASE("app::georeference: the library call writes the program's bytes (ortho and telemetry tiers)") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  const Sample s;
  const TrackTable tracks = io::read_tracks(s.tracks);
  const std::string tr = "'" + s.tracks.string() + "'";
  // ortho, chosen automatically
  REQUIRE(georef(tr + " " + s.ortho_args() + " -o '" + (dir / "cli.csv").string() + "'", dir / "o.log") == 0);
  app::GeoreferenceConfig g;
  g.tracks = s.tracks;
  g.vid_transf = s.dir / "results-full/U_video_cut_vid_transf.txt";
  g.geo_transf = s.dir / "results-full/U_video_cut_geo_transf.txt";
  g.ortho_params = s.dir / "U_ortho_affine_refit.txt";
  g.flight_log = s.dir / "U_video_cut_flightlog.csv";
  const app::GeoreferenceResult r = app::georeference(tracks, g);
  CHECK(r.tier == app::GeoTier::ortho);
  CHECK(r.reason.find("auto") == 0);
  CHECK(r.unlocated.dropped == 0);
  CHECK(r.frame_without_homography == -1);
  CHECK(r.warnings.empty());
  app::write_georeference(r, g, dir / "lib.csv");
  CHECK(test::slurp(dir / "lib.csv") == test::slurp(dir / "cli.csv"));
  // telemetry from the SRT with a yaw and the uncertainty columns
  const fs::path srt = test::data_path("dji-srt/U_video_cut.srt");
  REQUIRE(georef(tr + " --geo-source telemetry --flight-log '" + srt.string() +
                     "' --yaw -52 --uncertainty --error-draws 20 --error-draw-seed 5 -o '" +
                     (dir / "tcli.csv").string() + "'",
                 dir / "t.log") == 0);
  app::GeoreferenceConfig t;
  t.tracks = s.tracks;
  t.geo_source = app::GeoTier::telemetry;
  t.flight_log = srt;
  t.yaw_deg = -52;
  t.uncertainty = true;
  t.error_draws = 20, t.error_draw_seed = 5;
  const app::GeoreferenceResult tr2 = app::georeference(tracks, t);
  CHECK(tr2.tier == app::GeoTier::telemetry);
  CHECK(tr2.provenance["camera"]["name"] == "mavic3");
  app::write_georeference(tr2, t, dir / "tlib.csv");
  CHECK(test::slurp(dir / "tlib.csv") == test::slurp(dir / "tcli.csv"));
  // the error draws: the same file from both, 20 draws of every row, the header first
  const std::string draws = test::slurp(dir / "tcli.draws.csv");
  CHECK(test::slurp(dir / "tlib.draws.csv") == draws);
  CHECK(draws.rfind("Draw,Vehicle_ID,Frame_Number,Local_X,Local_Y,Vehicle_Speed\n", 0) == 0);
  CHECK(static_cast<std::size_t>(std::count(draws.begin(), draws.end(), '\n')) == 20 * tr2.dataset.size() + 1);
  REQUIRE(tr2.draws.draws == 20);
  REQUIRE(tr2.draws.rows == tr2.dataset.size());
  CHECK(provenance(dir / "tcli.csv")["uncertainty"]["error_draws"]["draws"] == 20);
  // the telemetry tier's error is mostly the clip's (GNSS 1.5 m, yaw): the mean shift of a draw's rows
  // stays ~1 m where independent rows would average it to ~0.02 m
  double ms = 0;
  for (std::size_t r = 0; r < tr2.draws.draws; ++r) {
    double m = 0;
    for (std::size_t i = 0; i < tr2.draws.rows; ++i) m += tr2.draws.dx_m[tr2.draws.at(r, i)];
    m /= static_cast<double>(tr2.draws.rows);
    ms += m * m;
  }
  CHECK(std::sqrt(ms / 20) > 0.5);
  // --error-draws alone adds the sigma columns
  t.uncertainty = false, t.error_draws = 2;
  CHECK(app::georeference(tracks, t).dataset.has_uncertainty);
  // bad values name the option and the value
  app::GeoreferenceConfig bad;
  bad.frame_width_px = 0;
  CHECK_THROWS_WITH_AS(app::validate(bad), doctest::Contains("--frame-size"), Error);
  bad = {};
  bad.error_draws = 100001;
  CHECK_THROWS_WITH_AS(app::validate(bad), doctest::Contains("--error-draws"), Error);
  bad = {};
  bad.geo_source = app::GeoTier::scale;
  CHECK_THROWS_WITH_AS((void)app::georeference(tracks, bad), doctest::Contains("--scale"), Error);
  CHECK(app::parse_geo_tier("gcp") == app::GeoTier::gcp);
  CHECK_THROWS_WITH_AS((void)app::parse_geo_tier("telemetri"), doctest::Contains("'telemetri'"), Error);
}

TEST_CASE("cli: synth over scene 00972 with its layout file writes the flight log of its camera") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  const std::string layout = (test::source_dir() / "examples/data/layouts/00972.layout").string();
  REQUIRE(test::run_geotrack("-q synth --scene '" + test::data_path("songdo-scenes/00972.jpg").string() +
                                 "' --layout '" + layout + "' --out '" + (dir / "f").string() +
                                 "' --seconds 2 --size 960x540 --warmup 30 --no-video --no-detections",
                             dir / "s.log") == 0);
  const io::FlightLog log = io::read_flight_log(dir / "f/flight_log.csv");
  REQUIRE(log.size() == 59);
  CHECK(log[0].camera == "mavic3");
  CHECK(log[0].gb_yaw.has_value());
  CHECK(*log[0].rel_alt > 20);
  const auto j = nlohmann::json::parse(test::slurp(dir / "f/synth.json"));
  CHECK(j["scene"]["layout"] == "00972.layout");
  CHECK(j["camera"]["model"] == "mavic3");
  CHECK(fs::exists(dir / "f/truth/camera.csv"));
  CHECK(fs::exists(dir / "f/flight_log.srt"));
  // a layout traced on another image size is refused
  CHECK(test::run_geotrack("-q synth --scene '" + (test::source_dir() / "examples/data/00003.jpg").string() +
                               "' --layout '" + layout + "' --out '" + (dir / "g").string() +
                               "' --seconds 1 --no-video --no-detections",
                           dir / "g.log") == 0);  // 00003.jpg is also 3840 x 2160: accepted
  CHECK(test::run_geotrack("-q synth --scene '" + test::data_path("songdo-scenes/00972.jpg").string() + "' --out '" +
                               (dir / "h").string() + "' --seconds 1 --no-video --no-detections",
                           dir / "h.log") == 1);  // no built-in layout named 00972: the file is needed
}

TEST_CASE("cli: layout writes the built-in layout and checks and draws a file and exports its lanes") {
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  REQUIRE(test::run_geotrack("-q layout --builtin 00003 -o '" + (dir / "b.layout").string() + "' --to-segmentation '" +
                                 (dir / "seg.csv").string() + "' --draw '" +
                                 (test::source_dir() / "examples/data/00003.jpg").string() + "' --png '" +
                                 (dir / "b.png").string() + "'",
                             dir / "b.log") == 0);
  const sim::LayoutSpec s = sim::read_layout(dir / "b.layout");
  CHECK(s.routes.size() == 15);
  CHECK(fs::file_size(dir / "b.png") > 10000);
  REQUIRE(test::run_geotrack("layout --from-segmentation '" + (dir / "seg.csv").string() + "' -o '" +
                                 (dir / "d.layout").string() + "'",
                             dir / "d.log") == 0);
  CHECK(test::slurp(dir / "d.log").find("no dataset") != std::string::npos);
  CHECK(sim::read_layout(dir / "d.layout").lanes.size() == s.lanes.size());
  std::ofstream(dir / "bad.layout") << "geotrack-layout 1\nlane a 10 0,0\n";
  CHECK(test::run_geotrack("layout --check '" + (dir / "bad.layout").string() + "'", dir / "bad.log") == 1);
  CHECK(test::slurp(dir / "bad.log").find("bad.layout:2") != std::string::npos);
}
