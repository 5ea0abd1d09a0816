// SPDX-License-Identifier: MIT
/// @file Tests of the synthetic flight generator: defaults, ground-truth self-consistency (true
/// world positions projected with the true homographies give the true boxes), rendering,
/// determinism for a seed, detector statistics and traffic realism.
#include <doctest/doctest.h>

#include <opencv2/videoio.hpp>

#include <fstream>
#include <map>
#include <sstream>

#include "geotrack/core/text.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/sim.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {

const sim::Scene& scene_00003() {
  static const sim::Scene s =
      sim::load_scene(test::data_path("songdo-scenes/00003.jpg"), test::data_path("songdo-scenes/00003.txt"),
                      {.inpaint_downscale = 4});  // a coarser fill keeps the tests fast
  return s;
}

sim::FlightOptions small_options(double seconds = 3, std::uint32_t seed = 5) {
  sim::FlightOptions o;
  o.seconds = seconds;
  o.frame_w = 480;
  o.frame_h = 270;
  o.seed = seed;
  o.warmup_s = 30;
  return o;
}

std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& p, bool header) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(io::read_file(p));
  std::string line;
  if (header) std::getline(in, line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

}  // namespace

TEST_CASE("sim defaults are pinned") {
  const sim::FlightOptions o;
  CHECK(o.seconds == 60);
  CHECK(o.fps == doctest::Approx(29.97002997));
  CHECK(o.frame_w == 3840);
  CHECK(o.frame_h == 2160);
  CHECK(o.seed == 1);
  CHECK(o.parked == 3);
  CHECK(o.traffic.gsd_m_per_px == 0.05);
  CHECK(o.traffic.desired_speed_kmh == 50);
  CHECK(o.detector.centre_sd_px == doctest::Approx(2.2 / std::sqrt(M_PI / 2)).epsilon(1e-3));
  CHECK(o.detector.miss_prob == 0.01);
  CHECK(o.drone.translation_sd_px == 14);
  CHECK(o.drone.rotation_sd_deg == 0.4);
  CHECK(o.drone.view_zoom == 1.06);
  CHECK(o.geo.centre_lat_deg == 37.39);
  CHECK(o.geo.centre_lon_deg == 126.64);
  sim::FlightOptions bad;
  bad.fps = 0;
  CHECK_THROWS_AS(sim::validate(bad), Error);
  bad = {};
  bad.detector.miss_prob = 2;
  CHECK_THROWS_AS(sim::validate(bad), Error);
}

TEST_CASE("push-pull fill reproduces a constant image and keeps unmasked pixels") {
  cv::Mat img(64, 96, CV_8UC3, cv::Scalar(40, 90, 160)), mask(64, 96, CV_8U, cv::Scalar(0));
  img(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(1, 2, 3));
  cv::Mat holed = img.clone();
  holed(cv::Rect(30, 20, 25, 15)).setTo(cv::Scalar(255, 255, 255));
  mask(cv::Rect(30, 20, 25, 15)).setTo(255);
  const cv::Mat out = sim::push_pull_fill(holed, mask);
  const cv::Vec3b c = out.at<cv::Vec3b>(27, 42);
  CHECK(std::abs(c[0] - 40) <= 1);
  CHECK(std::abs(c[1] - 90) <= 1);
  CHECK(std::abs(c[2] - 160) <= 1);
  CHECK(out.at<cv::Vec3b>(5, 5) == cv::Vec3b(1, 2, 3));
}

TEST_CASE("synthetic georeferencing has the stated GSD in the local CRS") {
  const sim::GeoOptions g;
  const auto a = sim::synthetic_affine(g, 3840, 2160, 0.05);
  const sim::LocalProjection proj;
  const Vec2 c = proj.forward(a.lonlat({1920, 1080}));
  const Vec2 e = proj.forward(a.lonlat({1921, 1080}));
  const Vec2 s = proj.forward(a.lonlat({1920, 1081}));
  CHECK((e - c).norm() == doctest::Approx(0.05).epsilon(1e-6));
  CHECK((s - c).norm() == doctest::Approx(0.05).epsilon(1e-6));
  CHECK(s.y() < c.y());  // image y points south
  const Vec2 ll = a.lonlat({1920, 1080});
  CHECK(ll.y() == doctest::Approx(37.39));
  CHECK(ll.x() == doctest::Approx(126.64));
  const Vec2 back = a.pixel(proj.inverse(proj.forward(a.lonlat({100.25, 2000.75}))));
  CHECK(back.x() == doctest::Approx(100.25).epsilon(1e-9));
  CHECK(back.y() == doctest::Approx(2000.75).epsilon(1e-9));
}

