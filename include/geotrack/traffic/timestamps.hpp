// SPDX-License-Identifier: MIT
/// @file Timestamps by frame from the flight log (reference/postprocessing.md stage 11): verbatim
/// strings, the log's first frame rebased to video frame 0; a missing frame gets the reference's
/// placeholder `0000-00-00 00:00:00.000`.
#pragma once

#include <algorithm>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack::traffic {

inline constexpr std::string_view kMissingTimestamp = "0000-00-00 00:00:00.000";

/// Frame -> timestamp table, dense from frame 0.
class FrameTimestamps {
 public:
  FrameTimestamps() = default;
  /// @param log_frames the log's frame column (any start; rebased so the first is 0)
  /// @param stamps     the timestamp strings, one per frame
  FrameTimestamps(std::span<const FrameIndex> log_frames, std::span<const std::string> stamps) {
    if (log_frames.empty()) return;
    const FrameIndex first = *std::min_element(log_frames.begin(), log_frames.end());
    for (std::size_t i = 0; i < log_frames.size(); ++i) {
      const auto k = static_cast<std::size_t>(log_frames[i] - first);
      if (k >= by_frame_.size()) by_frame_.resize(k + 1);
      by_frame_[k] = stamps[i];
    }
  }
  [[nodiscard]] bool empty() const noexcept { return by_frame_.empty(); }
  /// The timestamp of video frame k, or kMissingTimestamp.
  [[nodiscard]] std::string_view at(FrameIndex k) const noexcept {
    if (k < 0 || static_cast<std::size_t>(k) >= by_frame_.size() || by_frame_[static_cast<std::size_t>(k)].empty())
      return kMissingTimestamp;
    return by_frame_[static_cast<std::size_t>(k)];
  }

 private:
  std::vector<std::string> by_frame_;
};

}  // namespace geotrack::traffic
