// SPDX-License-Identifier: MIT
/// @file `geotrack track`: any of the six trackers (BoT-SORT, ByteTrack, OC-SORT, Deep OC-SORT,
/// FastTracker, TrackTrack) over a MOTChallenge detection file, with the camera-motion
/// compensation chosen on the command line (none, sparse optical flow from images or a video,
/// warps from a file, or the stabilisation homographies) and, for the trackers with appearance,
/// embeddings per detection from a file.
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
#include "config_keys.hpp"
#include "geotrack/io/embeddings.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/tracking.hpp"
#include "geotrack/tracking/sparse_gmc.hpp"
#include "pipeline_config.hpp"
#include "progress.hpp"
#include "track_app.hpp"
#include "trackers.hpp"

namespace cmd_track {  // not anonymous: the program is a unity build (CMakeLists.txt)
using namespace geotrack;

struct Args {
  std::string dets, out, gmc = "none", warps, images, video, config, homographies, warps_out, embeddings, score_map = "none";
  cli::TrackingConfig cfg;
  bool update_on_empty_frame = false;
  double frame_rate = 30;
  double high = 0, low = 0, newt = 0, match = 0, inertia = 0;
  int buffer = 0, delta_t = 0, min_hits = 0;
  bool use_byte = false;
};

/// Reads a tracker configuration: a preset name or a pipeline YAML (its `tracker:` section), or
/// an Ultralytics-style tracker file (flat keys of one tracker, `tracker_type` naming it).
/// @throws Error naming file, line and key for unknown keys or wrong values.
void apply_config(const std::string& path, Args& a, const std::set<std::string>& given) {
  if (cli::is_preset_name(path)) {
    const std::string active = a.cfg.active;
    a.cfg = cli::load_pipeline_config(path).tracker;
    if (given.count("tracker")) a.cfg.active = active;
    return;
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw make_error({path}, std::string("cannot read YAML: ") + e.what());
  }
  if (root.IsMap() && root["tracker"]) {
    const std::string active = a.cfg.active;
    a.cfg = cli::load_pipeline_config(path).tracker;
    if (given.count("tracker")) a.cfg.active = active;
    return;
  }
  if (!root.IsMap()) throw make_error({path, 1}, "the tracker configuration must be a YAML mapping");
  std::string type = a.cfg.active;
  if (root["tracker_type"]) type = root["tracker_type"].as<std::string>();
  if (given.count("tracker")) type = a.cfg.active;
  YAML::Node block(YAML::NodeType::Map);
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    try {
      if (key == "tracker_type") continue;
      if (key == "frame_rate") {
        if (!given.count(key)) a.frame_rate = kv.second.as<double>();
      } else if (key == "update_on_empty_frame") {
        if (!given.count(key)) a.update_on_empty_frame = kv.second.as<bool>();
      } else if (key == "gmc_method") {
        if (!given.count("gmc")) {
          const std::string m = kv.second.as<std::string>();
          a.gmc = (m == "sparseOptFlow" || m == "sparse") ? "sparse" : (m == "none" || m == "None") ? "none" : m;
        }
      } else {
        const std::string full = type + "." + key;
        if (std::none_of(std::begin(cli::keys::kTrackerKeys), std::end(cli::keys::kTrackerKeys), [&](const char* k) { return full == k; }))
          throw make_error({path, kv.first.Mark().line + 1, key}, "unknown option of tracker " + type);
        block[key] = kv.second;
      }
    } catch (const YAML::Exception& e) {
      throw make_error({path, kv.first.Mark().line + 1, key}, std::string("bad value: ") + e.what());
    }
  }
  YAML::Node n(YAML::NodeType::Map);
  n["active"] = type;
  n[type] = block;
  cli::read_tracking_yaml(n, a.cfg, path);
}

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
      if (how == "sigmoid") x.score = 1.0 / (1.0 + std::exp(-x.score));
      else x.score = hi > lo ? (x.score - lo) / (hi - lo) : 1.0;  // minmax
    }
}