TEST_CASE("written ground truth is self-consistent: world positions and true homographies give the true boxes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto& scene = scene_00003();
  const auto o = small_options(3);
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  test::TempDir dir;
  sim::OutputOptions oo;
  oo.video = false;
  oo.orthophoto = false;
  const auto rep = sim::write_flight(scene, plan, dir.path(), oo);
  REQUIRE(rep.frames == plan.frame_count());
  REQUIRE(rep.truth_rows > 100);

  const auto vid = io::read_vid_transf(dir / "truth" / "vid_transf.txt");
  const Homography ortho_from_ref = io::read_geo_transf(dir / "geo_transf.txt");
  CHECK(vid.size() == plan.frame_count() - 1);
  // truth files keyed by (frame, id)
  std::map<std::pair<long, long>, std::vector<std::string>> mot, states, traj;
  for (auto& r : read_csv(dir / "truth" / "tracks_mot.txt", false)) mot[{std::stol(r[0]) - 1, std::stol(r[1])}] = r;
  for (auto& r : read_csv(dir / "truth" / "states.csv", true)) states[{std::stol(r[0]), std::stol(r[1])}] = r;
  for (auto& r : read_csv(dir / "truth" / "trajectories.csv", true)) traj[{std::stol(r[1]), std::stol(r[0])}] = r;
  REQUIRE(mot.size() == rep.truth_rows);
  REQUIRE(states.size() == mot.size());
  REQUIRE(traj.size() == mot.size());

  // ortho_affine.txt: the text-file form `lng0 lat0 dlng dlat skew_x skew_y`
  std::istringstream af(io::read_file(dir / "ortho_affine.txt"));
  sim::OrthoAffine aff;
  af >> aff.lng0 >> aff.lat0 >> aff.dlng >> aff.dlat >> aff.skew_x >> aff.skew_y;
  const sim::LocalProjection proj;
  const double gsd = o.traffic.gsd_m_per_px;
  std::size_t checked = 0, unclipped = 0;
  double max_err = 0, max_geo_err = 0;
  for (const auto& [key, st] : states) {
    const auto k = static_cast<FrameIndex>(key.first);
    const Homography ref_from_cur = k == 0 ? Homography::Identity() : vid.at(k);
    const Homography cur_from_ortho = ref_from_cur.inverse() * ortho_from_ref.inverse();
    // world (Local_X, Local_Y) -> lon/lat -> orthophoto px (the scene position)
    const auto& tr = traj.at(key);
    const Vec2 px = aff.pixel(proj.inverse({std::stod(tr[4]), std::stod(tr[5])}));
    const Vec2 px_states(std::stod(st[3]), std::stod(st[4]));
    max_geo_err = std::max(max_geo_err, (px - px_states).norm());
    // the oriented vehicle rectangle projected into the frame -> axis-aligned box
    const Box b = sim::vehicle_box(cur_from_ortho, px_states, std::stod(st[5]) * M_PI / 180, std::stod(st[8]) / gsd,
                                   std::stod(st[9]) / gsd);
    const Box c = b.clipped(o.frame_w, o.frame_h);
    const auto& m = mot.at(key);
    const Box mb = Box::from_tlwh({std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5])});
    max_err =
        std::max({max_err, std::abs(c.cx - mb.cx), std::abs(c.cy - mb.cy), std::abs(c.w - mb.w), std::abs(c.h - mb.h)});
    if (b.cx - b.w / 2 >= 0 && b.cy - b.h / 2 >= 0 && b.cx + b.w / 2 <= o.frame_w && b.cy + b.h / 2 <= o.frame_h)
      ++unclipped;
    CHECK(std::abs(std::stod(tr[2]) - px_states.x()) <= 0.05 + 1e-9);  // Ortho_X, 1 decimal
    CHECK(std::abs(std::stod(tr[3]) - px_states.y()) <= 0.05 + 1e-9);
    // visibility flag of the CSV follows the 4-px rule on the unclipped box
    CHECK(tr[13] == (sim::visible_4px(b, o.frame_w, o.frame_h) ? "1" : "0"));
    ++checked;
  }
  INFO("max box error " << max_err << " px, max geo error " << max_geo_err << " px");
  CHECK(checked == rep.truth_rows);
  CHECK(unclipped > checked / 2);
  CHECK(max_err < 0.01);  // boxes printed with 3 decimals
  // Local_X/Y are printed with 2 decimals: at most 0.005 m per axis = 0.141 px diagonal at 0.05 m/px
  CHECK(max_geo_err < 0.1415);
}

