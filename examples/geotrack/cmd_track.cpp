// SPDX-License-Identifier: MIT
/// @file `geotrack track`: BoT-SORT or ByteTrack over a MOTChallenge detection file, with the
/// camera-motion compensation chosen on the command line (none, sparse optical flow from images
/// or a video, warps from a file, or the stabilisation homographies).
#include <yaml-cpp/yaml.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "command.hpp"
#include "config_files.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/tracking.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "progress.hpp"

namespace {
using namespace geotrack;

struct Args {
  std::string tracker = "botsort", dets, out, gmc = "none", warps, images, video, config, homographies, warps_out;
  tracking::TrackerOptions opt;
};

/// Frames for the sparse-optical-flow GMC: an image pattern (printf, 1-based frame) or a video.
class FrameSource {
 public:
  FrameSource(std::string pattern, const std::string& video) : pattern_(std::move(pattern)) {
    if (!video.empty()) {
      cap_.open(video);
      if (!cap_.isOpened()) throw make_error({video}, "cannot open video");
    }
  }
  const cv::Mat& get(FrameIndex k) {
    if (!pattern_.empty()) {
      char name[4096];
      std::snprintf(name, sizeof name, pattern_.c_str(), static_cast<int>(k + 1));
      frame_ = cv::imread(name, cv::IMREAD_COLOR);
      if (frame_.empty()) throw make_error({name}, "cannot read image of frame " + std::to_string(k + 1));
      return frame_;
    }
    while (pos_ <= k) {
      if (!cap_.read(frame_)) throw make_error({"", 0, "video"}, "video ended before frame " + std::to_string(k + 1));
      ++pos_;
    }
    return frame_;
  }

