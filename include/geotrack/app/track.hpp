// SPDX-License-Identifier: MIT
/// @file Tracking a whole sequence of detections as a library call (`geotrack track`,
/// `geotrack.track`): the settings of a run (the six trackers' configuration and the camera
/// motion), the options that set one value in every tracker that has it (`track_buffer`,
/// `match_thresh`, ...), reading a tracker configuration (a preset, a pipeline YAML's `tracker:`
/// section or an Ultralytics-style tracker file), and the loop over the frames.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/app/config.hpp"
#include "geotrack/app/config_keys.hpp"
#include "geotrack/app/presets.hpp"
#include "geotrack/app/progress.hpp"
#include "geotrack/app/tracker.hpp"
#include "geotrack/app/yaml_values.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/io/mot.hpp"

namespace geotrack::app {

/// The camera motion of a whole-sequence run: none, sparse optical flow on the frames, warps
/// read from a file, or the registration's homographies (`geotrack track --gmc`).
enum class TrackGmc : std::uint8_t { none, sparse, warps, registrar };

namespace detail {
inline constexpr const char* kTrackGmcNames[] = {"none", "sparse", "warps", "registrar"};
}  // namespace detail

[[nodiscard]] constexpr std::string_view to_string(TrackGmc g) noexcept {
  return detail::kTrackGmcNames[static_cast<int>(g)];
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline TrackGmc parse_track_gmc(std::string_view s, const SourceLocation& where = {"", 0, "gmc"}) {
  return detail::parse_enum<TrackGmc>(detail::kTrackGmcNames, s, where, "must be none, sparse, warps or registrar");
}

/// The settings of one tracking run: the six trackers' configuration, where it came from, the
/// camera motion and the values a tracker file may set for BoT-SORT and ByteTrack.
struct TrackSettings {
  TrackerConfig cfg;                   ///< the six trackers' options (defaults: the papers' / geo-trax's)
  std::string config;                  ///< the configuration's source (a preset name or a file; '' = none)
  TrackGmc gmc = TrackGmc::none;       ///< camera motion; a tracker file's gmc_method sets it
  bool update_on_empty_frame = false;  ///< BoT-SORT/ByteTrack: update on frames without detections
  double frame_rate = 30;              ///< video rate (fps), > 0; scales the lost-track buffers
};

/// Values that set one option in every tracker that has it, applied after the configuration
/// (the program's --track-buffer, ..., Python's keywords); unset = the configuration's.
struct SharedTrackerOptions {
  std::optional<TrackerKind> tracker;  ///< the tracker that runs
  /// High-detection score threshold, [0, 1] (OC-SORT: det_thresh)
  std::optional<double> track_high_thresh;
  std::optional<double> track_low_thresh;  ///< low-detection score threshold, [0, 1] (OC-SORT: low_thresh)
  std::optional<double> new_track_thresh;  ///< score to start a track, [0, 1]
  /// First-association cost limit (1 - IoU*score), (0, 1] (OC-SORT: iou_threshold = 1 - this)
  std::optional<double> match_thresh;
  std::optional<int> track_buffer;            ///< frames a lost track is kept at 30 fps (OC-SORT: max_age), >= 0
  std::optional<double> frame_rate;           ///< video rate (fps), > 0; scales the buffers
  std::optional<int> delta_t;                 ///< OC-SORT/Deep OC-SORT: frames back for the velocity direction
  std::optional<double> inertia;              ///< OC-SORT/Deep OC-SORT: weight of direction consistency, [0, 1]
  std::optional<int> min_hits;                ///< OC-SORT/Deep OC-SORT: matches before a track is reported
  std::optional<bool> use_byte;               ///< OC-SORT/Deep OC-SORT: BYTE association of low detections
  std::optional<bool> update_on_empty_frame;  ///< BoT-SORT/ByteTrack: update on frames without detections
  std::optional<TrackGmc> gmc;                ///< camera motion of a whole-sequence run
};

/// Applies a tracker configuration read from `label`: a pipeline YAML's `tracker:` section, or an
/// Ultralytics-style tracker mapping (flat keys of one tracker, `tracker_type` naming it). Values
/// set in `given` are left to apply_tracker_overrides (they win over the file).
/// @throws Error naming the source, line and key for unknown keys or wrong values.
inline void apply_tracker_yaml(const YAML::Node& root, const std::string& label, TrackSettings& a,
                               const SharedTrackerOptions& given) {
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw make_error({label, 1}, "the tracker configuration must be a YAML mapping");
  if (root["tracker"]) {
    a.cfg = TrackerConfig{};
    read_tracking_yaml(root["tracker"], a.cfg, label);
    return;
  }
  std::string type(to_string(given.tracker.value_or(a.cfg.active)));
  if (root["tracker_type"] && !given.tracker) type = root["tracker_type"].as<std::string>();
  YAML::Node block(YAML::NodeType::Map);
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw make_error({label, kv.first.Mark().line + 1, ""}, "a key must be a plain name");
    const std::string key = kv.first.as<std::string>();
    try {
      if (key == "tracker_type") continue;
      if (key == "frame_rate") {
        if (!given.frame_rate) a.frame_rate = kv.second.as<double>();
      } else if (key == "update_on_empty_frame") {
        if (!given.update_on_empty_frame) a.update_on_empty_frame = kv.second.as<bool>();
      } else if (key == "gmc_method") {
        if (!given.gmc) {
          const std::string m = kv.second.as<std::string>();
          a.gmc = (m == "sparseOptFlow" || m == "sparse") ? TrackGmc::sparse
                  : (m == "none" || m == "None")          ? TrackGmc::none
                                                          : parse_track_gmc(m, {label, kv.first.Mark().line + 1, key});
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
inline void apply_tracker_config_file(const std::string& path, TrackSettings& a, const SharedTrackerOptions& given) {
  YAML::Node root;
  if (!is_preset_name(path)) {
    try {
      root = YAML::LoadFile(path);
    } catch (const YAML::Exception& e) {
      throw make_error({path}, std::string("cannot read YAML: ") + e.what());
    }
  }
  if (is_preset_name(path) || (root.IsMap() && root["tracker"])) {
    a.cfg = load_pipeline_config(path).tracker;
    return;
  }
  apply_tracker_yaml(root, path, a, given);
}

/// Sets the values given in `o` in every tracker of `t` that has the option (frame_rate and
/// update_on_empty_frame only when given). Does not validate.
inline void apply_shared_tracker_options(TrackerConfig& t, const SharedTrackerOptions& o) {
  if (o.tracker) t.active = *o.tracker;
  if (o.track_high_thresh)
    t.botsort.track_high_thresh = t.bytetrack.track_high_thresh = t.fasttrack.track_high_thresh =
        t.tracktrack.track_high_thresh = t.ocsort.det_thresh = t.deepocsort.det_thresh = *o.track_high_thresh;
  if (o.track_low_thresh)
    t.botsort.track_low_thresh = t.bytetrack.track_low_thresh = t.fasttrack.track_low_thresh =
        t.tracktrack.track_low_thresh = t.ocsort.low_thresh = t.deepocsort.low_thresh = *o.track_low_thresh;
  if (o.new_track_thresh)
    t.botsort.new_track_thresh = t.bytetrack.new_track_thresh = t.fasttrack.new_track_thresh =
        t.tracktrack.new_track_thresh = t.ocsort.new_track_thresh = t.deepocsort.new_track_thresh = *o.new_track_thresh;
  if (o.match_thresh) {
    t.botsort.match_thresh = t.bytetrack.match_thresh = t.fasttrack.match_thresh = t.tracktrack.match_thresh =
        *o.match_thresh;
    t.ocsort.iou_threshold = t.deepocsort.iou_threshold = 1 - *o.match_thresh;
  }
  if (o.track_buffer)
    t.botsort.track_buffer = t.bytetrack.track_buffer = t.fasttrack.track_buffer = t.tracktrack.track_buffer =
        t.ocsort.max_age = t.deepocsort.max_age = *o.track_buffer;
  for (auto* s : {&t.ocsort, &t.deepocsort}) {
    if (o.delta_t) s->delta_t = *o.delta_t;
    if (o.inertia) s->inertia = *o.inertia;
    if (o.min_hits) s->min_hits = *o.min_hits;
    if (o.use_byte) s->use_byte = *o.use_byte;
  }
  if (o.frame_rate)
    t.botsort.frame_rate = t.bytetrack.frame_rate = t.fasttrack.frame_rate = t.tracktrack.frame_rate = *o.frame_rate;
  if (o.update_on_empty_frame)
    t.botsort.update_on_empty_frame = t.bytetrack.update_on_empty_frame = *o.update_on_empty_frame;
}

/// After the configuration: the values given in `o` override every tracker that has the option,
/// the run's frame rate and update_on_empty_frame (given, else the file's, else the defaults)
/// apply to BoT-SORT, ByteTrack, FastTracker and TrackTrack; then the whole configuration is
/// validated. @throws Error naming the option and value.
inline void apply_tracker_overrides(TrackSettings& a, const SharedTrackerOptions& o) {
  SharedTrackerOptions all = o;
  a.frame_rate = o.frame_rate.value_or(a.frame_rate);
  a.update_on_empty_frame = o.update_on_empty_frame.value_or(a.update_on_empty_frame);
  if (o.gmc) a.gmc = *o.gmc;
  all.frame_rate = a.frame_rate;
  all.update_on_empty_frame = a.update_on_empty_frame;
  apply_shared_tracker_options(a.cfg, all);
  validate(a.cfg, a.config);
}

/// Whether the active tracker skips frames without detections: BoT-SORT and ByteTrack do, as
/// Ultralytics 8.0.x (no frame count, no camera motion), unless update_on_empty_frame; the others
/// process every frame.
[[nodiscard]] inline bool skips_empty_frames(const TrackerConfig& t) {
  return (t.active == TrackerKind::botsort && !t.botsort.update_on_empty_frame) ||
         (t.active == TrackerKind::bytetrack && !t.bytetrack.update_on_empty_frame);
}

/// What tracking a whole sequence produced.
struct TrackRun {
  std::vector<io::MotTrackRow> rows;              ///< the rows `geotrack track` writes, in output order
  std::map<FrameIndex, tracking::Affine2> warps;  ///< the warp used per processed frame
  std::set<TrackId> ids;                          ///< the track ids reported
  FrameIndex frames = 0;                          ///< frames 0 .. last detection's frame
  double tracker_ms = 0;                          ///< time spent in the tracker's updates (ms)
};

/// Runs `tracker` (made with external warps) over frames 0 .. the last frame with detections, as
/// `geotrack track` does: a skipped empty frame (`skip_empty`) gets no update and no warp; every
/// other frame gets `warp_of(k)` and, when `embeddings`, the embeddings of frame k. Progress is
/// reported per frame (app::Progress and the thread's hook).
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

}  // namespace geotrack::app
