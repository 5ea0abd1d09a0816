// SPDX-License-Identifier: MIT
/// @file `geotrack sample-frames`: frames for annotation from one or more videos, global random or
/// balanced per video, the clips' start and end skipped, filtered on flight-log fields; written as
/// `<video stem>_<frame 0-based, 6 digits>.jpg` with a manifest CSV. Frame-exact (decoded in
/// order and counted, never seeked by time); deterministic for a seed.
#include <opencv2/videoio.hpp>

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <set>

#include "command.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/frame_sampling.hpp"
#include "training_data.hpp"

namespace cmd_sample_frames {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

struct Args {
  std::vector<std::string> videos, filters;
  std::string out_dir, mode = "random", log, manifest = "manifest.csv";
  std::size_t count = 100;
  std::uint64_t seed = 0;
  double skip_start = 0, skip_end = 0;
  int quality = 95;
};

/// The flight log of a video: --log, else `<stem>_flightlog.csv`, `<stem>.csv`, `<stem>.SRT` or
/// `<stem>.srt` beside it ('' path and empty log when none).
std::pair<fs::path, io::FlightLog> find_log(const fs::path& video, const std::string& given) {
  fs::path p = given;
  if (p.empty()) {
    const auto stem = video.stem().string();
    for (const auto& s : {stem + "_flightlog.csv", stem + ".csv", stem + ".SRT", stem + ".srt"})
      if (fs::is_regular_file(video.parent_path() / s)) {
        p = video.parent_path() / s;
        break;
      }
  }
  if (p.empty()) return {};
  const auto ext = p.extension().string();
  return {p, ext == ".srt" || ext == ".SRT" ? io::read_dji_srt(p) : io::read_flight_log(p)};
}

void run(const Args& a) {
  if (!a.log.empty() && a.videos.size() != 1)
    throw make_error({a.log, 0, "--log"}, "one flight log for " + std::to_string(a.videos.size()) +
                                              " videos: give one video, or put <stem>_flightlog.csv beside each");
  io::EligibilityOptions eo;
  eo.skip_start_s = a.skip_start, eo.skip_end_s = a.skip_end;
  for (const auto& f : a.filters) eo.filters.push_back(io::parse_log_filter(f));
  std::set<std::string> stems;
  struct Video {
    fs::path path, log_path;
    io::FlightLog log;
    double fps = 0;
    FrameIndex frames = 0;
  };
  std::vector<Video> vids;
  std::vector<std::vector<FrameIndex>> eligible;
  const bool quiet = cli::global_options().quiet;
  const bool bar = !quiet && ::isatty(STDERR_FILENO) != 0;  // per-frame progress only on a terminal
  for (const auto& s : a.videos) {
    Video v;
    v.path = s;
    if (!stems.insert(v.path.stem().string()).second)
      throw make_error({s}, "two videos share the stem " + v.path.stem().string() + " (the image names would collide)");
    cv::VideoCapture cap;
    if (!cap.open(s, cv::CAP_FFMPEG) && !cap.open(s, cv::CAP_ANY))
      throw make_error({s}, "cannot open video (OpenCV/FFmpeg)");
    v.fps = cap.get(cv::CAP_PROP_FPS);
    if (!(v.fps > 0))
      throw make_error({s}, "the container gives no frame rate (needed for --skip-start/--skip-end and times)");
    v.frames = static_cast<FrameIndex>(cap.get(cv::CAP_PROP_FRAME_COUNT));
    if (v.frames <= 0) {  // unknown: count by decoding
      v.frames = 0;
      while (cap.grab()) ++v.frames;
    }
    std::tie(v.log_path, v.log) = find_log(v.path, a.log);
    eligible.push_back(io::eligible_frames(v.frames, v.fps, v.log, eo, s));
    if (!quiet)
      std::printf("%s: %lld frames at %.3f fps, %zu eligible%s%s\n", s.c_str(), static_cast<long long>(v.frames), v.fps,
                  eligible.back().size(), v.log_path.empty() ? "" : ", log ", v.log_path.string().c_str());
    vids.push_back(std::move(v));
  }
  const auto picks = io::sample_frames(
      eligible, a.count, a.mode == "balanced" ? io::SamplingMode::balanced : io::SamplingMode::random, a.seed);
  if (picks.size() < a.count && !quiet)
    std::fprintf(stderr, "geotrack sample-frames: warning: only %zu eligible frames for --count %zu\n", picks.size(),
                 a.count);
  const fs::path out(a.out_dir);
  fs::create_directories(out);
  std::string header = "image,video,frame,time_s";
  const bool any_log = std::any_of(vids.begin(), vids.end(), [](const Video& v) { return !v.log.empty(); });
  if (any_log) header += ",timestamp";
  for (const auto& f : eo.filters) header += "," + f.field;
  std::vector<std::string> rows;
  std::size_t written = 0;
  for (std::size_t vi = 0; vi < vids.size(); ++vi) {
    const auto& v = vids[vi];
    std::vector<FrameIndex> want;
    for (const auto& p : picks)
      if (p.video == vi) want.push_back(p.frame);
    if (want.empty()) continue;
    std::map<FrameIndex, const io::FlightLogRecord*> rec;
    for (const auto& r : v.log) rec[r.frame] = &r;
    cv::VideoCapture cap;
    if (!cap.open(v.path.string(), cv::CAP_FFMPEG) && !cap.open(v.path.string(), cv::CAP_ANY))
      throw make_error({v.path.string()}, "cannot open video (OpenCV/FFmpeg)");
    FrameIndex k = 0;
    cv::Mat img;
    std::size_t next = 0;
    for (; next < want.size(); ++k) {  // decode in order: frame k is the k-th frame decoded
      if (!cap.grab()) break;
      if (k != want[next]) continue;
      if (!cap.retrieve(img) || img.empty())
        throw make_error({v.path.string(), 0, "frame"}, "cannot decode frame", value_text(k));
      char name[32];
      std::snprintf(name, sizeof name, "_%06lld.jpg", static_cast<long long>(k));
      const std::string file = v.path.stem().string() + name;
      cli::write_image(out / file, img, a.quality);
      char t[32];
      std::snprintf(t, sizeof t, "%.6f", static_cast<double>(k) / v.fps);
      std::string row = file + "," + v.path.string() + "," + std::to_string(k) + "," + t;
      const auto r = rec.find(k);
      if (any_log) row += "," + (r == rec.end() ? std::string() : r->second->timestamp);
      for (const auto& f : eo.filters) {
        const auto val = r == rec.end() ? std::nullopt : io::log_field(*r->second, f.field);
        row += "," + (val ? io::detail::format_log_number(val, false) : std::string());
      }
      rows.push_back(std::move(row));
      ++next, ++written;
      if (bar) std::fprintf(stderr, "\r%s: %zu/%zu frames", v.path.filename().string().c_str(), next, want.size());
    }
    if (bar) std::fprintf(stderr, "\n");
    if (next < want.size())
      throw make_error({v.path.string(), 0, "frame"},
                       "the video ended after " + std::to_string(k) + " frames, before sampled frame",
                       value_text(want[next]));
  }
  io::AtomicWriter w(out / a.manifest);
  w.stream() << header << '\n';
  for (const auto& r : rows) w.stream() << r << '\n';
  w.commit();
  if (!quiet)
    std::printf("%zu frames -> %s (manifest %s)\n", written, out.string().c_str(), (out / a.manifest).string().c_str());
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* cmd =
      app.add_subcommand("sample-frames",
                         "Frames for annotation from videos: global random or balanced per video, start/end "
                         "skipped, flight-log filters; <stem>_<frame 0-based, 6 digits>.jpg and a manifest CSV");
  cmd->add_option("VIDEO", a->videos, "Videos to sample from")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out-dir", a->out_dir, "Output folder of the images and the manifest")->required();
  cmd->add_option("-n,--count", a->count, "Frames to sample in all; default 100")->check(CLI::PositiveNumber);
  cmd->add_option("--mode", a->mode,
                  "random: uniform over all eligible frames of all videos; balanced: equal shares per video; "
                  "default random")
      ->check(CLI::IsMember({"random", "balanced"}));
  cmd->add_option("--seed", a->seed, "Random seed (the same seed and inputs give the same frames); default 0");
  cmd->add_option("--skip-start", a->skip_start, "Seconds skipped at each clip's start; default 0")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--skip-end", a->skip_end, "Seconds skipped at each clip's end; default 0")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--log", a->log,
                  "Flight log (CSV or DJI .SRT) of the one video; default: <stem>_flightlog.csv, <stem>.csv or "
                  "<stem>.SRT beside each video, else none")
      ->check(CLI::ExistingFile);
  cmd->add_option("--filter", a->filters,
                  "Keep frames whose flight-log field is in a range, field=lo:hi (an empty bound is open; "
                  "repeatable, all must hold), e.g. rel_alt=80:150; default: none");
  cmd->add_option("--quality", a->quality, "JPEG quality; default 95")->check(CLI::Range(1, 100));
  cmd->add_option("--manifest", a->manifest,
                  "Manifest CSV name in the output folder (image, video, frame, time_s, timestamp, "
                  "the filtered fields); default manifest.csv");
  cmd->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("sample-frames", setup);

}  // namespace cmd_sample_frames
