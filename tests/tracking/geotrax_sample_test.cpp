// SPDX-License-Identifier: MIT
/// @file Tracking at scale: the geo-trax sample (150 4K frames, 127-136 vehicles per frame) with
/// detections rebuilt from its track file, tracked by BoT-SORT (no GMC, and RegistrarGmc from
/// its stabilisation homographies) and ByteTrack. Reports the agreement with the geo-trax IDs
/// (MOT metrics with geo-trax as ground truth) and the tracking rate.
#include <chrono>
#include <set>

#include "geotrack/io/transforms.hpp"
#include "geotrack/metrics/mot.hpp"
#include "geotrack/tracking.hpp"
#include "test_support.hpp"

using namespace geotrack;

namespace {
const char* kTracks = "geotrax-U/results-full/U_video_cut.txt";

/// Rows of the geo-trax track file: frame (0-based), id, raw box, class, confidence.
io::MotTable read_geotrax(const std::filesystem::path& p) {
  io::LineReader in(p);
  io::MotTable t;
  std::string_view line;
  while (in.next(line)) {
    if (io::trim(line).empty()) continue;
    const auto f = io::split_fields(line);
    REQUIRE(f.size() >= 12);
    const Box b{io::parse_double(f[2], in.where("cx")), io::parse_double(f[3], in.where("cy")),
                io::parse_double(f[4], in.where("w")), io::parse_double(f[5], in.where("h"))};
    t.push_back(io::parse_int(f[0], in.where("frame")), io::parse_int(f[1], in.where("id")), b.tlwh(),
                io::parse_double(f[11], in.where("conf")),
                static_cast<ClassId>(io::parse_int(f[10], in.where("class"))));
  }
  return t;
}

template <class T, class InputFn>
io::MotTable track_all(T& tracker, const std::map<FrameIndex, Detections>& frames, InputFn&& input,
                       double& ms_per_frame) {
  io::MotTable out;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t n = 0;
  for (const auto& [k, d] : frames) {
    for (const auto& o : tracker.update(d, input(k))) out.push_back(k, o.id, o.box.tlwh(), o.score, o.class_id);
    ++n;
  }
  ms_per_frame =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(n);
  return out;
}

void report(const char* name, const io::MotTable& gt, const io::MotTable& got, double ms) {
  const auto e = metrics::evaluate_mot(gt, got);
  std::set<TrackId> ids(got.id.begin(), got.id.end());
  MESSAGE(std::string(name) << ": rows " << got.size() << "/" << gt.size() << ", IDs " << ids.size()
                            << " (geo-trax 147), vs geo-trax IDs: IDF1 " << e.identity.idf1 << " MOTA " << e.clear.mota
                            << " IDSW " << e.clear.id_switches << " HOTA " << e.hota.hota << "; " << ms << " ms/frame ("
                            << 1000.0 / ms << " frames/s, this build)");
  CHECK(e.clear.recall > 0.95);
  CHECK(e.identity.idf1 > 0.9);
  CHECK(e.clear.id_switches < 20);
}
}  // namespace

TEST_CASE("geo-trax sample: BoT-SORT and ByteTrack on 150 frames of 130 vehicles") {
  GEOTRACK_REQUIRE_DATA(kTracks);
  const io::MotTable gt = read_geotrax(test::data_path(kTracks));
  const auto frames = io::detections_by_frame(gt);
  REQUIRE(frames.size() == 150);
  double ms = 0;
  {
    tracking::BotSort<> t;
    const auto got = track_all(
        t, frames, [](FrameIndex) { return nullptr; }, ms);
    report("BoT-SORT (no GMC)", gt, got, ms);
  }
  {
    const auto hs = io::read_vid_transf(test::data_path("geotrax-U/results-full/U_video_cut_vid_transf.txt"));
    tracking::BotSort<tracking::RegistrarGmc> t;
    std::map<FrameIndex, Homography> h;
    for (const auto& [k, d] : frames) {
      const auto it = hs.find(k);
      h[k] = it == hs.end() ? Homography::Identity() : it->second;
    }
    const auto got = track_all(
        t, frames, [&](FrameIndex k) { return &h.at(k); }, ms);
    report("BoT-SORT (RegistrarGmc)", gt, got, ms);
  }
  {
    tracking::ByteTrack t;
    const auto got = track_all(
        t, frames, [](FrameIndex) { return nullptr; }, ms);
    report("ByteTrack", gt, got, ms);
  }
}
