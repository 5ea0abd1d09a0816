// SPDX-License-Identifier: MIT
/// @file Tests of the grid runner on small synthetic scenes with stand-in registrars: outputs in
/// the reference's format, results independent of the thread count, resumability, refusal of a
/// folder holding another sweep.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>

#include "geotrack/campaign.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::campaign;

namespace {

/// A deterministic stand-in: an "estimate" that depends on the frame's content and the params.
struct ContentRegistrar {
  double ratio = 0.9;
  std::atomic<int>* calls = nullptr;
  double ref_mean = 0;
  void set_reference(const cv::Mat& f, std::span<const Box>) { ref_mean = cv::mean(f)[0]; }
  Estimate register_frame(const cv::Mat& f, std::span<const Box> boxes) {
    if (calls) ++*calls;
    Estimate e;
    e.status = Status::ok;
    e.ref_from_cur(0, 2) = (cv::mean(f)[0] - ref_mean) * ratio + static_cast<double>(boxes.size());
    return e;
  }
};
static_assert(TrialRegistrar<ContentRegistrar>);

std::vector<Scene> make_scenes() {
  std::vector<Scene> s;
  for (int i = 0; i < 2; ++i) {
    Scene sc;
    sc.name = "scene" + std::to_string(i) + ".png";
    sc.image = cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 + 50 * i, 90, 160));
    cv::circle(sc.image, {20 + 10 * i, 24}, 8, cv::Scalar(250, 10, 10), -1);
    sc.boxes = {{20, 24, 16, 16}, {50, 10, 6, 4}};
    s.push_back(std::move(sc));
  }
  return s;
}

std::vector<Combination> two_combos() {
  return expand_spec(Json::parse(R"({"N": [4], "seed": [0], "detector_name": ["orb"], "filter_ratio": [0.5, 0.9]})"));
}

Json without_times(Json j) {
  for (auto& [name, s] : j["results"].items()) {
    s.erase("Computation_time");
    s.erase("Cpu_time");
  }
  return j;
}

}  // namespace

TEST_CASE("the runner writes the reference's files and results do not depend on the thread count") {
  const auto scenes = make_scenes();
  std::atomic<int> calls{0};
  RegistrarFactory factory = [&](const RegistrationParams& p) {
    return AnyRegistrar(ContentRegistrar{p.filter_ratio, &calls});
  };
  test::TempDir a, b;
  long long last_done = 0, last_total = 0;
  RunnerOptions o1{.threads = 1};
  o1.progress = [&](long long d, long long t) { last_done = d, last_total = t; };
  const SweepReport r1 = run_sweep(two_combos(), scenes, factory, a.path(), o1);
  CHECK(r1.computed == 2);
  CHECK(r1.registrations == 16);
  CHECK(last_done == 16);
  CHECK(last_total == 16);
  CHECK(calls == 16);
  const SweepReport r3 =
      run_sweep(two_combos(), scenes, factory, b.path(), RunnerOptions{.threads = 3, .batch_size = 1});
  CHECK(r3.computed == 2);
  for (const char* f : {"0000001.json", "0000002.json"}) {
    const Json ja = Json::parse(io::read_file(a / f)), jb = Json::parse(io::read_file(b / f));
    CHECK(without_times(ja) == without_times(jb));
    CHECK(ja["results"]["scene0.png"]["Mean_corner_error"].size() == 4);
    CHECK(ja["results"]["scene0.png"]["Cpu_time"].size() == 4);
    CHECK(ja["results"]["scene0.png"]["Cpu_time"][0].get<double>() >= 0);
    CHECK(ja["results"].begin().key() == "scene0.png");
    for (const char* k : {"Mean_IoU", "Homography_error_norm", "Mean_corner_error", "Computation_time"})
      CHECK(ja["results"]["scene1.png"].contains(k));
    CHECK(ja["params"]["detector_name"] == "orb");
  }
  const Json runs = Json::parse(io::read_file(a / "RUNS.json"));
  CHECK(runs["run_number"]["2"]["filter_ratio"] == 0.9);
  CHECK(runs["run_number"]["2"]["N"] == 4);
  const std::string csv = io::read_file(a / "summary.csv");
  CHECK(csv.find("run,detector_name,filter_ratio,trials,hea_1.0px,hea_2.0px,miou_mean") == 0);
  const auto set = read_result_set(a.path());
  REQUIRE(set.size() == 2);
  CHECK(summarize(set[0], {1.0}).trials == 8);
}