 private:
  std::string pattern_;
  cv::VideoCapture cap_;
  cv::Mat frame_;
  FrameIndex pos_ = 0;
};

template <class T>
void run(Args& a) {
  const io::MotTable table = io::read_mot(a.dets);
  const auto frames = io::detections_by_frame(table);
  const FrameIndex last = frames.empty() ? -1 : frames.rbegin()->first;
  std::function<tracking::Affine2(FrameIndex)> warp_of = [](FrameIndex) { return tracking::identity_warp(); };
  std::optional<FrameSource> source;
  tracking::SparseOptFlowGmc sparse;
  tracking::ExternalWarps external;
  tracking::RegistrarGmc registrar;
  io::FrameHomographies hs;
  if (a.gmc == "sparse") {
    if (a.images.empty() == a.video.empty()) throw make_error({"", 0, "--gmc sparse"}, "needs exactly one of --images or --video");
    source.emplace(a.images, a.video);
    warp_of = [&](FrameIndex k) { return sparse.estimate(source->get(k)); };
  } else if (a.gmc == "warps") {
    if (a.warps.empty()) throw make_error({"", 0, "--gmc warps"}, "needs --warps FILE");
    external = tracking::ExternalWarps(io::read_warps(a.warps));
    warp_of = [&](FrameIndex k) { return external.estimate(k); };
  } else if (a.gmc == "registrar") {
    if (a.homographies.empty()) throw make_error({"", 0, "--gmc registrar"}, "needs --homographies FILE (_vid_transf.txt)");
    hs = io::read_vid_transf(a.homographies);
    warp_of = [&](FrameIndex k) {
      const auto it = hs.find(k);
      Homography h = Homography::Constant(std::numeric_limits<double>::quiet_NaN());
      if (it != hs.end()) h = it->second;
      else if (k == 0) h = Homography::Identity();
      return registrar.estimate(h);
    };
  } else if (a.gmc != "none") {
    throw make_error({"", 0, "--gmc"}, "must be none, sparse, warps or registrar", a.gmc);
  }
  T tracker(a.opt);
  std::vector<io::MotTrackRow> rows;
  std::map<FrameIndex, tracking::Affine2> used;
  std::set<TrackId> ids;
  const Detections none;
  cli::Progress progress("track", last + 1, "frames");
  const auto t0 = std::chrono::steady_clock::now();
  double tracker_ms = 0;
  for (FrameIndex k = 0; k <= last; ++k) {
    const auto it = frames.find(k);
    const Detections& d = it == frames.end() ? none : it->second;
    if (d.empty() && !a.opt.update_on_empty_frame) {
      (void)tracker.update(d, nullptr);  // skipped, as Ultralytics 8.0.x: no GMC either
    } else {
      const tracking::Affine2 w = warp_of(k);
      used[k] = w;
      const auto s = std::chrono::steady_clock::now();
      for (const auto& o : tracker.update(d, w)) rows.push_back({k, o.id, o.box, o.score, o.class_id}), ids.insert(o.id);
      tracker_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count();
    }
    progress.advance();
  }
  progress.finish();
  io::write_mot_tracks(a.out, rows);
  if (!a.warps_out.empty()) io::write_warps(a.warps_out, used);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cli::global_options().quiet)
    std::fprintf(stderr, "track: %lld frames, %zu rows, %zu IDs -> %s (tracker %.3f ms/frame, total %.2f s)\n",
                 static_cast<long long>(last + 1), rows.size(), ids.size(), a.out.c_str(),
                 last >= 0 ? tracker_ms / static_cast<double>(last + 1) : 0.0, total);
}

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("track", "Track detections with BoT-SORT or ByteTrack (paper §3.3; Ultralytics 8.0.x behaviour)");
  auto a = std::make_shared<Args>();
  cmd->add_option("--tracker", a->tracker, "botsort or bytetrack (default botsort)")->check(CLI::IsMember({"botsort", "bytetrack"}));
  cmd->add_option("--dets", a->dets, "Detections, MOT rows frame,id,x,y,w,h,score[,class] (1-based frames, px, x,y top-left)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Output tracks: frame,id,x,y,w,h,score,class (Kalman boxes, px)")->required();
  cmd->add_option("--gmc", a->gmc, "Camera-motion compensation: none, sparse, warps or registrar (default none)");
  cmd->add_option("--warps", a->warps, "With --gmc warps: file of 'frame a00 a01 a02 a10 a11 a12' rows (1-based frames); default none");
  cmd->add_option("--homographies", a->homographies, "With --gmc registrar: _vid_transf.txt (ref_from_cur per 0-based frame); default none");
  cmd->add_option("--images", a->images, "With --gmc sparse: printf pattern of the frames, 1-based (e.g. img1/%06d.jpg); default none");
  cmd->add_option("--video", a->video, "With --gmc sparse: the video file (frame 1 = first frame); default none");
  cmd->add_option("--warps-out", a->warps_out, "Write the warps used per processed frame (same format as --warps); default: not written");
  cmd->add_option("--config", a->config, "Ultralytics-style tracker YAML (botsort.yaml keys); command-line options win; default: built-in BoT-SORT/ByteTrack values");
  cmd->add_option("--track-high-thresh", a->opt.track_high_thresh, "First-association score threshold (default 0.5)");
  cmd->add_option("--track-low-thresh", a->opt.track_low_thresh, "Second-association score threshold (default 0.1)");
  cmd->add_option("--new-track-thresh", a->opt.new_track_thresh, "Score to start a track (default 0.6)");
  cmd->add_option("--match-thresh", a->opt.match_thresh, "First-association cost limit, 1 - IoU*score (default 0.8)");
  cmd->add_option("--track-buffer", a->opt.track_buffer, "Frames a lost track is kept at 30 fps (default 30)");
  cmd->add_option("--frame-rate", a->opt.frame_rate, "Video rate in fps; scales the buffer (default 30)");
  cmd->add_flag("--update-on-empty-frame", a->opt.update_on_empty_frame,
                "Run the update on frames without detections (Ultralytics >= mid-2025; default off = 8.0.x)");
  cmd->callback([a, cmd] {
    std::set<std::string> given;
    for (const auto* o : cmd->get_options())
      if (o->count() > 0) {
        std::string n = o->get_name(false, true);
        while (!n.empty() && n.front() == '-') n.erase(n.begin());
        for (char& c : n)
          if (c == '-') c = '_';
        given.insert(n);
      }
    if (!a->config.empty()) cli::apply_tracker_config_file(a->config, *a, given);
    tracking::validate(a->opt);
    if (a->tracker == "botsort") run<tracking::BotSort<>>(*a);
    else if (a->tracker == "bytetrack") run<tracking::ByteTrack>(*a);
    else throw make_error({"", 0, "tracker"}, "must be botsort or bytetrack", a->tracker);
  });
}

GEOTRACK_REGISTER_COMMAND("track", setup);

}  // namespace
