// SPDX-License-Identifier: MIT
/// @file `geotrack track`: BoT-SORT or ByteTrack over a MOTChallenge detection file, with the
/// camera-motion compensation chosen on the command line (none, sparse optical flow from images
/// or a video, warps from a file, or the stabilisation homographies).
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
#include "geotrack/io/mot.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/tracking.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "progress.hpp"
#include "track_app.hpp"

namespace cmd_track {  // not anonymous: the program is a unity build (CMakeLists.txt)
using namespace geotrack;

struct Args {
  std::string dets, out, warps, images, video, homographies, warps_out;
  cli::TrackerArgs trk;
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
      if (frame_.empty()) throw make_error({name}, "cannot read image of frame " + value_text(k + 1));
      return frame_;
    }
    while (pos_ <= k) {
      if (!cap_.read(frame_)) throw make_error({"", 0, "video"}, "video ended before frame " + value_text(k + 1));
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
  std::function<tracking::Affine2(FrameIndex)> warp_of = [](FrameIndex) { return tracking::identity_warp(); };
  std::optional<FrameSource> source;
  tracking::SparseOptFlowGmc sparse;
  tracking::ExternalWarps external;
  tracking::RegistrarGmc registrar;
  io::FrameHomographies hs;
  if (a.trk.gmc == "sparse") {
    if (a.images.empty() == a.video.empty()) throw make_error({"", 0, "--gmc sparse"}, "needs exactly one of --images or --video");
    source.emplace(a.images, a.video);
    warp_of = [&](FrameIndex k) { return sparse.estimate(source->get(k)); };
  } else if (a.trk.gmc == "warps") {
    if (a.warps.empty()) throw make_error({"", 0, "--gmc warps"}, "needs --warps FILE");
    external = tracking::ExternalWarps(io::read_warps(a.warps));
    warp_of = [&](FrameIndex k) { return external.estimate(k); };
  } else if (a.trk.gmc == "registrar") {
    if (a.homographies.empty()) throw make_error({"", 0, "--gmc registrar"}, "needs --homographies FILE (_vid_transf.txt)");
    hs = io::read_vid_transf(a.homographies);
    warp_of = [&](FrameIndex k) {
      const auto it = hs.find(k);
      Homography h = Homography::Constant(std::numeric_limits<double>::quiet_NaN());
      if (it != hs.end()) h = it->second;
      else if (k == 0) h = Homography::Identity();
      return registrar.estimate(h);
    };
  } else if (a.trk.gmc != "none") {
    throw make_error({"", 0, "--gmc"}, "must be none, sparse, warps or registrar", a.trk.gmc);
  }
  T tracker(a.trk.opt);
  const auto t0 = std::chrono::steady_clock::now();
  const cli::TrackRun run = cli::track_sequence(tracker, frames, warp_of, a.trk.opt.update_on_empty_frame);
  const FrameIndex last = run.frames - 1;
  io::write_mot_tracks(a.out, run.rows);
  if (!a.warps_out.empty()) io::write_warps(a.warps_out, run.warps);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cli::global_options().quiet)
    std::fprintf(stderr, "track: %lld frames, %zu rows, %zu IDs -> %s (tracker %.3f ms/frame, total %.2f s)\n",
                 static_cast<long long>(last + 1), run.rows.size(), run.ids.size(), a.out.c_str(),
                 last >= 0 ? run.tracker_ms / static_cast<double>(last + 1) : 0.0, total);
}

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("track", "Track detections with BoT-SORT or ByteTrack (paper §3.3; Ultralytics 8.0.x behaviour)");
  auto a = std::make_shared<Args>();
  cmd->add_option("--dets", a->dets, "Detections, MOT rows frame,id,x,y,w,h,score[,class] (1-based frames, px, x,y top-left)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Output tracks: frame,id,x,y,w,h,score,class (Kalman boxes, px)")->required();
  cmd->add_option("--gmc", a->trk.gmc, "Camera-motion compensation: none, sparse, warps or registrar (default none)");
  cmd->add_option("--warps", a->warps, "With --gmc warps: file of 'frame a00 a01 a02 a10 a11 a12' rows (1-based frames); default none");
  cmd->add_option("--homographies", a->homographies, "With --gmc registrar: _vid_transf.txt (ref_from_cur per 0-based frame); default none");
  cmd->add_option("--images", a->images, "With --gmc sparse: printf pattern of the frames, 1-based (e.g. img1/%06d.jpg); default none");
  cmd->add_option("--video", a->video, "With --gmc sparse: the video file (frame 1 = first frame); default none");
  cmd->add_option("--warps-out", a->warps_out, "Write the warps used per processed frame (same format as --warps); default: not written");
  cli::add_tracker_options(cmd, a->trk);
  cmd->callback([a, cmd] {
    if (!a->trk.config.empty()) cli::apply_tracker_config_file(a->trk.config, a->trk, cli::given_options(cmd));
    tracking::validate(a->trk.opt);
    if (a->trk.tracker == "botsort") run<tracking::BotSort<>>(*a);
    else if (a->trk.tracker == "bytetrack") run<tracking::ByteTrack>(*a);
    else throw make_error({"", 0, "tracker"}, "must be botsort or bytetrack", a->trk.tracker);
  });
}

GEOTRACK_REGISTER_COMMAND("track", setup);

}  // namespace cmd_track
