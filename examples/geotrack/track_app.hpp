// SPDX-License-Identifier: MIT
/// @file The logic of `geotrack track`, shared by the program and the Python module
/// (`geotrack.track`, `geotrack.Tracker`, `geotrack.BotSort`, `geotrack.ByteTrack`): the options
/// of the six trackers (names, defaults), reading a tracker configuration (a preset, a pipeline
/// YAML's `tracker:` section or an Ultralytics-style tracker file), and the loop over a whole
/// sequence of detections.
#pragma once

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/app/config_keys.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/app/config.hpp"
#include "geotrack/app/progress.hpp"
#include "geotrack/app/tracker.hpp"

namespace geotrack::cli {

/// The tracker choice and its options as `geotrack track` takes them: the configuration of all six
/// trackers plus the command-line values that apply to several of them at once.
struct TrackArgs {
  TrackerConfig cfg;         ///< the six trackers' options (built-in defaults: the papers' / geo-trax's)
  std::string config;        ///< -c: a preset name, a pipeline YAML or an Ultralytics-style tracker YAML ('' = none)
  std::string gmc = "none";  ///< camera motion of `geotrack track` (none, sparse, warps, registrar); a tracker YAML's
                             ///< gmc_method sets it
  bool update_on_empty_frame = false;
  double frame_rate = 30;
  double high = 0, low = 0, newt = 0, match = 0, inertia = 0;
  int buffer = 0, delta_t = 0, min_hits = 0;
  bool use_byte = false;
};

/// Adds --tracker, -c/--config and the trackers' thresholds to `cmd` (not --gmc: its choices
/// depend on what the caller can feed).
inline void add_tracker_options(CLI::App* cmd, TrackArgs& a) {
  add_enum_option(cmd, "--tracker", a.cfg.active, kTrackerNames,
                  "botsort, bytetrack, ocsort, deepocsort, fasttrack or tracktrack (default botsort)");
  cmd->add_option(
      "-c,--config", a.config,
      "Tracker configuration: a preset name (default, confident, lenient, stable), a pipeline YAML (its tracker: "
      "section) or an Ultralytics-style tracker YAML (tracker_type + that tracker's keys); command-line options "
      "win; default: built-in values");
  cmd->add_option("--track-high-thresh", a.high,
                  "High-detection score threshold ([0, 1]); default 0.5 BoT-SORT/ByteTrack, 0.6 OC-SORT/TrackTrack, "
                  "0.25 FastTracker");
  cmd->add_option("--track-low-thresh", a.low, "Low-detection score threshold ([0, 1]); default 0.1 (0.25 TrackTrack)");
  cmd->add_option("--new-track-thresh", a.newt,
                  "Score to start a track ([0, 1]); default 0.6 (OC-SORT 0, FastTracker 0.25, TrackTrack 0.7)");
  cmd->add_option("--match-thresh", a.match,
                  "First-association cost limit (1 - IoU*score; OC-SORT: 1 - its IoU threshold); default 0.8 "
                  "(OC-SORT/TrackTrack 0.7)");
  cmd->add_option("--track-buffer", a.buffer, "Frames a lost track is kept at 30 fps (OC-SORT max_age) (default 30)");
  cmd->add_option("--frame-rate", a.frame_rate, "Video rate in fps; scales the BoT-SORT/ByteTrack buffer (default 30)");
  cmd->add_option("--delta-t", a.delta_t, "OC-SORT/Deep OC-SORT: frames back for the velocity direction (default 3)");
  cmd->add_option("--inertia", a.inertia,
                  "OC-SORT/Deep OC-SORT: weight of the direction-consistency term (default 0.2)");
  cmd->add_option("--min-hits", a.min_hits,
                  "OC-SORT/Deep OC-SORT: consecutive matches before a track is reported (default 3)");
  cmd->add_flag("--use-byte", a.use_byte,
                "OC-SORT/Deep OC-SORT: BYTE association of low-score detections (default off)");
  cmd->add_flag(
      "--update-on-empty-frame", a.update_on_empty_frame,
      "BoT-SORT/ByteTrack: run the update on frames without detections (Ultralytics >= mid-2025; default off = 8.0.x)");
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

/// Applies a tracker configuration read from `label`: a pipeline YAML's `tracker:` section, or an
/// Ultralytics-style tracker mapping (flat keys of one tracker, `tracker_type` naming it). Keys in
/// `given` (given on the command line) are left to the caller.
/// @throws Error naming the source, line and key for unknown keys or wrong values.
inline void apply_tracker_yaml(const YAML::Node& root, const std::string& label, TrackArgs& a,
                               const std::set<std::string>& given) {
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw make_error({label, 1}, "the tracker configuration must be a YAML mapping");
  const TrackerKind active = a.cfg.active;
  if (root["tracker"]) {
    a.cfg = TrackerConfig{};
    read_tracking_yaml(root["tracker"], a.cfg, label);
    if (given.count("tracker")) a.cfg.active = active;
    return;
  }
  std::string type(to_string(a.cfg.active));
  if (root["tracker_type"] && !given.count("tracker")) type = root["tracker_type"].as<std::string>();
  YAML::Node block(YAML::NodeType::Map);
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw make_error({label, kv.first.Mark().line + 1, ""}, "a key must be a plain name");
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
        if (std::none_of(std::begin(keys::kTrackerKeys), std::end(keys::kTrackerKeys),
                         [&](const char* k) { return full == k; }))
          throw make_error({label, kv.first.Mark().line + 1, key}, "unknown option of tracker " + type);
        block[key] = kv.second;
      }
    } catch (const YAML::Exception& e) {
      throw make_error({label, kv.first.Mark().line + 1, key}, std::string("bad value: ") + e.what());
    }
  }
  YAML::Node n(YAML::NodeType::Map);
  n["active"] = type;
  n[type] = block;
  read_tracking_yaml(n, a.cfg, label);
}

