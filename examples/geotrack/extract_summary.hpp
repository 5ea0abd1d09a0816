// SPDX-License-Identifier: MIT
/// @file The run summary of an extraction as JSON (`geotrack extract --summary-json`, and the
/// `summary` of the Python module's TrackTable): frames, size, rate, counts and the time spent
/// in each stage (ms, summed over the frames).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "extract.hpp"

namespace geotrack::cli {

[[nodiscard]] inline nlohmann::json extract_summary_json(const ExtractResult& r, const std::string& video,
                                                                 int registration_threads) {
  const auto& rep = r.run;
  return {{"video", video}, {"frames", rep.frames}, {"width", r.info.width}, {"height", r.info.height},
          {"fps", r.info.fps}, {"wall_s", rep.wall_s}, {"frames_per_s", rep.frames_per_s()},
          {"detections", rep.detections}, {"track_rows", r.rows_written}, {"tracks", r.tracks_written},
          {"registration_failures", rep.registration_failures},
          {"registration_threads", registration_threads},
          {"ms_total", {{"decode_wait", rep.ms.decode_wait_ms}, {"detect", rep.ms.detect_ms},
                        {"register", rep.ms.register_ms}, {"track", rep.ms.track_ms},
                        {"stabilize", rep.ms.stabilize_ms}, {"decoder_busy", rep.decode_ms},
                        {"post", r.post_ms}, {"write", r.write_ms}}}};
}

}  // namespace geotrack::cli
