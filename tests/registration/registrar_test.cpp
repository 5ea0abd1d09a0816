// SPDX-License-Identifier: MIT
/// @file Registrar behaviour on degenerate input (blank frames, everything masked, identical
/// frames, a different size), the failure policy, the shared reference, AnyRegistrar and
/// stabilize_boxes.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include <thread>

#include "geotrack/registration.hpp"
#include "registration_scenes.hpp"

using namespace geotrack;
using namespace geotrack::registration;

// Explicit instantiations: every member compiles for these policy combinations.
#ifndef GEOTRACK_INSTANCES  // else src/instances/registration.cpp holds it (one definition)
template class geotrack::registration::Registrar<features::Orb, matching::BruteForceMatcher, robust::OpenCvFitter>;
#endif
template class geotrack::registration::Registrar<features::Sift, matching::FlannMatcher, robust::OpenCvFitter>;
template class geotrack::registration::Registrar<features::Akaze, matching::FlannMatcher, robust::OpenCvFitter>;
static_assert(WrappableRegistrar<PaperRegistrar>);
static_assert(!FrameRegistrar<int>);

namespace {

/// A textured BGR test image (blurred noise and shapes), deterministic.
cv::Mat texture(int w = 640, int h = 480, int seed = 1) {
  cv::Mat img(h, w, CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, {5, 5}, 1.5);
  for (int i = 0; i < 60; ++i) {
    const cv::Point c(rng.uniform(0, w), rng.uniform(0, h));
    cv::circle(img, c, rng.uniform(5, 30), cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)),
               cv::FILLED);
  }
  return img;
}

cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(img, out, m, img.size());
  return out;
}

bool is_identity(const Homography& h) { return h == Homography::Identity(); }

}  // namespace

TEST_CASE("two identical frames register to the identity") {
  const cv::Mat a = texture();
  PaperRegistrar reg;
  REQUIRE(reg.set_reference(a, {}).ok());
  const auto rep = reg.register_frame(a, {});
  REQUIRE(rep.status == Status::ok);
  CHECK(rep.fallback == Fallback::none);
  CHECK(rep.inliers > 100);
  CHECK(metrics::mean_corner_error(Homography::Identity(), rep.ref_from_cur, a.cols, a.rows) < 0.05);
  CHECK(rep.keypoints_ref > rep.keypoints_cur / 2);
  CHECK(rep.ms.total_ms > 0);
  CHECK(rep.ms.detect_ms > 0);
}

TEST_CASE("a shifted frame gives the shift") {
  const cv::Mat a = texture();
  PaperRegistrar reg;
  REQUIRE(reg.set_reference(a, {}).ok());
  const auto rep = reg.register_frame(shifted(a, 12, -7), {});
  REQUIRE(rep.ok());
  Homography cur_from_ref = Homography::Identity();
  cur_from_ref(0, 2) = 12;
  cur_from_ref(1, 2) = -7;
  CHECK(metrics::mean_corner_error(cur_from_ref, rep.ref_from_cur, a.cols, a.rows) < 0.5);
  // Grey input gives the same result as BGR.
  cv::Mat grey;
  cv::cvtColor(shifted(a, 12, -7), grey, cv::COLOR_BGR2GRAY);
  CHECK(reg.register_frame(grey, {}).estimate == rep.estimate);
}

