// SPDX-License-Identifier: MIT
/// @file The logic of `geotrack track`, shared by the program and the Python module
/// (`geotrack.track`, `geotrack.BotSort`, `geotrack.ByteTrack`): the tracker options (names,
/// defaults), the Ultralytics-style tracker YAML, and the loop over a whole sequence of detections.
#pragma once

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "progress.hpp"

namespace geotrack::cli {

/// The tracker choice and its options (defaults: the paper's, tracking::TrackerOptions).
struct TrackerArgs {
  std::string tracker = "botsort";
  std::string gmc = "none";  ///< camera-motion compensation of `geotrack track`: none, sparse, warps, registrar
  std::string config;        ///< Ultralytics-style tracker YAML ('' = none)
  tracking::TrackerOptions opt;
};

/// Adds --tracker, --config and the tracker thresholds to `cmd`.
inline void add_tracker_options(CLI::App* cmd, TrackerArgs& a) {
  cmd->add_option("--tracker", a.tracker, "botsort or bytetrack (default botsort)")->check(CLI::IsMember({"botsort", "bytetrack"}));
  cmd->add_option("--config", a.config, "Ultralytics-style tracker YAML (botsort.yaml keys); command-line options win; default: built-in BoT-SORT/ByteTrack values");
  cmd->add_option("--track-high-thresh", a.opt.track_high_thresh, "First-association score threshold (default 0.5)");
  cmd->add_option("--track-low-thresh", a.opt.track_low_thresh, "Second-association score threshold (default 0.1)");
  cmd->add_option("--new-track-thresh", a.opt.new_track_thresh, "Score to start a track (default 0.6)");
  cmd->add_option("--match-thresh", a.opt.match_thresh, "First-association cost limit, 1 - IoU*score (default 0.8)");
  cmd->add_option("--track-buffer", a.opt.track_buffer, "Frames a lost track is kept at 30 fps (default 30)");
  cmd->add_option("--frame-rate", a.opt.frame_rate, "Video rate in fps; scales the buffer (default 30)");
  cmd->add_flag("--update-on-empty-frame", a.opt.update_on_empty_frame,
                "Run the update on frames without detections (Ultralytics >= mid-2025; default off = 8.0.x)");
}

/// The options given on `cmd`, as snake_case names without dashes (`--track-buffer` -> track_buffer).
[[nodiscard]] inline std::set<std::string> given_options(const CLI::App* cmd) {
  std::set<std::string> given;
  for (const auto* o : cmd->get_options())
    if (o->count() > 0) {
      std::string n = o->get_name(false, true);
      while (!n.empty() && n.front() == '-') n.erase(n.begin());
      for (char& c : n)
        if (c == '-') c = '_';
      given.insert(n);
    }
  return given;
}

/// Applies the keys of an Ultralytics-style tracker YAML (botsort.yaml / bytetrack.yaml) to the
/// options not in `given`. `label` names the source in errors.
/// @throws Error naming the source and key for an unknown key, a bad value or with_reid true.
inline void apply_tracker_yaml(const YAML::Node& root, const std::string& label, TrackerArgs& a, const std::set<std::string>& given) {
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw make_error({label}, "the tracker configuration must be a mapping");
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw make_error({label, kv.first.Mark().line + 1, ""}, "a key must be a plain name");
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    const auto num = [&](double& dst) {
      if (!given.count(key)) dst = v.as<double>();
    };
    try {
      if (key == "tracker_type") {
        if (!given.count("tracker")) a.tracker = v.as<std::string>();
      } else if (key == "track_high_thresh") num(a.opt.track_high_thresh);
      else if (key == "track_low_thresh") num(a.opt.track_low_thresh);
      else if (key == "new_track_thresh") num(a.opt.new_track_thresh);
      else if (key == "match_thresh") num(a.opt.match_thresh);
      else if (key == "frame_rate") num(a.opt.frame_rate);
      else if (key == "track_buffer") {
        if (!given.count(key)) a.opt.track_buffer = v.as<int>();
      } else if (key == "fuse_score") a.opt.fuse_score = v.as<bool>();
      else if (key == "update_on_empty_frame") {
        if (!given.count(key)) a.opt.update_on_empty_frame = v.as<bool>();
      } else if (key == "gmc_method") {
        if (!given.count("gmc")) {
          const std::string m = v.as<std::string>();
          a.gmc = (m == "sparseOptFlow" || m == "sparse") ? "sparse" : (m == "none" || m == "None") ? "none" : m;
        }
      } else if (key == "proximity_thresh" || key == "appearance_thresh" || key == "with_reid") {
        if (key == "with_reid" && v.as<bool>()) throw make_error({label, 0, key}, "re-identification is not supported", "true");
      } else {
        throw make_error({label, 0, key}, "unknown tracker option");
      }
    } catch (const YAML::Exception& e) {
      throw make_error({label, 0, key}, std::string("bad value: ") + e.what());
    }
  }
}

/// apply_tracker_yaml on a file. @throws Error naming the file.
inline void apply_tracker_config_file(const std::string& path, TrackerArgs& a, const std::set<std::string>& given) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw make_error({path}, std::string("cannot read YAML: ") + e.what());
  }
  apply_tracker_yaml(root, path, a, given);
}

/// What tracking a whole sequence produced.
struct TrackRun {
  std::vector<io::MotTrackRow> rows;               ///< the rows `geotrack track` writes, in output order
  std::map<FrameIndex, tracking::Affine2> warps;   ///< the warp used per processed frame
  std::set<TrackId> ids;
  FrameIndex frames = 0;                           ///< frames 0 .. last detection's frame
  double tracker_ms = 0;                           ///< time spent in the tracker's updates
};

/// Runs `tracker` over frames 0 .. the last frame with detections, as `geotrack track` does: a
/// frame without detections skips the update (no warp either) unless update_on_empty_frame; every
/// other frame gets `warp_of(k)`. Progress is reported per frame (cli::Progress and its hook).
template <class TTracker>
[[nodiscard]] TrackRun track_sequence(TTracker& tracker, const std::map<FrameIndex, Detections>& frames,
                                      const std::function<tracking::Affine2(FrameIndex)>& warp_of, bool update_on_empty_frame) {
  TrackRun run;
  const FrameIndex last = frames.empty() ? -1 : frames.rbegin()->first;
  run.frames = last + 1;
  const Detections none;
  Progress progress("track", last + 1, "frames");
  for (FrameIndex k = 0; k <= last; ++k) {
    const auto it = frames.find(k);
    const Detections& d = it == frames.end() ? none : it->second;
    if (d.empty() && !update_on_empty_frame) {
      (void)tracker.update(d, nullptr);  // skipped, as Ultralytics 8.0.x: no GMC either
    } else {
      const tracking::Affine2 w = warp_of(k);
      run.warps[k] = w;
      const auto s = std::chrono::steady_clock::now();
      for (const auto& o : tracker.update(d, w)) run.rows.push_back({k, o.id, o.box, o.score, o.class_id}), run.ids.insert(o.id);
      run.tracker_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count();
    }
    progress.advance();
  }
  progress.finish();
  return run;
}

}  // namespace geotrack::cli
