// SPDX-License-Identifier: MIT
/// @file The training-data library: YOLO / YOLO-OBB label files and their conversions, class maps,
/// COCO writing and reading (io/labels.hpp), eligible frames and random / balanced frame draws
/// (io/frame_sampling.hpp). The same code on the real Songdo labels: tests/cli/training_data_test.cpp.
#include <doctest/doctest.h>

#include <fstream>
#include <set>

#include "geotrack/io/frame_sampling.hpp"
#include "geotrack/io/labels.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::io;

TEST_CASE("training labels: HBB and OBB read and convert and a bad line names file line and field") {
  test::TempDir dir;
  std::ofstream(dir / "a.txt") << "2 0.5 0.25 0.2 0.1\n\n1 0.1 0.1 0.3 0.1 0.3 0.2 0.1 0.2 0.9\n";
  const auto l = read_training_labels(dir / "a.txt");
  REQUIRE(l.size() == 2);
  CHECK_FALSE(l[0].oriented);
  CHECK(l[0].cls == 2);
  const auto c = l[0].corners();
  CHECK(c[0] == doctest::Approx(0.4));
  CHECK(c[1] == doctest::Approx(0.2));
  CHECK(c[4] == doctest::Approx(0.6));
  CHECK(c[7] == doctest::Approx(0.3));
  CHECK(l[1].oriented);
  CHECK(l[1].has_score);
  CHECK(l[1].score == doctest::Approx(0.9));
  const auto h = l[1].to_hbb();
  CHECK(h.v[0] == doctest::Approx(0.2));
  CHECK(h.v[1] == doctest::Approx(0.15));
  CHECK(h.v[2] == doctest::Approx(0.2));
  CHECK(h.v[3] == doctest::Approx(0.1));
  CHECK(format_training_label(l[0].to_obb().to_hbb()) == "2 0.500000 0.250000 0.200000 0.100000");
  CHECK(format_training_label(l[1], false) ==
        "1 0.100000 0.100000 0.300000 0.100000 0.300000 0.200000 0.100000 0.200000");

  std::ofstream(dir / "b.txt") << "0 0.5 0.5 0.1 0.1\n0 0.5 0.5 -0.1 0.1\n";
  try {
    (void)read_training_labels(dir / "b.txt");
    FAIL("no error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK(m.find("b.txt:2") != std::string::npos);
    CHECK(m.find("'w'") != std::string::npos);
  }
  std::ofstream(dir / "c.txt") << "0 0.5 0.5 0.1\n";
  CHECK_THROWS_AS((void)read_training_labels(dir / "c.txt"), Error);
  std::ofstream(dir / "d.txt") << "x 0.5 0.5 0.1 0.1\n";
  CHECK_THROWS_AS((void)read_training_labels(dir / "d.txt"), Error);
}

TEST_CASE("training labels: class maps from a spec or a names file") {
  CHECK(parse_class_map("").name(3) == "motorcycle");
  const auto m = parse_class_map("0=car, 1=bus");
  CHECK(m.name(0) == "car");
  CHECK(m.name(1) == "bus");
  CHECK(m.name(7) == "7");
  CHECK_THROWS_AS((void)parse_class_map("0car"), Error);
  CHECK_THROWS_AS((void)parse_class_map("0=car,0=bus"), Error);
  CHECK_THROWS_AS((void)parse_class_map("-1=car"), Error);
  test::TempDir dir;
  std::ofstream(dir / "names.txt") << "car\n\nvan\n";
  const auto f = parse_class_map((dir / "names.txt").string());
  CHECK(f.name(1) == "van");
}

TEST_CASE("training labels: COCO written and read back gives the same labels and relative paths") {
  test::TempDir dir;
  TrainingLabel a;
  a.cls = 1, a.v = {0.123456, 0.654321, 0.01, 0.02, 0, 0, 0, 0};
  const TrainingLabel o = a.to_obb();
  std::vector<CocoImageEntry> im = {{relative_forward_path(dir / "img" / "x.jpg", dir.path()), 3840, 2160, {a, o}},
                                    {relative_forward_path(dir / "img" / "sub" / "y.png", dir.path()), 100, 50, {}}};
  CHECK(im[0].file_name == "img/x.jpg");
  CHECK(im[1].file_name == "img/sub/y.png");
  write_coco_dataset(dir / "d.json", im, parse_class_map("1=bus"), 1);
  const auto back = read_coco_training_set(dir / "d.json", 1, true);
  REQUIRE(back.images.size() == 2);
  CHECK(back.images[0].file_name == "img/x.jpg");
  CHECK(back.images[1].labels.empty());
  REQUIRE(back.images[0].labels.size() == 2);
  CHECK(format_training_label(back.images[0].labels[0]) == format_training_label(a));
  CHECK(format_training_label(back.images[0].labels[1]) == format_training_label(o));
  CHECK(back.classes.name(1) == "bus");
  // Category ids below the first id are an error naming the JSON path.
  try {
    (void)read_coco_training_set(dir / "d.json", 5);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("annotations[0].category_id") != std::string::npos);
  }
}

