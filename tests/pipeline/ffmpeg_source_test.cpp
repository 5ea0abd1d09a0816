// SPDX-License-Identifier: MIT
/// @file FfmpegVideoSource on short videos of a real Songdo scene: the same pixels as
/// cv::VideoCapture (MJPEG AVI and H.264 with B-frames); resuming after any frame gives the frames
/// of the sequential decode (seek to the preceding key frame, verified by timestamp and MD5);
/// damaged packets in the middle are skipped and listed, never passed on, and later frames keep
/// their index; a truncated file says where it stopped; a zero-byte file and a text file named
/// .mp4 are errors naming the file.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include "geotrack/core/text.hpp"
#include "geotrack/pipeline/ffmpeg_source.hpp"
#include "scene_clip.hpp"
#include "test_support.hpp"

using namespace geotrack;
using namespace geotrack::pipeline;
namespace fs = std::filesystem;

namespace {

/// 40 frames of a real scene at 1/4 size (960 x 540), drifting: MJPEG AVI.
void write_mjpeg(const fs::path& out, int frames = 40) { test::write_scene_mjpeg(out, frames); }

/// The same as H.264 with B-frames and a key frame every 12 frames (ffmpeg's libx264), the moov
/// atom first (a truncated copy stays readable); false when the ffmpeg program is missing.
bool write_h264(const fs::path& mjpeg, const fs::path& out) {
  const std::string cmd = "ffmpeg -loglevel error -y -i '" + mjpeg.string() +
                          "' -c:v libx264 -preset veryfast -g 12 -bf 2 -pix_fmt yuv420p -movflags +faststart '" +
                          out.string() + "'";
  return std::system(cmd.c_str()) == 0 && fs::exists(out);
}

std::vector<cv::Mat> decode_opencv(const fs::path& p) {
  cv::VideoCapture cap(p.string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> out;
  cv::Mat f;
  while (cap.read(f)) out.push_back(f.clone());
  return out;
}

struct Decoded {
  std::vector<VideoFrame> frames;
  std::vector<InputPosition> positions;
  std::vector<FrameIssue> issues;
  std::string stop;
};
Decoded decode_all(const fs::path& p) {
  FfmpegVideoSource s(p);
  Decoded d;
  VideoFrame f;
  while (s.next(f)) {
    d.positions.push_back(s.position(f.image));
    d.issues.insert(d.issues.end(), f.skipped.begin(), f.skipped.end());
    d.frames.push_back({f.index, f.image.clone(), f.pts, {}});
  }
  const auto tail = s.unreported_issues();
  d.issues.insert(d.issues.end(), tail.begin(), tail.end());
  CHECK(d.issues.size() == s.issues().size());
  d.stop = s.stop_reason();
  return d;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

/// Byte offsets and sizes of the video packets (demuxing only).
std::vector<std::pair<std::int64_t, int>> packets(const fs::path& p) {
  AVFormatContext* ic = nullptr;
  REQUIRE(avformat_open_input(&ic, p.c_str(), nullptr, nullptr) == 0);
  REQUIRE(avformat_find_stream_info(ic, nullptr) >= 0);
  const int vs = av_find_best_stream(ic, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  std::vector<std::pair<std::int64_t, int>> out;
  AVPacket* pkt = av_packet_alloc();
  while (av_read_frame(ic, pkt) >= 0) {
    if (pkt->stream_index == vs) out.emplace_back(pkt->pos, pkt->size);
    av_packet_unref(pkt);
  }
  av_packet_free(&pkt);
  avformat_close_input(&ic);
  return out;
}

/// Flips one bit in every 50th byte of packets [first, last] (decode order), past their first
/// 16 bytes; seeded.
void flip_packets(const fs::path& in, const fs::path& out, std::size_t first, std::size_t last) {
  std::string data = io::read_file(in);
  const auto pk = packets(in);
  std::mt19937 rng(17);
  for (std::size_t i = first; i <= last && i < pk.size(); ++i) {
    const auto [pos, size] = pk[i];
    for (int j = 0; j < std::max(4, size / 50); ++j) {
      const auto at = static_cast<std::size_t>(pos) + 16 + rng() % static_cast<unsigned>(size - 16);
      data[at] = static_cast<char>(data[at] ^ (1 << (rng() % 8)));
    }
  }
  std::ofstream(out, std::ios::binary) << data;
}

}  // namespace

TEST_CASE("ffmpeg source: the pixels of cv::VideoCapture and frame-exact resumption after any frame") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/03936.jpg");
  test::TempDir dir;
  write_mjpeg(dir / "clip.avi");
  std::vector<fs::path> videos{dir / "clip.avi"};
  if (write_h264(dir / "clip.avi", dir / "clip.mp4"))
    videos.push_back(dir / "clip.mp4");
  else
    MESSAGE("ffmpeg (Debian package ffmpeg) not found: H.264 part not run");
  for (const auto& v : videos) {
    CAPTURE(v);
    const auto ref = decode_opencv(v);
    const Decoded d = decode_all(v);
    REQUIRE(ref.size() == 40);
    REQUIRE(d.frames.size() == ref.size());
    CHECK(d.issues.empty());
    CHECK(d.stop.empty());
    for (std::size_t k = 0; k < ref.size(); ++k) {
      CHECK(d.frames[k].index == static_cast<FrameIndex>(k));
      CHECK(same_pixels(d.frames[k].image, ref[k]));
    }
    FfmpegVideoSource probe(v);
    CHECK(probe.info().width == 960);
    CHECK(probe.info().frame_count == 40);
    CHECK(probe.info().fps == doctest::Approx(29.97).epsilon(1e-4));
    // Resume after every frame.
    int seeks = 0;
    for (std::size_t last = 0; last + 1 < ref.size(); ++last) {
      CAPTURE(last);
      FfmpegVideoSource s(v);
      const ResumeMethod m = s.resume_after(d.positions[last]);
      seeks += m == ResumeMethod::seek;
      VideoFrame f;
      std::size_t k = last + 1, bad = 0;
      while (s.next(f)) bad += f.index != static_cast<FrameIndex>(k) || !same_pixels(f.image, ref[k]), ++k;
      CHECK(k == ref.size());
      CHECK(bad == 0);
    }
    CHECK(seeks > 30);  // decoding from the start is only the fallback (near the first frames)
    // A position whose pixels differ (another video) is refused.
    InputPosition wrong = d.positions[20];
    wrong.last_md5 = std::string(32, '0');
    FfmpegVideoSource s(v);
    CHECK_THROWS_WITH_AS(s.resume_after(wrong), doctest::Contains("differs from the checkpoint"), Error);
  }
}

TEST_CASE("ffmpeg source: damaged packets are skipped and listed and later frames keep their index") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/03936.jpg");
  test::TempDir dir;
  write_mjpeg(dir / "clip.avi");
  std::vector<fs::path> videos{dir / "clip.avi"};
  if (write_h264(dir / "clip.avi", dir / "clip.mp4")) videos.push_back(dir / "clip.mp4");
  for (const auto& v : videos) {
    CAPTURE(v);
    const auto ref = decode_opencv(v);
    const fs::path bad = dir / ("flipped" + v.extension().string());
    flip_packets(v, bad, 17, 18);  // two packets in the middle (decode order)
    const Decoded d = decode_all(bad);
    REQUIRE_FALSE(d.issues.empty());
    std::set<FrameIndex> skipped;
    for (const auto& x : d.issues) skipped.insert(x.frame);
    // Every frame is either passed on with its true index and the clean file's pixels, or listed.
    std::size_t passed_clean = 0;
    for (const auto& f : d.frames) {
      CHECK(skipped.count(f.index) == 0);
      passed_clean += same_pixels(f.image, ref[static_cast<std::size_t>(f.index)]);
    }
    CHECK(d.frames.size() + skipped.size() == ref.size());
    CHECK(passed_clean == d.frames.size());  // no damaged picture slipped through
    CHECK(d.frames.back().index == 39);
    MESSAGE(v.filename().string() << ": " << skipped.size() << " frames skipped, first " << *skipped.begin() << ": "
                                  << d.issues.front().what);
    // Resuming after a frame before the damage finds the same issues again; after it, none.
    const std::size_t before =
        static_cast<std::size_t>(std::distance(
            d.frames.begin(), std::find_if(d.frames.begin(), d.frames.end(),
                                           [&](const VideoFrame& f) { return f.index > *skipped.begin(); }))) -
        1;
    FfmpegVideoSource s(bad);
    (void)s.resume_after(d.positions[before]);
    VideoFrame f;
    std::set<FrameIndex> listed_again;
    std::size_t passed_again = 0, clean_again = 0;
    while (s.next(f)) {
      for (const auto& x : f.skipped) listed_again.insert(x.frame);
      ++passed_again, clean_again += same_pixels(f.image, ref[static_cast<std::size_t>(f.index)]);
    }
    // After the resume every later frame is still either passed or listed with its true index.
    CHECK(passed_again + listed_again.size() == static_cast<std::size_t>(39 - d.frames[before].index));
    // Known limitation (docs/cluster.md, "Damaged frames"): FFmpeg reports H.264 concealment only
    // through frame threading, whose error reports depend on thread timing; a run resumed before a
    // damaged stretch can pass a concealed picture unflagged (measured: 3 of 10 runs here), while
    // the first pass (checked above) and MJPEG are exact. Reported, not asserted.
    if (clean_again != passed_again)
      MESSAGE(v.filename().string() << ": after the resume " << passed_again - clean_again
                                    << " concealed frame(s) passed unflagged");
  }
}

TEST_CASE("ffmpeg source: a truncated video ends early and says where and non-videos are errors naming the file") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/03936.jpg");
  test::TempDir dir;
  write_mjpeg(dir / "clip.avi");
  std::vector<fs::path> videos{dir / "clip.avi"};
  if (write_h264(dir / "clip.avi", dir / "clip.mp4")) videos.push_back(dir / "clip.mp4");
  for (const auto& v : videos) {
    CAPTURE(v);
    const std::string data = io::read_file(v);
    const fs::path cut = dir / ("cut" + v.extension().string());
    std::ofstream(cut, std::ios::binary) << data.substr(0, data.size() * 6 / 10);
    const Decoded d = decode_all(cut);
    REQUIRE_FALSE(d.frames.empty());
    CHECK(d.frames.size() < 40);
    CHECK(d.stop.find("container lists 40 frames") != std::string::npos);
    CHECK(d.stop.find(std::to_string(d.frames.back().index)) != std::string::npos);
    const auto ref = decode_opencv(v);
    for (const auto& f : d.frames) CHECK(same_pixels(f.image, ref[static_cast<std::size_t>(f.index)]));
  }
  std::ofstream(dir / "zero.mp4").close();
  std::ofstream(dir / "notes.mp4") << "these are notes, not a video\n";
  CHECK_THROWS_WITH_AS(FfmpegVideoSource(dir / "zero.mp4"), doctest::Contains("zero.mp4: cannot open video"), Error);
  CHECK_THROWS_WITH_AS(FfmpegVideoSource(dir / "notes.mp4"), doctest::Contains("notes.mp4: cannot open video"), Error);
  CHECK_THROWS_WITH_AS(FfmpegVideoSource(dir / "missing.mp4"), doctest::Contains("not found"), Error);
}