TEST_CASE("a finished combination is skipped and a missing one is recomputed") {
  const auto scenes = make_scenes();
  std::atomic<int> calls{0};
  RegistrarFactory factory = [&](const RegistrationParams& p) {
    return AnyRegistrar(ContentRegistrar{p.filter_ratio, &calls});
  };
  test::TempDir dir;
  (void)run_sweep(two_combos(), scenes, factory, dir.path(), {.threads = 2});
  const std::string first = io::read_file(dir / "0000002.json");
  calls = 0;
  const SweepReport again = run_sweep(two_combos(), scenes, factory, dir.path(), {.threads = 2});
  CHECK(again.skipped == 2);
  CHECK(again.computed == 0);
  CHECK(calls == 0);
  std::filesystem::remove(dir / "0000001.json");
  const SweepReport resumed = run_sweep(two_combos(), scenes, factory, dir.path(), {.threads = 2});
  CHECK(resumed.skipped == 1);
  CHECK(resumed.computed == 1);
  CHECK(calls == 8);
  CHECK(std::filesystem::exists(dir / "0000001.json"));
  CHECK(without_times(Json::parse(io::read_file(dir / "0000002.json"))) == without_times(Json::parse(first)));
  // no temporary files left behind
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    CHECK(e.path().string().find(".tmp.") == std::string::npos);
  // a selection computes only some runs; RUNS.json still indexes the whole sweep
  test::TempDir part;
  RunnerOptions only2{.threads = 2};
  only2.select = [](int run) { return run == 2; };
  const SweepReport p1 = run_sweep(two_combos(), scenes, factory, part.path(), only2);
  CHECK(p1.computed == 1);
  CHECK(!std::filesystem::exists(part / "0000001.json"));
  CHECK(Json::parse(io::read_file(part / "RUNS.json"))["run_number"].size() == 2);
  const SweepReport p2 = run_sweep(two_combos(), scenes, factory, part.path(), {.threads = 2});
  CHECK(p2.skipped == 1);
  CHECK(p2.computed == 1);
  // another sweep in the same folder is refused
  const auto other = expand_spec(Json::parse(R"({"N": [4], "detector_name": ["sift"]})"));
  CHECK_THROWS_AS((void)run_sweep(other, scenes, factory, dir.path(), {}), Error);
}

TEST_CASE("a registrar that throws drops the trial and a refused combination stops the run") {
  struct Throwing {
    void set_reference(const cv::Mat&, std::span<const Box>) {}
    Estimate register_frame(const cv::Mat&, std::span<const Box>) { throw std::runtime_error("boom"); }
  };
  test::TempDir dir;
  int logged = 0;
  RunnerOptions o{.threads = 2};
  o.log = [&](const std::string&) { ++logged; };
  const SweepReport r = run_sweep(
      two_combos(), make_scenes(), [](const RegistrationParams&) { return AnyRegistrar(Throwing{}); }, dir.path(), o);
  CHECK(r.dropped == 16);
  CHECK(logged == 16);
  const auto c = read_combination(dir / "0000001.json");
  CHECK(c.dropped == 8);
  CHECK(c.scenes[0].size() == 0);
  test::TempDir dir2;
  CHECK_THROWS_AS((void)run_sweep(two_combos(), make_scenes(),
                                  [](const RegistrationParams&) -> AnyRegistrar { throw Error("method 34 refused"); },
                                  dir2.path(), {}),
                  Error);
  CHECK_THROWS_AS((void)run_sweep(two_combos(), make_scenes(), {}, dir2.path(), {.threads = 0}), Error);
}

TEST_CASE("scene folders are read in sorted order with their YOLO boxes") {
  test::TempDir dir;
  const cv::Mat img(20, 40, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const char* n : {"b.png", "a.png"}) cv::imwrite((dir / n).string(), img);
  io::write_file_atomic(dir / "a.txt", "0 0.5 0.5 0.25 0.5\n");
  io::write_file_atomic(dir / "b.txt", "");
  const auto s = load_scenes(dir.path());
  REQUIRE(s.size() == 2);
  CHECK(s[0].name == "a.png");
  CHECK(s[0].boxes.size() == 1);
  CHECK(s[0].boxes[0] == Box{20, 10, 10, 10});
  std::filesystem::remove(dir / "b.txt");
  CHECK_THROWS_WITH_AS((void)load_scenes(dir.path()), doctest::Contains("missing YOLO box file"), Error);
  io::write_file_atomic(dir / "b.txt", "0 0.5 x 0.2 0.2\n");
  CHECK_THROWS_WITH_AS((void)load_scenes(dir.path()), doctest::Contains("b.txt:1"), Error);
}

