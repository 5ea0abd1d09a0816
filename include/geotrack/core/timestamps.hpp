// SPDX-License-Identifier: MIT
/// @file Timestamps by frame from the flight log (as geo-trax assigns them): verbatim
/// strings, the log's first frame rebased to video frame 0; a missing frame gets the reference's
/// placeholder `0000-00-00 00:00:00.000`.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack {

inline constexpr std::string_view kMissingTimestamp = "0000-00-00 00:00:00.000";

/// Frame -> timestamp table (sorted by frame, so that a log whose frames jump to 1e15 needs no
/// memory in proportion to the jump; docs/security.md).
class FrameTimestamps {
 public:
  FrameTimestamps() = default;
  /// @param log_frames the log's frame column (any start; rebased so the first is 0)
  /// @param stamps     the timestamp strings, one per frame (a repeated frame: the last one wins)
  FrameTimestamps(std::span<const FrameIndex> log_frames, std::span<const std::string> stamps) {
    if (log_frames.empty()) return;
    const FrameIndex first = *std::min_element(log_frames.begin(), log_frames.end());
    entries_.reserve(log_frames.size());
    for (std::size_t i = 0; i < log_frames.size(); ++i)  // unsigned: no overflow whatever the frames
      entries_.push_back({static_cast<std::uint64_t>(log_frames[i]) - static_cast<std::uint64_t>(first), stamps[i]});
    std::stable_sort(entries_.begin(), entries_.end(),
                     [](const Entry& a, const Entry& b) { return a.frame < b.frame; });
    std::vector<Entry> unique;
    unique.reserve(entries_.size());
    for (auto& e : entries_) {
      if (!unique.empty() && unique.back().frame == e.frame)
        unique.back() = std::move(e);
      else
        unique.push_back(std::move(e));
    }
    entries_ = std::move(unique);
  }
  [[nodiscard]] bool empty() const noexcept { return entries_.empty(); }
  /// The timestamp of video frame k, or kMissingTimestamp. O(log n).
  [[nodiscard]] std::string_view at(FrameIndex k) const noexcept {
    if (k < 0) return kMissingTimestamp;
    const auto key = static_cast<std::uint64_t>(k);
    const auto it = std::lower_bound(entries_.begin(), entries_.end(), key,
                                     [](const Entry& e, std::uint64_t f) { return e.frame < f; });
    if (it == entries_.end() || it->frame != key || it->stamp.empty()) return kMissingTimestamp;
    return it->stamp;
  }

 private:
  struct Entry {
    std::uint64_t frame;  ///< rebased video frame
    std::string stamp;
  };
  std::vector<Entry> entries_;
};

/// The names under traffic::, where they lived before core/.
namespace traffic {
using geotrack::FrameTimestamps;
using geotrack::kMissingTimestamp;
}  // namespace traffic

}  // namespace geotrack
