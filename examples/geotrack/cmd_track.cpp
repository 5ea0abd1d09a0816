// SPDX-License-Identifier: MIT
/// @file `geotrack track`: any of the six trackers (BoT-SORT, ByteTrack, OC-SORT, Deep OC-SORT,
/// FastTracker, TrackTrack) over a MOTChallenge detection file, with the camera-motion
/// compensation chosen on the command line (none, sparse optical flow from images or a video,
/// warps from a file, or the stabilisation homographies) and, for the trackers with appearance,
/// embeddings per detection from a file.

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
#include "geotrack/tracking/embedding_file.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/app/config.hpp"
#include "geotrack/app/progress.hpp"
#include "track_app.hpp"
#include "geotrack/app/tracker.hpp"

namespace cmd_track {  // not anonymous: the program is a unity build (CMakeLists.txt)
using namespace geotrack;

struct Args {
  std::string dets, out, warps, images, video, homographies, warps_out, embeddings, score_map = "none";
  cli::TrackArgs t;  ///< --tracker, -c, the thresholds and --gmc (track_app.hpp over app/track.hpp)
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

/// Maps the detection file's scores to [0, 1] when its detector gives margins (HOG: sigmoid).
void map_scores(std::map<FrameIndex, Detections>& frames, const std::string& how) {
  if (how == "none") return;
  double lo = 1e300, hi = -1e300;
  for (const auto& [k, d] : frames)
    for (const auto& x : d) lo = std::min(lo, x.score), hi = std::max(hi, x.score);
  for (auto& [k, d] : frames)
    for (auto& x : d) {
      if (how == "sigmoid")
        x.score = 1.0 / (1.0 + std::exp(-x.score));
      else
        x.score = hi > lo ? (x.score - lo) / (hi - lo) : 1.0;  // minmax
    }
}

void run(Args& a) {
  const io::MotTable table = io::read_mot(a.dets);
  auto frames = io::detections_by_frame(table);
  map_scores(frames, a.score_map);
  std::function<tracking::Affine2(FrameIndex)> warp_of = [](FrameIndex) { return tracking::identity_warp(); };
  std::optional<FrameSource> source;
  tracking::SparseOptFlowGmc sparse;
  tracking::ExternalWarps external;
  tracking::RegistrarGmc registrar;
  io::FrameHomographies hs;
  const app::TrackGmc gmc = a.t.gmc;
  if (gmc == app::TrackGmc::sparse) {
    if (a.images.empty() == a.video.empty())
      throw make_error({"", 0, "--gmc sparse"}, "needs exactly one of --images or --video");
    source.emplace(a.images, a.video);
    warp_of = [&](FrameIndex k) { return sparse.estimate(source->get(k)); };
  } else if (gmc == app::TrackGmc::warps) {
    if (a.warps.empty()) throw make_error({"", 0, "--gmc warps"}, "needs --warps FILE");
    external = tracking::ExternalWarps(io::read_warps(a.warps));
    warp_of = [&](FrameIndex k) { return external.estimate(k); };
  } else if (gmc == app::TrackGmc::registrar) {
    if (a.homographies.empty())
      throw make_error({"", 0, "--gmc registrar"}, "needs --homographies FILE (_vid_transf.txt)");
    hs = io::read_vid_transf(a.homographies);
    warp_of = [&](FrameIndex k) {
      const auto it = hs.find(k);
      Homography h = Homography::Constant(std::numeric_limits<double>::quiet_NaN());
      if (it != hs.end())
        h = it->second;
      else if (k == 0)
        h = Homography::Identity();
      return registrar.estimate(h);
    };
  }
  const app::TrackerKind active = a.t.cfg.active;
  tracking::EmbeddingTable emb;
  if (!a.embeddings.empty()) {
    if (active != app::TrackerKind::deepocsort && active != app::TrackerKind::tracktrack)
      throw make_error({"", 0, "--embeddings"}, "only deepocsort and tracktrack use appearance",
                       std::string(to_string(active)));
    emb = tracking::EmbeddingTable(tracking::read_embeddings(a.embeddings));
  }
  const bool with_embeddings = !emb.frames().empty();
  cli::AnyTracker tracker(a.t.cfg, std::move(emb), /*external_warps=*/true);
  const auto t0 = std::chrono::steady_clock::now();
  const cli::TrackRun r =
      cli::track_sequence(tracker, frames, warp_of, cli::skips_empty_frames(a.t.cfg), with_embeddings);
  io::write_mot_tracks(a.out, r.rows);
  if (!a.warps_out.empty()) io::write_warps(a.warps_out, r.warps);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cli::global_options().quiet)
    std::fprintf(stderr, "track: %s, %lld frames, %zu rows, %zu IDs -> %s (tracker %.3f ms/frame, total %.2f s)\n",
                 tracker.name().c_str(), static_cast<long long>(r.frames), r.rows.size(), r.ids.size(), a.out.c_str(),
                 r.frames > 0 ? r.tracker_ms / static_cast<double>(r.frames) : 0.0, total);
}

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "track",
      "Track detections with any of the six trackers: botsort, bytetrack (paper §3.3; Ultralytics 8.0.x "
      "behaviour), ocsort, deepocsort, fasttrack, tracktrack (docs/tracking.md)");
  auto a = std::make_shared<Args>();
  cmd->add_option("--dets", a->dets,
                  "Detections, MOT rows frame,id,x,y,w,h,score[,class] (1-based frames, px, x,y top-left)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out,
                  "Output tracks: frame,id,x,y,w,h,score,class (px; the Kalman box, the detection box for OC-SORT)")
      ->required();
  cmd->add_option("--gmc", a->t.gmc_text,
                  "Camera-motion compensation (every tracker): none, sparse, warps or registrar (default none)");
  cmd->add_option("--warps", a->warps,
                  "With --gmc warps: file of 'frame a00 a01 a02 a10 a11 a12' rows (1-based frames); default none");
  cmd->add_option("--homographies", a->homographies,
                  "With --gmc registrar: _vid_transf.txt (ref_from_cur per 0-based frame); default none");
  cmd->add_option("--images", a->images,
                  "With --gmc sparse: printf pattern of the frames, 1-based (e.g. img1/%06d.jpg); default none");
  cmd->add_option("--video", a->video, "With --gmc sparse: the video file (frame 1 = first frame); default none");
  cmd->add_option("--warps-out", a->warps_out,
                  "Write the warps used per processed frame (same format as --warps); default: not written");
  cmd->add_option(
         "--embeddings", a->embeddings,
         "deepocsort/tracktrack appearance: rows frame,index,v1,...,vD (1-based frame, 0-based index of the detection "
         "among its frame's rows in --dets); default none (motion only)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--score-map", a->score_map,
                  "Map the detection scores to [0, 1]: none, sigmoid (detectors giving margins, e.g. HOG) or minmax "
                  "(linear over "
                  "the file); default none")
      ->check(CLI::IsMember({"none", "sigmoid", "minmax"}));
  cli::add_tracker_options(cmd, a->t);
  cmd->callback([a, cmd] {
    const app::SharedTrackerOptions given = cli::shared_tracker_options(a->t, cmd);
    if (!a->t.config.empty()) cli::apply_tracker_config_file(a->t.config, a->t, given);
    cli::apply_tracker_overrides(a->t, given);
    run(*a);
  });
}

GEOTRACK_REGISTER_COMMAND("track", setup);

}  // namespace cmd_track