TEST_CASE("combinations with the same detection share a trial's features and keep their estimates") {
  // A textured scene where ORB finds features; ratios and max_features vary, so runs 1-2 and
  // 3-4 form two detection groups.
  Scene sc;
  sc.name = "texture.png";
  sc.image = cv::Mat(240, 320, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(sc.image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(sc.image, sc.image, {5, 5}, 1.5);
  sc.boxes = {{100, 100, 30, 20}};
  const std::vector<Scene> scenes{sc};
  const auto combos = expand_spec(Json::parse(
      R"({"N": [3], "seed": [1], "detector_name": ["orb"], "max_features": [500, 800], "filter_ratio": [0.7, 0.9]})"));
  REQUIRE(combos.size() == 4);
  CHECK(same_detection(combos[0].reg, combos[1].reg));
  CHECK_FALSE(same_detection(combos[0].reg, combos[2].reg));
  RegistrarFactory factory = opencv_registrar_factory();
  test::TempDir shared, separate;
  RunnerOptions with{.threads = 2};
  RunnerOptions without{.threads = 1};
  without.share_features = false;
  (void)run_sweep(combos, scenes, factory, shared.path(), with);
  (void)run_sweep(combos, scenes, factory, separate.path(), without);
  for (const char* f : {"0000001.json", "0000002.json", "0000003.json", "0000004.json"}) {
    CAPTURE(f);
    const Json a = Json::parse(io::read_file(shared / f)), b = Json::parse(io::read_file(separate / f));
    CHECK(without_times(a) == without_times(b));
    for (const auto& t : a["results"]["texture.png"]["Computation_time"]) CHECK(t.get<double>() > 0);
  }
  // The estimates are real registrations: corner errors of the mild distortions stay small.
  const Json r = Json::parse(io::read_file(shared / "0000002.json"));
  CHECK(r["results"]["texture.png"]["Mean_corner_error"][0].get<double>() < 5.0);
}

TEST_CASE("the scene's reference features are computed once per reference setting and give each trial's own estimate") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/00972.jpg");
  auto scenes = load_scenes(test::data_path("songdo-scenes"));
  REQUIRE(scenes.size() == 3);
  scenes.erase(scenes.begin());  // 00972 and 03936
  scenes.resize(1);
  // Runs 1 and 2 share a reference (K_ref 4000); run 3 has its own (K_ref 2000).
  const auto combos = expand_spec(Json::parse(
      R"({"N": [2], "seed": [5], "detector_name": ["orb"], "filter_ratio": [0.8, 0.9], "ref_multiplier": [2.0, 1.0]})"));
  REQUIRE(combos.size() == 4);
  test::TempDir dir;
  RunnerOptions o{.threads = 2};
  o.trial_image = TrialImage::grey;
  REQUIRE(run_sweep(combos, scenes, opencv_registrar_factory(), dir.path(), o).computed == 4);
  const Scene& s = scenes[0];
  for (const Combination& c : combos) {
    CAPTURE(c.run);
    AnyRegistrar own = opencv_registrar_factory()(c.reg);
    REQUIRE(own.shares_reference());
    own.set_reference(s.image, s.boxes);  // its own reference, as an independent registration
    Rng rng(c.seed);
    char name[16];
    std::snprintf(name, sizeof name, "%07d.json", c.run);
    const auto got = read_combination(dir.path() / name);
    REQUIRE(got.scenes.size() == 1);
    REQUIRE(got.scenes[0].mean_corner_error.size() == 2);
    for (int t = 0; t < 2; ++t) {
      const DistortionDraw d = draw_distortion(rng, s.image.cols, s.image.rows);
      const Homography h = true_homography(d, s.image.cols, s.image.rows);
      const Estimate e =
          own.register_frame(distort_image(s.image, d), warp_boxes(s.boxes, h, s.image.cols, s.image.rows));
      CHECK(got.scenes[0].mean_corner_error[static_cast<std::size_t>(t)] ==
            metrics::mean_corner_error(h, e.ref_from_cur, s.image.cols, s.image.rows));
    }
  }
}