TEST_CASE("blank frames give statuses and the failure policy") {
  const cv::Mat a = texture();
  const cv::Mat blank(a.size(), CV_8UC3, cv::Scalar::all(0));
  const cv::Mat grey_blank(a.size(), CV_8UC3, cv::Scalar::all(128));

  SUBCASE("no good homography yet: unchanged") {
    PaperRegistrar reg;
    REQUIRE(reg.set_reference(a, {}).ok());
    const auto rep = reg.register_frame(blank, {});
    CHECK(rep.status == Status::too_few_features);
    CHECK(rep.keypoints_cur == 0);
    CHECK(rep.fallback == Fallback::unchanged);
    CHECK(is_identity(rep.ref_from_cur));
    CHECK(rep.warn_few_matches);
    CHECK(rep.warn_few_inliers);
    CHECK(reg.register_frame(grey_blank, {}).status == Status::too_few_features);
  }
  SUBCASE("after a good frame: the last good homography") {
    PaperRegistrar reg;
    REQUIRE(reg.set_reference(a, {}).ok());
    const auto good = reg.register_frame(shifted(a, 5, 3), {});
    REQUIRE(good.ok());
    const auto rep = reg.register_frame(blank, {});
    CHECK(rep.status == Status::too_few_features);
    CHECK(rep.fallback == Fallback::last_good);
    CHECK(rep.ref_from_cur == good.ref_from_cur);
    reg.reset_history();
    CHECK(reg.register_frame(blank, {}).fallback == Fallback::unchanged);
  }
  SUBCASE("benchmark mode: identity") {
    PaperRegistrar reg(RegistrarOptions{.benchmark_mode = true});
    REQUIRE(reg.set_reference(a, {}).ok());
    REQUIRE(reg.register_frame(shifted(a, 5, 3), {}).ok());
    const auto rep = reg.register_frame(blank, {});
    CHECK(rep.fallback == Fallback::identity);
    CHECK(is_identity(rep.ref_from_cur));
  }
  SUBCASE("blank reference") {
    PaperRegistrar reg;
    CHECK(reg.set_reference(blank, {}).status == Status::too_few_features);
    const auto rep = reg.register_frame(a, {});
    CHECK(rep.status == Status::too_few_features);
    CHECK(rep.keypoints_ref == 0);
    CHECK(is_identity(rep.ref_from_cur));
  }
}

TEST_CASE("a frame with every pixel masked has no features") {
  const cv::Mat a = texture();
  PaperRegistrar reg;
  REQUIRE(reg.set_reference(a, {}).ok());
  const std::vector<Box> all{{320, 240, 640, 480}};
  const auto rep = reg.register_frame(a, all);
  CHECK(rep.status == Status::too_few_features);
  CHECK(rep.keypoints_cur == 0);
  CHECK(is_identity(rep.ref_from_cur));
  // A masked-out reference likewise.
  PaperRegistrar reg2;
  CHECK(reg2.set_reference(a, all).status == Status::too_few_features);
  CHECK(reg2.register_frame(a, {}).status == Status::too_few_features);
}

TEST_CASE("a frame of another size than the reference is refused with a status") {
  const cv::Mat a = texture();
  PaperRegistrar reg;
  REQUIRE(reg.set_reference(a, {}).ok());
  const cv::Mat smaller = a(cv::Rect(0, 0, 600, 400)).clone();
  const auto rep = reg.register_frame(smaller, {});
  CHECK(rep.status == Status::size_mismatch);
  CHECK(is_identity(rep.ref_from_cur));
  // Allowed explicitly, a crop registers as the identity.
  PaperRegistrar lax(RegistrarOptions{.allow_size_mismatch = true});
  REQUIRE(lax.set_reference(a, {}).ok());
  const auto ok = lax.register_frame(smaller, {});
  REQUIRE(ok.ok());
  CHECK(metrics::mean_corner_error(Homography::Identity(), ok.ref_from_cur, 600, 400) < 0.5);
}

TEST_CASE("empty and unsupported frames") {
  const cv::Mat a = texture();
  PaperRegistrar reg;
  // No reference yet: a broken precondition, asserted (the default handler throws logic_error).
  CHECK_THROWS_AS((void)reg.register_frame(a, {}), std::logic_error);
  CHECK(reg.set_reference(cv::Mat(), {}).status == Status::empty_input);
  REQUIRE(reg.set_reference(a, {}).ok());
  CHECK(reg.register_frame(cv::Mat(), {}).status == Status::empty_input);
  const cv::Mat deep(a.size(), CV_16UC1, cv::Scalar(1000));
  CHECK_THROWS_WITH_AS((void)reg.register_frame(deep, {}), doctest::Contains("8-bit"), Error);
}

TEST_CASE("a reference shared read-only between registrars in two threads") {
  const cv::Mat a = texture(), b = shifted(a, 9, 4);
  PaperRegistrar first;
  auto [ref, rep] = first.make_reference(a, {});
  REQUIRE(rep.ok());
  first.set_reference(ref);
  const auto expect = first.register_frame(b, {});
  REQUIRE(expect.ok());
  Homography got[2];
  std::thread threads[2];
  for (int i = 0; i < 2; ++i)
    threads[i] = std::thread([&, i] {
      PaperRegistrar r;
      r.set_reference(ref);
      got[i] = r.register_frame(b, {}).estimate;
    });
  for (auto& t : threads) t.join();
  CHECK(got[0] == expect.estimate);
  CHECK(got[1] == expect.estimate);
  CHECK(ref.use_count() >= 2);
}

