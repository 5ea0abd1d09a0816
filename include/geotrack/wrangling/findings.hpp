// SPDX-License-Identifier: MIT
/// @file Findings of the data-quality checks (paper Appendix C): what, where (frame range), how bad.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/types.hpp"

namespace geotrack::wrangling {

enum class Severity : std::uint8_t { info, warning, error };

[[nodiscard]] constexpr std::string_view to_string(Severity s) noexcept {
  switch (s) {
    case Severity::info:
      return "info";
    case Severity::warning:
      return "warning";
    case Severity::error:
      return "error";
  }
  return "unknown";
}

/// One anomaly: a kind (stable machine-readable name), its 0-based inclusive frame range (or the
/// vehicle for dataset checks), a severity and a sentence a person can act on.
struct Finding {
  std::string kind;  ///< e.g. "zoom_change", "iso_jump", "timestamp_gap", "hover_drift"
  Severity severity = Severity::warning;
  FrameIndex first_frame = -1;
  FrameIndex last_frame = -1;
  std::int64_t vehicle_id = -1;  ///< dataset checks: the vehicle concerned, else -1
  std::string message;
};
using Findings = std::vector<Finding>;

}  // namespace geotrack::wrangling