/// A tracker configuration from a preset (by name) or a YAML file: a pipeline configuration (its
/// `tracker:` section; the whole file is validated) or an Ultralytics-style tracker file.
/// @throws Error naming the file, line and key.
inline void apply_tracker_config_file(const std::string& path, TrackArgs& a, const std::set<std::string>& given) {
  YAML::Node root;
  if (!is_preset_name(path)) {
    try {
      root = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
      throw make_error({path}, std::string("cannot read YAML: ") + e.what());
    }
  }
  if (is_preset_name(path) || (root.IsMap() && root["tracker"])) {
    const TrackerKind active = a.cfg.active;
    a.cfg = load_pipeline_config(path).tracker;
    if (given.count("tracker")) a.cfg.active = active;
    return;
  }
  apply_tracker_yaml(root, path, a, given);
}

/// After the configuration: the command-line values in `given` override every tracker that has
/// the option; then the whole configuration is validated. @throws Error naming the option.
inline void apply_tracker_overrides(TrackArgs& a, const std::set<std::string>& given) {
  auto& t = a.cfg;
  if (given.count("track_high_thresh"))
    t.botsort.track_high_thresh = t.bytetrack.track_high_thresh = t.fasttrack.track_high_thresh =
        t.tracktrack.track_high_thresh = t.ocsort.det_thresh = t.deepocsort.det_thresh = a.high;
  if (given.count("track_low_thresh"))
    t.botsort.track_low_thresh = t.bytetrack.track_low_thresh = t.fasttrack.track_low_thresh =
        t.tracktrack.track_low_thresh = t.ocsort.low_thresh = t.deepocsort.low_thresh = a.low;
  if (given.count("new_track_thresh"))
    t.botsort.new_track_thresh = t.bytetrack.new_track_thresh = t.fasttrack.new_track_thresh =
        t.tracktrack.new_track_thresh = t.ocsort.new_track_thresh = t.deepocsort.new_track_thresh = a.newt;
  if (given.count("match_thresh")) {
    t.botsort.match_thresh = t.bytetrack.match_thresh = t.fasttrack.match_thresh = t.tracktrack.match_thresh = a.match;
    t.ocsort.iou_threshold = t.deepocsort.iou_threshold = 1 - a.match;
  }
  if (given.count("track_buffer"))
    t.botsort.track_buffer = t.bytetrack.track_buffer = t.fasttrack.track_buffer = t.tracktrack.track_buffer =
        t.ocsort.max_age = t.deepocsort.max_age = a.buffer;
  for (auto* o : {&t.ocsort, &t.deepocsort}) {
    if (given.count("delta_t")) o->delta_t = a.delta_t;
    if (given.count("inertia")) o->inertia = a.inertia;
    if (given.count("min_hits")) o->min_hits = a.min_hits;
    if (given.count("use_byte")) o->use_byte = a.use_byte;
  }
  t.botsort.frame_rate = t.bytetrack.frame_rate = t.fasttrack.frame_rate = t.tracktrack.frame_rate = a.frame_rate;
  t.botsort.update_on_empty_frame = t.bytetrack.update_on_empty_frame = a.update_on_empty_frame;
  validate(t, a.config);
}

/// Whether `tracker` skips frames without detections: BoT-SORT and ByteTrack do, as Ultralytics
/// 8.0.x (no frame count, no GMC), unless update_on_empty_frame; the others process every frame.
[[nodiscard]] inline bool skips_empty_frames(const TrackArgs& a) {
  return (a.cfg.active == TrackerKind::botsort || a.cfg.active == TrackerKind::bytetrack) && !a.update_on_empty_frame;
}

/// What tracking a whole sequence produced.
struct TrackRun {
  std::vector<io::MotTrackRow> rows;              ///< the rows `geotrack track` writes, in output order
  std::map<FrameIndex, tracking::Affine2> warps;  ///< the warp used per processed frame
  std::set<TrackId> ids;
  FrameIndex frames = 0;  ///< frames 0 .. last detection's frame
  double tracker_ms = 0;  ///< time spent in the tracker's updates
};

/// Runs `tracker` (made with external warps) over frames 0 .. the last frame with detections, as
/// `geotrack track` does: a skipped empty frame (skip_empty) gets no update and no warp; every
/// other frame gets `warp_of(k)` and, when `embeddings`, the embeddings of frame k. Progress is
/// reported per frame (cli::Progress and its hook).
[[nodiscard]] inline TrackRun track_sequence(AnyTracker& tracker, const std::map<FrameIndex, Detections>& frames,
                                             const std::function<tracking::Affine2(FrameIndex)>& warp_of,
                                             bool skip_empty, bool embeddings) {
  TrackRun run;
  const FrameIndex last = frames.empty() ? -1 : frames.rbegin()->first;
  run.frames = last + 1;
  const Detections none;
  Progress progress("track", last + 1, "frames");
  for (FrameIndex k = 0; k <= last; ++k) {
    const auto it = frames.find(k);
    const Detections& d = it == frames.end() ? none : it->second;
    if (d.empty() && skip_empty) {
      (void)tracker.update(d, nullptr);  // skipped, as Ultralytics 8.0.x: no GMC either
    } else {
      const tracking::Affine2 w = warp_of(k);
      run.warps[k] = w;
      const auto s = std::chrono::steady_clock::now();
      for (const auto& o : tracker.update(d, w, embeddings ? k : FrameIndex{-1}))
        run.rows.push_back({k, o.id, o.box, o.score, o.class_id}), run.ids.insert(o.id);
      run.tracker_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s).count();
    }
    progress.advance();
  }
  progress.finish();
  return run;
}

}  // namespace geotrack::cli