TEST_CASE("AnyRegistrar from the default configuration equals PaperRegistrar") {
  const cv::Mat a = texture(), b = shifted(a, -6, 11);
  PaperRegistrar paper;
  REQUIRE(paper.set_reference(a, {}).ok());
  const auto expect = paper.register_frame(b, {});
  AnyRegistrar any = make_registrar(RegistrationConfig{});
  REQUIRE(any.set_reference(a, {}).ok());
  const auto got = any.register_frame(b, {});
  REQUIRE(got.ok());
  CHECK(got.estimate == expect.estimate);
  CHECK(got.good_matches == expect.good_matches);
  CHECK(any.options().max_features == 2000);
}

TEST_CASE_TEMPLATE("every detector and matcher registers a shifted frame through the registrar", Cfg,
                   std::integral_constant<int, 0>, std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                   std::integral_constant<int, 3>, std::integral_constant<int, 4>, std::integral_constant<int, 5>) {
  constexpr DetectorKind kinds[] = {DetectorKind::orb,   DetectorKind::sift, DetectorKind::rsift,
                                    DetectorKind::brisk, DetectorKind::kaze, DetectorKind::akaze};
  const cv::Mat a = texture(320, 240), b = shifted(a, 7, -5);
  Homography cur_from_ref = Homography::Identity();
  cur_from_ref(0, 2) = 7;
  cur_from_ref(1, 2) = -5;
  using F = matching::FilterKind;
  // Every filter with the fast detector, the ratio test (both matchers) with the others.
  const bool all_filters = kinds[Cfg::value] == DetectorKind::orb || kinds[Cfg::value] == DetectorKind::akaze;
  for (auto [m, f] : {std::pair{MatcherKind::bf, F::ratio}, std::pair{MatcherKind::flann, F::ratio},
                      std::pair{MatcherKind::bf, F::none}, std::pair{MatcherKind::bf, F::distance},
                      std::pair{MatcherKind::flann, F::distance}}) {
    if (!all_filters && f != F::ratio) continue;
    RegistrationConfig c;
    c.detector = kinds[Cfg::value];
    // The reference's threshold models are fitted to 4K drone frames; this small synthetic
    // image needs lower fixed thresholds.
    if (c.detector == DetectorKind::brisk) c.detector_threshold = 40;
    if (c.detector == DetectorKind::kaze || c.detector == DetectorKind::akaze) c.detector_threshold = 0.0005;
    c.matcher = m;
    c.filter = f;
    c.downsample = 1.0;
    c.max_features = 500;
    AnyRegistrar r = make_registrar(c);
    REQUIRE(r.set_reference(a, {}).ok());
    const auto rep = r.register_frame(b, {});
    INFO(to_string(c.detector) << " " << to_string(m) << " " << to_string(f));
    REQUIRE(rep.ok());
    CHECK(metrics::mean_corner_error(cur_from_ref, rep.ref_from_cur, a.cols, a.rows) < 1.0);
  }
}

TEST_CASE("affine and similarity models register through the registrar") {
  const cv::Mat a = texture(), b = shifted(a, 4, 6);
  Homography cur_from_ref = Homography::Identity();
  cur_from_ref(0, 2) = 4;
  cur_from_ref(1, 2) = 6;
  for (auto [model, method] :
       {std::pair{robust::ModelKind::affine, 38}, std::pair{robust::ModelKind::affine, 8},
        std::pair{robust::ModelKind::similarity, 8}, std::pair{robust::ModelKind::similarity, 4}}) {
    RegistrationConfig c;
    c.model = model;
    c.method = method;
    AnyRegistrar r = make_registrar(c);
    REQUIRE(r.set_reference(a, {}).ok());
    const auto rep = r.register_frame(b, {});
    REQUIRE(rep.ok());
    CHECK(rep.estimate(2, 0) == 0);
    CHECK(rep.estimate(2, 1) == 0);
    CHECK(metrics::mean_corner_error(cur_from_ref, rep.ref_from_cur, a.cols, a.rows) < 0.5);
  }
}