TEST_CASE("frame sampling: eligible frames and filters and deterministic random and balanced draws") {
  FlightLog log;
  for (FrameIndex k = 0; k < 100; ++k) {
    FlightLogRecord r;
    r.frame = k, r.rel_alt = k < 40 ? 50.0 : 120.0;
    log.push_back(r);
  }
  EligibilityOptions o;
  o.skip_start_s = 0.5, o.skip_end_s = 1;  // 10 fps: frames 5..89
  auto e = eligible_frames(100, 10, log, o);
  REQUIRE(e.size() == 85);
  CHECK(e.front() == 5);
  CHECK(e.back() == 89);
  o.filters = {parse_log_filter("rel_alt=80:")};
  e = eligible_frames(100, 10, log, o);
  REQUIRE(e.size() == 50);
  CHECK(e.front() == 40);
  CHECK_THROWS_AS((void)eligible_frames(100, 10, {}, o), Error);
  CHECK_THROWS_AS((void)parse_log_filter("height=1:2"), Error);
  CHECK_THROWS_AS((void)parse_log_filter("rel_alt=5:1"), Error);
  CHECK_THROWS_AS((void)parse_log_filter("rel_alt"), Error);
  CHECK(parse_log_filter("rel_alt=:150").hi == 150);

  std::vector<std::vector<FrameIndex>> el = {e, {0, 1, 2}};
  const auto r1 = sample_frames(el, 20, SamplingMode::random, 42);
  const auto r2 = sample_frames(el, 20, SamplingMode::random, 42);
  REQUIRE(r1.size() == 20);
  CHECK(std::equal(r1.begin(), r1.end(), r2.begin(),
                   [](auto a, auto b) { return a.video == b.video && a.frame == b.frame; }));
  std::set<std::pair<std::size_t, FrameIndex>> u;
  for (const auto& s : r1) u.insert({s.video, s.frame});
  CHECK(u.size() == 20);  // without replacement
  const auto b = sample_frames(el, 20, SamplingMode::balanced, 1);
  CHECK(std::count_if(b.begin(), b.end(), [](auto s) { return s.video == 1; }) == 3);  // all it has
  CHECK(std::count_if(b.begin(), b.end(), [](auto s) { return s.video == 0; }) == 17);
  const auto b2 = sample_frames({e, e, e}, 10, SamplingMode::balanced, 1);
  CHECK(std::count_if(b2.begin(), b2.end(), [](auto s) { return s.video == 0; }) == 4);
  CHECK(std::count_if(b2.begin(), b2.end(), [](auto s) { return s.video == 2; }) == 3);
  CHECK(sample_frames(el, 1000, SamplingMode::random, 3).size() == 53);
  // Uniform draws: each of 4 values about a quarter of 40000.
  std::mt19937_64 rng(5);
  int n[4] = {0, 0, 0, 0};
  for (int i = 0; i < 40000; ++i) ++n[uniform_below(rng, 4)];
  for (int k : n) CHECK(std::abs(k - 10000) < 400);
}
