// SPDX-License-Identifier: MIT
/// @file The application layer's typed configuration: enums parsed at the edges with the file,
/// line and key in the error, printed with the file names, the named overrides applied in the
/// table's order, and the run-time tracker choice.
#include <doctest/doctest.h>

#include <yaml-cpp/yaml.h>

#include "geotrack/app/config.hpp"
#include "geotrack/app/overrides.hpp"
#include "geotrack/app/tracker.hpp"
#include "geotrack/core/text.hpp"
#include "error_of.hpp"
#include "test_support.hpp"

using namespace geotrack;
using geotrack::test::error_of;
using namespace geotrack::app;

namespace {
PipelineConfig from_yaml(const std::string& text) {
  PipelineConfig c;
  apply_yaml(c, YAML::Load(text), "test.yaml");
  return c;
}
}  // namespace

TEST_CASE("app: the defaults are the paper's choices as enums") {
  const PipelineConfig c;
  CHECK(c.tracker.active == TrackerKind::botsort);
  CHECK(c.tracker.gmc_method == GmcMethod::sparse_opt_flow);
  CHECK(c.tracker.deepocsort_gmc == GmcMethod::registrar);
  CHECK(c.extraction.decode == pipeline::FrameDecode::bgr);
  CHECK(c.detection.slice_merge == detection::SliceMerge::nmm);
  CHECK(c.georef.filter_type == SpeedSmoother::gaussian);
  CHECK_FALSE(c.georef.geo_source.has_value());
}

TEST_CASE("app: enumerated keys read from YAML and printed back with the reference's names") {
  const auto c = from_yaml(
      "tracker:\n  active: tracktrack\n  tracktrack:\n    gmc_method: registrar\nextraction:\n  decode: grey\n"
      "georef:\n  filtering:\n    filter_type: savgol\n  processing:\n    geo_source: center-text-file\n");
  CHECK(c.tracker.active == TrackerKind::tracktrack);
  CHECK(c.tracker.tracktrack_gmc == GmcMethod::registrar);
  CHECK(c.tracker.active_gmc() == GmcMethod::registrar);
  CHECK(c.extraction.decode == pipeline::FrameDecode::grey);
  CHECK(c.georef.filter_type == SpeedSmoother::savgol);
  REQUIRE(c.georef.geo_source.has_value());
  CHECK(*c.georef.geo_source == GeoSource::center_text_file);
  const std::string y = to_yaml(c);
  CHECK(y.find("active: tracktrack") != std::string::npos);
  CHECK(y.find("decode: grey") != std::string::npos);
  CHECK(y.find("geo_source: center-text-file") != std::string::npos);
  // What is printed reads back to the same configuration.
  CHECK(to_yaml(from_yaml(y)) == y);
}

TEST_CASE("app: a bad enumerated value names the file and line and key and value") {
  const std::string e = error_of([] { (void)from_yaml("tracker:\n  active: sort\n"); });
  CHECK(e.find("test.yaml") != std::string::npos);
  CHECK(e.find("2") != std::string::npos);
  CHECK(e.find("tracker.active") != std::string::npos);
  CHECK(e.find("sort") != std::string::npos);
  const std::string g = error_of([] { (void)from_yaml("georef:\n  processing:\n    geo_source: ortho\n"); });
  CHECK(g.find("georef.processing.geo_source") != std::string::npos);
  CHECK(g.find("ortho") != std::string::npos);
  CHECK(error_of([] { (void)from_yaml("extraction:\n  decode: rgb\n"); }).find("expected bgr or grey") !=
        std::string::npos);
}

TEST_CASE("app: overrides apply in the table's order whatever order they are given in") {
  PipelineConfig c;
  // --matcher bf given before --fast still wins over --fast's simd matcher.
  apply_overrides(c, {{"matcher", std::string("bf")}, {"fast", true}, {"tracker", std::string("deepocsort")}});
  CHECK(c.stabilo.matcher == registration::MatcherKind::bf);
  CHECK(c.stabilo.estimator == registration::EstimatorKind::geotrack);
  CHECK(c.extraction.decode == pipeline::FrameDecode::grey);
  CHECK(c.tracker.active == TrackerKind::deepocsort);
  apply_overrides(c, {{"gmc", std::string("none")}, {"track_buffer", std::int64_t{45}}});
  CHECK(c.tracker.deepocsort_gmc == GmcMethod::none);   // the active tracker's
  CHECK(c.tracker.gmc_method == GmcMethod::registrar);  // BoT-SORT's, from fast
  CHECK(c.tracker.deepocsort.max_age == 45);
  CHECK(c.tracker.botsort.track_buffer == 45);
  PipelineConfig d;
  apply_overrides(d, {{"fast", false}});  // a flag given as false is not applied
  CHECK(d.extraction.decode == pipeline::FrameDecode::bgr);
}