TEST_CASE("stabilize_boxes maps the four corners and keeps unmappable boxes") {
  Homography h = Homography::Identity();
  h(0, 2) = 10;
  h(1, 2) = -5;
  const std::vector<Box> boxes{{100, 50, 20, 10}, {0, 0, 4, 4}};
  auto s = stabilize_boxes(boxes, h);
  REQUIRE(s.boxes.size() == 2);
  CHECK(s.boxes[0] == Box{110, 45, 20, 10});
  CHECK(s.num_degenerate == 0);
  // A 90-degree rotation swaps width and height.
  Homography r;
  r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  s = stabilize_boxes(boxes, r);
  CHECK(s.boxes[0].w == doctest::Approx(10));
  CHECK(s.boxes[0].h == doctest::Approx(20));
  CHECK(s.boxes[0].cx == doctest::Approx(-50));
  CHECK(s.boxes[0].cy == doctest::Approx(100));
  // A line at infinity through the box: kept unchanged and counted.
  Homography inf = Homography::Identity();
  inf(2, 0) = -1.0 / 98;  // x = 98 maps to infinity: corner (90, .) fine, (110, .) beyond
  inf(2, 2) = 1;
  const std::vector<Box> one{{98, 50, 0, 10}};
  s = stabilize_boxes(one, inf);
  CHECK(s.num_degenerate == 1);
  CHECK(s.boxes[0] == one[0]);
}

TEST_CASE("fused grey and half-size conversion gives the bytes of cvtColor then resize") {
  const auto plain = [](const cv::Mat& frame) {
    cv::Mat grey, small;
    cv::cvtColor(frame, grey, frame.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    cv::resize(grey, small, cv::Size(), 0.5, 0.5, cv::INTER_LINEAR);
    return small;
  };
  // Random bytes (every rounding case of both steps), sizes with a partial last strip.
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(642, 70), cv::Size(3840, 2160), cv::Size(2, 2)}) {
    for (const int type : {CV_8UC3, CV_8UC4}) {
      CAPTURE(size);
      CAPTURE(type);
      cv::Mat frame(size, type);
      cv::randu(frame, 0, 256);
      REQUIRE(geotrack::detail::can_grey_half(frame, 0.5));
      cv::Mat strip, fused;
      geotrack::detail::grey_half(frame, strip, fused);
      const cv::Mat expect = plain(frame);
      REQUIRE(fused.size() == expect.size());
      CHECK(cv::countNonZero(fused != expect) == 0);
    }
  }
  // Frames where the fused path is not exact are refused (and take the plain path).
  CHECK_FALSE(geotrack::detail::can_grey_half(cv::Mat(481, 640, CV_8UC3), 0.5));
  CHECK_FALSE(geotrack::detail::can_grey_half(cv::Mat(480, 641, CV_8UC3), 0.5));
  CHECK_FALSE(geotrack::detail::can_grey_half(cv::Mat(480, 640, CV_8UC1), 0.5));
  CHECK_FALSE(geotrack::detail::can_grey_half(cv::Mat(480, 640, CV_8UC3), 0.25));
}

TEST_CASE("the reused buffers give the same features for any frame order and never write into a frame") {
  const cv::Mat colour = texture(640, 480, 3), odd = texture(641, 481, 4);
  cv::Mat grey;
  cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
  const cv::Mat grey_copy = grey.clone();
  RegistrarOptions o;
  o.allow_size_mismatch = true;
  const auto features_of = [&](PaperRegistrar& r, const cv::Mat& f) {
    RegistrationTrace trace;
    (void)r.register_frame(f, {}, &trace);
    return trace.current.keypoints;
  };
  PaperRegistrar fresh(o), reused(o);
  REQUIRE(fresh.set_reference(colour, {}).ok());
  REQUIRE(reused.set_reference(colour, {}).ok());
  // Grey (shared, not copied), then colour (fused), then an odd size (plain path) in one registrar.
  const auto g = features_of(reused, grey);
  const auto c = features_of(reused, colour);
  const auto d = features_of(reused, odd);
  CHECK(cv::countNonZero(grey != grey_copy) == 0);
  PaperRegistrar r2(o), r3(o);
  REQUIRE(r2.set_reference(colour, {}).ok());
  REQUIRE(r3.set_reference(colour, {}).ok());
  const auto same = [](const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].pt != b[i].pt || a[i].size != b[i].size || a[i].angle != b[i].angle) return false;
    return true;
  };
  CHECK(same(c, features_of(fresh, colour)));
  CHECK(same(g, features_of(r2, grey)));
  CHECK(same(d, features_of(r3, odd)));
  CHECK(same(g, c));  // the fused colour path and the grey path see the same pixels
}
