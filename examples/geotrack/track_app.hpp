// SPDX-License-Identifier: MIT
/// @file The command-line edge of `geotrack track`: the CLI11 options of the six trackers (names,
/// help, defaults) and the shared tracker options they give; reading tracker configurations and
/// the loop over a sequence are the application layer's (geotrack/app/track.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include <set>
#include <string>

#include "command.hpp"
#include "geotrack/app/track.hpp"
#include "geotrack/app/tracker.hpp"

namespace geotrack::cli {

/// The tracker choice and its options as `geotrack track` takes them: the run's settings plus
/// the command-line values that apply to several trackers at once.
struct TrackArgs : TrackSettings {
  std::string gmc_text = "none";  ///< --gmc as given (none, sparse, warps, registrar)
  bool update_flag = false;       ///< --update-on-empty-frame
  double frame_rate_arg = 30;     ///< --frame-rate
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
  cmd->add_option("--frame-rate", a.frame_rate_arg,
                  "Video rate in fps; scales the BoT-SORT/ByteTrack buffer (default 30)");
  cmd->add_option("--delta-t", a.delta_t, "OC-SORT/Deep OC-SORT: frames back for the velocity direction (default 3)");
  cmd->add_option("--inertia", a.inertia,
                  "OC-SORT/Deep OC-SORT: weight of the direction-consistency term (default 0.2)");
  cmd->add_option("--min-hits", a.min_hits,
                  "OC-SORT/Deep OC-SORT: consecutive matches before a track is reported (default 3)");
  cmd->add_flag("--use-byte", a.use_byte,
                "OC-SORT/Deep OC-SORT: BYTE association of low-score detections (default off)");
  cmd->add_flag(
      "--update-on-empty-frame", a.update_flag,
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

/// The shared tracker options given on `cmd` (an option left out leaves the configuration's
/// value). @throws Error naming --gmc for an unknown camera motion.
[[nodiscard]] inline SharedTrackerOptions shared_tracker_options(const TrackArgs& a, const CLI::App* cmd) {
  const std::set<std::string> given = given_options(cmd);
  const auto has = [&](const char* n) { return given.count(n) > 0; };
  SharedTrackerOptions o;
  if (has("tracker")) o.tracker = a.cfg.active;
  if (has("track_high_thresh")) o.track_high_thresh = a.high;
  if (has("track_low_thresh")) o.track_low_thresh = a.low;
  if (has("new_track_thresh")) o.new_track_thresh = a.newt;
  if (has("match_thresh")) o.match_thresh = a.match;
  if (has("track_buffer")) o.track_buffer = a.buffer;
  if (has("frame_rate")) o.frame_rate = a.frame_rate_arg;
  if (has("delta_t")) o.delta_t = a.delta_t;
  if (has("inertia")) o.inertia = a.inertia;
  if (has("min_hits")) o.min_hits = a.min_hits;
  if (has("use_byte")) o.use_byte = a.use_byte;
  if (has("update_on_empty_frame")) o.update_on_empty_frame = a.update_flag;
  if (has("gmc")) o.gmc = parse_track_gmc(a.gmc_text, {"", 0, "--gmc"});
  return o;
}

}  // namespace geotrack::cli
