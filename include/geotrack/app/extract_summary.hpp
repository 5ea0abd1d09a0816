// SPDX-License-Identifier: MIT
/// @file The run summary of an extraction as JSON (`geotrack extract --summary-json`, and the
/// `summary` of the Python module's TrackTable): frames, size, rate, counts and the time spent
/// in each stage (ms, summed over the frames).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "geotrack/core/memory.hpp"

#include "geotrack/app/extract.hpp"

namespace geotrack::app {

/// Frame ranges "3-7, 12" of a sorted frame list.
[[nodiscard]] inline std::string frame_ranges(const std::vector<pipeline::FrameIssue>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1].frame == v[j].frame + 1) ++j;
    if (!s.empty()) s += ", ";
    s += std::to_string(v[i].frame) + (j > i ? "-" + std::to_string(v[j].frame) : "");
    i = j + 1;
  }
  return s;
}

/// What went wrong with the input, as a status word: ok, damaged (frames skipped), truncated.
[[nodiscard]] inline std::string input_status(const ExtractResult& r) {
  if (!r.stopped_early.empty()) return "truncated";
  return r.skipped.empty() ? "ok" : "damaged";
}

/// The summary: this run's frames, size, rate, counts and stage times, and the whole video's
/// (over resumed runs): status, skipped frames, where decoding stopped, resumes, checkpoints, peak RSS.
[[nodiscard]] inline nlohmann::json extract_summary_json(const ExtractResult& r, const std::string& video,
                                                         int registration_threads) {
  const auto& rep = r.run;
  nlohmann::json skipped = nlohmann::json::array();
  for (const auto& x : r.skipped) skipped.push_back({{"frame", x.frame}, {"what", x.what}});
  return {
      {"video", video},
      {"status", input_status(r)},
      {"frames_total", r.totals.frames},
      {"last_frame", r.last_frame},
      {"frames_in_container", r.frames_in_container},
      {"skipped_frames", skipped},
      {"skipped_ranges", frame_ranges(r.skipped)},
      {"stopped_early", r.stopped_early},
      {"resumed_after", r.resumed_after},
      {"resume_method", pipeline::to_string(r.resume_method)},
      {"resumes", r.totals.resumes},
      {"checkpoints", r.checkpoints},
      {"checkpoint_ms", r.checkpoint_ms},
      {"wall_s_total", r.totals.wall_s},
      {"peak_rss_mib", peak_rss_mib()},
      {"rows_tracked", r.totals.track_rows},
      {"detections_total", r.totals.detections},
      {"frames", rep.frames},
      {"width", r.info.width},
      {"height", r.info.height},
      {"fps", r.info.fps},
      {"wall_s", rep.wall_s},
      {"frames_per_s", rep.frames_per_s()},
      {"detections", rep.detections},
      {"track_rows", r.rows_written},
      {"tracks", r.tracks_written},
      {"registration_failures", rep.registration_failures},
      {"registration_threads", registration_threads},
      {"decode",
       {{"luma_frames", r.luma_frames}, {"bgr_frames", r.bgr_frames}, {"colour_conversions", r.colour_conversions}}},
      {"ms_total",
       {{"decode_wait", rep.ms.decode_wait_ms},
        {"detect", rep.ms.detect_ms},
        {"detect_wait", rep.ms.detect_wait_ms},
        {"register", rep.ms.register_ms},
        {"track", rep.ms.track_ms},
        {"stabilize", rep.ms.stabilize_ms},
        {"decoder_busy", rep.decode_ms},
        {"post", r.post_ms},
        {"write", r.write_ms}}}};
}

}  // namespace geotrack::app