TEST_CASE("true kinematics are consistent: finite differences of true positions give the true speeds") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto o = small_options(20, 9);
  const auto plan = sim::plan_flight(scene_00003(), sim::songdo_00003_layout(), o);
  std::map<TrackId, const sim::TruthRow*> prev;
  double max_v = 0, max_a = 0, min_a = 0;
  std::size_t pairs = 0, stops = 0;
  std::map<TrackId, bool> was_moving, counted;
  for (const auto& f : plan.frames)
    for (const auto& r : f) {
      if (!r.in_truth) continue;
      max_v = std::max(max_v, r.speed_mps);
      max_a = std::max(max_a, r.accel_mps2), min_a = std::min(min_a, r.accel_mps2);
      auto it = prev.find(r.id);
      if (it != prev.end() && it->second->frame + 1 == r.frame) {
        const auto& p = *it->second;
        const double ds = (r.scene_px - p.scene_px).norm() * o.traffic.gsd_m_per_px;
        CHECK(ds * o.fps == doctest::Approx((r.speed_mps + p.speed_mps) / 2).epsilon(1e-3).scale(1e-3));
        CHECK((r.speed_mps - p.speed_mps) * o.fps == doctest::Approx(r.accel_mps2).epsilon(1e-6).scale(1e-6));
        if (r.speed_mps > 5) was_moving[r.id] = true;
        if (was_moving[r.id] && r.speed_mps < 0.1 && !counted[r.id]) ++stops, counted[r.id] = true;
        ++pairs;
      }
      prev[r.id] = &r;
    }
  CHECK(pairs > 1000);
  CHECK(stops >= 1);  // stop-and-go at the signal
  CHECK(max_v < 70 / 3.6);
  CHECK(max_v > 30 / 3.6);
  CHECK(max_a <= 1.6 * 1.3 + 1e-9);  // motorcycles accelerate 30 % harder
  CHECK(min_a >= -6.0 - 1e-9);
}

TEST_CASE("vehicles do not overlap and parked vehicles stay put") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto o = small_options(20, 3);
  const auto plan = sim::plan_flight(scene_00003(), sim::songdo_00003_layout(), o);
  std::size_t close = 0, checked = 0;
  for (std::size_t k = 0; k < plan.frame_count(); k += 10) {
    const auto& f = plan.frames[k];
    for (std::size_t i = 0; i < f.size(); ++i)
      for (std::size_t j = i + 1; j < f.size(); ++j) {
        const double d = (f[i].scene_px - f[j].scene_px).norm() * o.traffic.gsd_m_per_px;
        ++checked;
        if (d < (f[i].width_m + f[j].width_m) / 2) ++close;
      }
  }
  CHECK(checked > 1000);
  CHECK(close == 0);
  std::map<TrackId, Vec2> first;
  std::size_t parked = 0;
  for (const auto& f : plan.frames)
    for (const auto& r : f)
      if (r.parked && r.in_truth) {
        ++parked;
        auto [it, fresh] = first.emplace(r.id, r.scene_px);
        CHECK((it->second - r.scene_px).norm() == 0.0);
        CHECK(r.speed_mps == 0.0);
      }
  CHECK(first.size() == 3);
  CHECK(parked > 0);
}