void run(Args& a) {
  const io::MotTable table = io::read_mot(a.dets);
  auto frames = io::detections_by_frame(table);
  map_scores(frames, a.score_map);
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
  const bool appearance = a.cfg.active == "deepocsort" || a.cfg.active == "tracktrack";
  tracking::EmbeddingTable emb;
  if (!a.embeddings.empty()) {
    if (!appearance) throw make_error({"", 0, "--embeddings"}, "only deepocsort and tracktrack use appearance", a.cfg.active);
    emb = tracking::EmbeddingTable(io::read_embeddings(a.embeddings));
  }
  cli::CliTracker tracker(a.cfg, emb, /*external_warps=*/true);
  // BoT-SORT and ByteTrack skip frames without detections as Ultralytics 8.0.x does (no frame
  // count, no GMC); the other trackers process every frame.
  const bool skip_empty = (a.cfg.active == "botsort" || a.cfg.active == "bytetrack") && !a.update_on_empty_frame;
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
    if (d.empty() && skip_empty) {
      (void)tracker.update(d, nullptr);  // skipped, as Ultralytics 8.0.x: no GMC either
    } else {
      const tracking::Affine2 w = warp_of(k);
      used[k] = w;
      const auto s = std::chrono::steady_clock::now();
      for (const auto& o : tracker.update(d, w, emb.frames().empty() ? FrameIndex{-1} : k))
        rows.push_back({k, o.id, o.box, o.score, o.class_id}), ids.insert(o.id);
      tracker_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count();
    }
    progress.advance();
  }
  progress.finish();
  io::write_mot_tracks(a.out, rows);
  if (!a.warps_out.empty()) io::write_warps(a.warps_out, used);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cli::global_options().quiet)
    std::fprintf(stderr, "track: %s, %lld frames, %zu rows, %zu IDs -> %s (tracker %.3f ms/frame, total %.2f s)\n", a.cfg.active.c_str(),
                 static_cast<long long>(last + 1), rows.size(), ids.size(), a.out.c_str(),
                 last >= 0 ? tracker_ms / static_cast<double>(last + 1) : 0.0, total);
}

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("track",
                                 "Track detections with any of the six trackers: botsort, bytetrack (paper §3.3; Ultralytics 8.0.x "
                                 "behaviour), ocsort, deepocsort, fasttrack, tracktrack (docs/tracking.md)");
  auto a = std::make_shared<Args>();
  cmd->add_option("--tracker", a->cfg.active, "botsort, bytetrack, ocsort, deepocsort, fasttrack or tracktrack (default botsort)")
      ->check(CLI::IsMember({"botsort", "bytetrack", "ocsort", "deepocsort", "fasttrack", "tracktrack"}));
  cmd->add_option("--dets", a->dets, "Detections, MOT rows frame,id,x,y,w,h,score[,class] (1-based frames, px, x,y top-left)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "Output tracks: frame,id,x,y,w,h,score,class (px; the Kalman box, the detection box for OC-SORT)")->required();
  cmd->add_option("--gmc", a->gmc, "Camera-motion compensation (every tracker): none, sparse, warps or registrar (default none)");
  cmd->add_option("--warps", a->warps, "With --gmc warps: file of 'frame a00 a01 a02 a10 a11 a12' rows (1-based frames); default none");
  cmd->add_option("--homographies", a->homographies, "With --gmc registrar: _vid_transf.txt (ref_from_cur per 0-based frame); default none");
  cmd->add_option("--images", a->images, "With --gmc sparse: printf pattern of the frames, 1-based (e.g. img1/%06d.jpg); default none");
  cmd->add_option("--video", a->video, "With --gmc sparse: the video file (frame 1 = first frame); default none");
  cmd->add_option("--warps-out", a->warps_out, "Write the warps used per processed frame (same format as --warps); default: not written");
  cmd->add_option("--embeddings", a->embeddings,
                  "deepocsort/tracktrack appearance: rows frame,index,v1,...,vD (1-based frame, 0-based index of the detection "
                  "among its frame's rows in --dets); default none (motion only)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--score-map", a->score_map,
                  "Map the detection scores to [0, 1]: none, sigmoid (detectors giving margins, e.g. HOG) or minmax (linear over "
                  "the file); default none")
      ->check(CLI::IsMember({"none", "sigmoid", "minmax"}));
  cmd->add_option("-c,--config", a->config,
                  "Tracker configuration: a preset name (default, confident, lenient, stable), a pipeline YAML (its tracker: "
                  "section) or an Ultralytics-style tracker YAML (tracker_type + that tracker's keys); command-line options "
                  "win; default: built-in values");
  cmd->add_option("--track-high-thresh", a->high, "High-detection score threshold ([0, 1]); default 0.5 BoT-SORT/ByteTrack, 0.6 OC-SORT/TrackTrack, 0.25 FastTracker");
  cmd->add_option("--track-low-thresh", a->low, "Low-detection score threshold ([0, 1]); default 0.1 (0.25 TrackTrack)");
  cmd->add_option("--new-track-thresh", a->newt, "Score to start a track ([0, 1]); default 0.6 (OC-SORT 0, FastTracker 0.25, TrackTrack 0.7)");
  cmd->add_option("--match-thresh", a->match, "First-association cost limit (1 - IoU*score; OC-SORT: 1 - its IoU threshold); default 0.8 (OC-SORT/TrackTrack 0.7)");
  cmd->add_option("--track-buffer", a->buffer, "Frames a lost track is kept at 30 fps (OC-SORT max_age) (default 30)");
  cmd->add_option("--frame-rate", a->frame_rate, "Video rate in fps; scales the BoT-SORT/ByteTrack buffer (default 30)");
  cmd->add_option("--delta-t", a->delta_t, "OC-SORT/Deep OC-SORT: frames back for the velocity direction (default 3)");
  cmd->add_option("--inertia", a->inertia, "OC-SORT/Deep OC-SORT: weight of the direction-consistency term (default 0.2)");
  cmd->add_option("--min-hits", a->min_hits, "OC-SORT/Deep OC-SORT: consecutive matches before a track is reported (default 3)");
  cmd->add_flag("--use-byte", a->use_byte, "OC-SORT/Deep OC-SORT: BYTE association of low-score detections (default off)");
  cmd->add_flag("--update-on-empty-frame", a->update_on_empty_frame,
                "BoT-SORT/ByteTrack: run the update on frames without detections (Ultralytics >= mid-2025; default off = 8.0.x)");
  cmd->callback([a, cmd] {
    const std::set<std::string> given = cli::given_options(cmd);
    if (!a->config.empty()) apply_config(a->config, *a, given);
    auto& t = a->cfg;
    if (given.count("track_high_thresh"))
      t.botsort.track_high_thresh = t.bytetrack.track_high_thresh = t.fasttrack.track_high_thresh = t.tracktrack.track_high_thresh =
          t.ocsort.det_thresh = t.deepocsort.det_thresh = a->high;
    if (given.count("track_low_thresh"))
      t.botsort.track_low_thresh = t.bytetrack.track_low_thresh = t.fasttrack.track_low_thresh = t.tracktrack.track_low_thresh =
          t.ocsort.low_thresh = t.deepocsort.low_thresh = a->low;
    if (given.count("new_track_thresh"))
      t.botsort.new_track_thresh = t.bytetrack.new_track_thresh = t.fasttrack.new_track_thresh = t.tracktrack.new_track_thresh =
          t.ocsort.new_track_thresh = t.deepocsort.new_track_thresh = a->newt;
    if (given.count("match_thresh")) {
      t.botsort.match_thresh = t.bytetrack.match_thresh = t.fasttrack.match_thresh = t.tracktrack.match_thresh = a->match;
      t.ocsort.iou_threshold = t.deepocsort.iou_threshold = 1 - a->match;
    }
    if (given.count("track_buffer"))
      t.botsort.track_buffer = t.bytetrack.track_buffer = t.fasttrack.track_buffer = t.tracktrack.track_buffer = t.ocsort.max_age =
          t.deepocsort.max_age = a->buffer;
    for (auto* o : {&t.ocsort, &t.deepocsort}) {
      if (given.count("delta_t")) o->delta_t = a->delta_t;
      if (given.count("inertia")) o->inertia = a->inertia;
      if (given.count("min_hits")) o->min_hits = a->min_hits;
      if (given.count("use_byte")) o->use_byte = a->use_byte;
    }
    t.botsort.frame_rate = t.bytetrack.frame_rate = t.fasttrack.frame_rate = t.tracktrack.frame_rate = a->frame_rate;
    t.botsort.update_on_empty_frame = t.bytetrack.update_on_empty_frame = a->update_on_empty_frame;
    cli::validate(t, a->config);
    run(*a);
  });
}

GEOTRACK_REGISTER_COMMAND("track", setup);

}  // namespace cmd_track