TEST_CASE("app: overrides refuse unknown names and wrong kinds and values outside their choices") {
  PipelineConfig c;
  CHECK(error_of([&] {
          apply_overrides(c, {{"max_feature", std::int64_t{10}}});
        }).find("max_feature") != std::string::npos);
  CHECK(error_of([&] { apply_overrides(c, {{"max_features", 1.5}}); }).find("a whole number") != std::string::npos);
  CHECK(error_of([&] { apply_overrides(c, {{"tracker", std::string("sort")}}); }).find("botsort") != std::string::npos);
  CHECK(error_of([&] {
          apply_overrides(c, {{"checkpoint_every", std::int64_t{-1}}});
        }).find(">= 0") != std::string::npos);
  // Nothing was applied by a refused call.
  CHECK(c.stabilo.max_features == PipelineConfig{}.stabilo.max_features);
}

TEST_CASE("app: make_tracker builds the configured tracker") {
  TrackerConfig t;
  for (int i = 0; i < static_cast<int>(std::size(kTrackerNames)); ++i) {
    t.active = static_cast<TrackerKind>(i);
    const AnyTracker a = make_tracker(t);
    CHECK(a.kind() == t.active);
    CHECK(a.name() == kTrackerNames[i]);
    CHECK(parse_tracker_kind(a.name()) == t.active);
  }
  t.active = TrackerKind::deepocsort;
  t.deepocsort_reid = true;
  CHECK(error_of([&] { (void)make_tracker(t); }).find("with_reid") != std::string::npos);
}

TEST_CASE("app: every configured tracker coasts through frames without detections") {
  TrackerConfig t;
  for (int i = 0; i < static_cast<int>(std::size(kTrackerNames)); ++i) {
    t.active = static_cast<TrackerKind>(i);
    CAPTURE(kTrackerNames[i]);
    AnyTracker a = make_tracker(t);
    for (int frame = 0; frame < 6; ++frame) {
      const std::vector<Detection> d = {{Box{100.0 + 2 * frame, 100, 40, 20}, 0, 0.9}};
      (void)a.update(d, nullptr);
    }
    const auto rows = a.coast(nullptr);
    REQUIRE(rows.size() == 1);
    CHECK(rows[0].det_index == tracking::kNoDetection);
    CHECK(rows[0].box.cx > 110);  // predicted one frame on
  }
}

TEST_CASE("app: the configuration written back as YAML loads to the same configuration") {
  test::TempDir dir;
  for (const char* name : {"default", "confident", "lenient", "stable"}) {
    INFO(name);
    PipelineConfig c = load_pipeline_config(name);
    c.tracker.active = TrackerKind::tracktrack, c.extraction.decode = pipeline::FrameDecode::grey;
    c.processing.cut_frame_right = 120, c.output.folder = "run folder";
    c.georef.geo_source = GeoSource::center_text_file;
    const auto file = dir / (std::string(name) + "_config.yaml");
    io::write_file_atomic(file, to_yaml(c));
    const PipelineConfig back = load_pipeline_config(file);
    CHECK(back.source == file);
    CHECK(to_yaml(back) == to_yaml(c));
    CHECK(back.tracker.active == TrackerKind::tracktrack);
    CHECK(back.extraction.decode == pipeline::FrameDecode::grey);
    CHECK(back.processing.cut_frame_right == 120);
    CHECK(back.output.folder == "run folder");
    CHECK(back.georef.geo_source == c.georef.geo_source);
    CHECK(back.extraction.min_track_length == c.extraction.min_track_length);
    CHECK(back.tracker.active_buffer() == c.tracker.active_buffer());
  }
}