TEST_CASE("rendered frames show the vehicles inside their true boxes") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto& scene = scene_00003();
  auto o = small_options(1);
  o.frame_w = 960;
  o.frame_h = 540;
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  sim::FlightPlan empty = plan;
  for (auto& f : empty.frames) f.clear();
  sim::Renderer with(scene, plan), without(scene, empty);
  const std::size_t k = 10;
  const cv::Mat a = with.render(k), b = without.render(k);
  cv::Mat diff, grey;
  cv::absdiff(a, b, diff);
  cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
  cv::Mat changed = grey > 25;
  cv::Mat inside(changed.size(), CV_8U, cv::Scalar(0));
  for (const auto& r : plan.frames[k]) {
    const BoxXyxy x = r.box.enlarged(0.1).xyxy();
    cv::rectangle(inside, cv::Point(static_cast<int>(x.x1) - 2, static_cast<int>(x.y1) - 2),
                  cv::Point(static_cast<int>(x.x2) + 2, static_cast<int>(x.y2) + 2), cv::Scalar(255), cv::FILLED);
  }
  const int total = cv::countNonZero(changed);
  cv::Mat outside = changed & ~inside;
  INFO("changed px " << total << ", outside the true boxes " << cv::countNonZero(outside));
  CHECK(total > 500);
  CHECK(cv::countNonZero(outside) == 0);
  // most fully visible vehicles change pixels inside their box
  std::size_t seen = 0, full = 0;
  for (const auto& r : plan.frames[k]) {
    if (r.visible_fraction < 1) continue;
    ++full;
    const BoxXyxy x = r.box.xyxy();
    const cv::Rect rr(cv::Point(static_cast<int>(x.x1), static_cast<int>(x.y1)),
                      cv::Point(static_cast<int>(x.x2), static_cast<int>(x.y2)));
    if (cv::countNonZero(changed(rr & cv::Rect(0, 0, a.cols, a.rows))) > 0.1 * rr.area()) ++seen;
  }
  CHECK(full > 5);
  CHECK(seen >= full * 8 / 10);
}

TEST_CASE("the generator is deterministic for a seed") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto& scene = scene_00003();
  const auto layout = sim::songdo_00003_layout();
  const auto p1 = sim::plan_flight(scene, layout, small_options(2, 11));
  const auto p2 = sim::plan_flight(scene, layout, small_options(2, 11));
  const auto p3 = sim::plan_flight(scene, layout, small_options(2, 12));
  CHECK(sim::truth_states(p1) == sim::truth_states(p2));
  CHECK(sim::truth_csv(p1) == sim::truth_csv(p2));
  CHECK(sim::truth_mot(p1) == sim::truth_mot(p2));
  CHECK(sim::truth_states(p1) != sim::truth_states(p3));
  test::TempDir d1, d2;
  sim::OutputOptions oo;
  oo.video = false;
  oo.orthophoto = false;
  (void)sim::write_flight(scene, p1, d1.path(), oo);
  (void)sim::write_flight(scene, p2, d2.path(), oo);
  for (const char* f : {"truth/vid_transf.txt", "truth/trajectories.csv", "geo_transf.txt", "ortho_affine.txt",
                        "detections/video_1.txt", "detections/video_50.txt"})
    CHECK_MESSAGE(io::read_file(d1 / f) == io::read_file(d2 / f), f);
  sim::Renderer r1(scene, p1), r2(scene, p2);
  for (std::size_t k : {0u, 20u}) {
    cv::Mat diff;
    cv::absdiff(r1.render(k), r2.render(k), diff);
    CHECK(cv::countNonZero(diff.reshape(1)) == 0);
  }
}

TEST_CASE("simulated detector matches its noise model") {
  sim::DetectorOptions o;
  o.false_positives_per_frame = 0;
  o.noise_correlation_s = 0;  // independent errors (ids are 0 here anyway)
  sim::SimulatedDetector det(o, 3, 3840, 2160);
  std::vector<sim::TrueObject> truth;
  for (int i = 0; i < 50; ++i) truth.push_back({Box{200.0 + 70 * i, 1000, 92, 42}, 0, 1.0});
  truth.push_back({Box{5, 5, 10, 10}, 0, 0.2});  // too little visible: never detected
  double sum_err = 0;
  std::size_t n = 0, dets = 0;
  for (int k = 0; k < 200; ++k) {
    const auto d = det.detect(truth);
    dets += d.size();
    for (const auto& x : d) {
      // match by nearest true centre
      double best = 1e9;
      for (const auto& t : truth) best = std::min(best, std::hypot(x.box.cx - t.box.cx, x.box.cy - t.box.cy));
      sum_err += best;
      ++n;
      CHECK(x.score >= 0.65);
    }
  }
  const double miss = 1.0 - static_cast<double>(dets) / (200.0 * 50);
  CHECK(sum_err / n == doctest::Approx(2.2).epsilon(0.05));
  CHECK(miss == doctest::Approx(0.01).epsilon(0.5));
  sim::DetectorOptions fp;
  fp.false_positives_per_frame = 2;
  sim::SimulatedDetector det2(fp, 4, 3840, 2160);
  std::size_t fps = 0;
  for (int k = 0; k < 500; ++k) fps += det2.detect({}).size();
  CHECK(fps / 500.0 == doctest::Approx(2.0).epsilon(0.1));
}

