// SPDX-License-Identifier: MIT
/// @file RegistrationReport: the homography of one frame, its status, counts and per-step timings.
#pragma once

#include <cstddef>
#include <string_view>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::registration {

/// What the failure policy did (reference/stabilisation.md §1 step 8).
enum class Fallback : std::uint8_t {
  none,       ///< the estimate is used
  identity,   ///< benchmark mode: failure -> identity
  last_good,  ///< the last successful homography
  unchanged,  ///< no successful homography yet: boxes stay as they are (identity)
};

[[nodiscard]] constexpr std::string_view to_string(Fallback f) noexcept {
  switch (f) {
    case Fallback::none: return "none";
    case Fallback::identity: return "identity";
    case Fallback::last_good: return "last_good";
    case Fallback::unchanged: return "unchanged";
  }
  return "unknown";
}

/// Wall time of each step (milliseconds); steps that did not run stay 0.
struct StepTimings {
  double grey_ms = 0;
  double clahe_ms = 0;
  double mask_ms = 0;
  double resize_ms = 0;
  double detect_ms = 0;
  double match_ms = 0;  ///< k-NN and filter
  double fit_ms = 0;
  double total_ms = 0;
};

/// Result of registering one frame (or setting the reference: then only the keypoint counts and
/// the timings up to detection are filled).
struct [[nodiscard]] RegistrationReport {
  Status status = Status::failed;  ///< outcome of the estimate (ok, empty_input, too_few_features,
                                   ///< too_few_matches, no_consensus, degenerate, size_mismatch, failed)
  Homography ref_from_cur = Homography::Identity();  ///< the matrix to apply (after the failure policy)
  Homography estimate = Homography::Identity();      ///< the raw estimate (identity unless ok)
  Fallback fallback = Fallback::none;
  std::size_t keypoints_ref = 0;
  std::size_t keypoints_cur = 0;
  std::size_t good_matches = 0;
  std::size_t inliers = 0;
  bool warn_few_matches = false;  ///< good_matches below RegistrarOptions::warn_good_matches
  bool warn_few_inliers = false;  ///< inliers below RegistrarOptions::warn_inliers
  StepTimings ms{};
  [[nodiscard]] bool ok() const noexcept { return status == Status::ok; }
};

}  // namespace geotrack::registration