TEST_CASE("simulated detector errors are correlated in time per vehicle with the same marginal") {
  sim::DetectorOptions o;
  o.false_positives_per_frame = 0;
  o.miss_prob = 0;
  o.class_confusion_prob = 0;
  o.noise_correlation_s = 1.0;
  const double fps = 30;
  sim::SimulatedDetector det(o, 11, 3840, 2160, fps);
  std::vector<sim::TrueObject> truth;
  for (int i = 0; i < 40; ++i)
    truth.push_back({Box{200.0 + 90 * i, 1000, 92, 42}, 0, 1.0, static_cast<TrackId>(i + 1)});
  // x errors per vehicle and frame (the detector keeps the input order)
  std::vector<std::vector<double>> ex(truth.size());
  for (int k = 0; k < 600; ++k) {
    const auto d = det.detect(truth);
    REQUIRE(d.size() == truth.size());
    for (std::size_t i = 0; i < d.size(); ++i) ex[i].push_back(d[i].box.cx - truth[i].box.cx);
  }
  double s0 = 0, s1 = 0, sum_sq = 0;
  std::size_t n = 0;
  for (const auto& e : ex)
    for (std::size_t k = 1; k < e.size(); ++k)
      s0 += e[k - 1] * e[k - 1], s1 += e[k - 1] * e[k], sum_sq += e[k] * e[k], ++n;
  const double rho = std::exp(-1.0 / fps);
  CHECK(s1 / s0 == doctest::Approx(rho).epsilon(0.01));                          // lag-1 autocorrelation
  CHECK(std::sqrt(sum_sq / n) == doctest::Approx(o.centre_sd_px).epsilon(0.1));  // marginal sd kept
  // Frame-to-frame jitter is sqrt(2 (1 - rho)) of the independent model's.
  double jitter = 0;
  for (const auto& e : ex)
    for (std::size_t k = 1; k < e.size(); ++k) jitter += (e[k] - e[k - 1]) * (e[k] - e[k - 1]);
  CHECK(std::sqrt(jitter / n) == doctest::Approx(o.centre_sd_px * std::sqrt(2 * (1 - rho))).epsilon(0.1));
  CHECK_THROWS_AS(sim::SimulatedDetector(o, 1, 3840, 2160, 0), Error);
}

TEST_CASE("a short flight writes a readable video with one frame per truth frame") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00003.jpg");
  const auto& scene = scene_00003();
  auto o = small_options(1);
  o.frame_w = 320;
  o.frame_h = 180;
  const auto plan = sim::plan_flight(scene, sim::songdo_00003_layout(), o);
  test::TempDir dir;
  sim::OutputOptions oo;
  oo.orthophoto = false;
  const auto rep = sim::write_flight(scene, plan, dir.path(), oo);
  CHECK(!rep.fourcc.empty());
  cv::VideoCapture cap((dir / "video.mp4").string());
  REQUIRE(cap.isOpened());
  CHECK(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)) == 320);
  CHECK(cap.get(cv::CAP_PROP_FPS) == doctest::Approx(29.97).epsilon(1e-3));
  std::size_t frames = 0;
  cv::Mat f;
  while (cap.read(f)) ++frames;
  CHECK(frames == plan.frame_count());
}

TEST_CASE("the built-in segmentation of scene 00003 holds every route in its lanes without overlaps") {
  const sim::Layout l = sim::builtin_layout("00003");
  const auto seg = sim::builtin_segmentation("00003");
  CHECK(seg.lanes.size() == 5 + 3 + 3 + 3 + 5 + 4 + 5 + 3);
  for (const auto& r : l.routes) {
    CAPTURE(r.path.name());
    // the middle of the inbound straight is in an inbound lane, the end of the path in an outbound lane
    const auto in = seg.find(r.path.point(r.stop_s_px / 2));
    REQUIRE(in >= 0);
    CHECK(seg.lanes[static_cast<std::size_t>(in)].section.find("_in") != std::string::npos);
    const auto out = seg.find(r.path.point(r.path.length() - 100));
    REQUIRE(out >= 0);
    CHECK(seg.lanes[static_cast<std::size_t>(out)].section.find("_out") != std::string::npos);
    // no point of the route lies in two polygons
    for (double s = 0; s < r.path.length(); s += 10) {
      int hits = 0;
      for (const auto& p : seg.lanes) hits += traffic::strictly_contains(p.corners, r.path.point(s));
      CHECK(hits <= 1);
    }
  }
  CHECK_THROWS_AS((void)sim::builtin_segmentation("00972"), Error);
}
