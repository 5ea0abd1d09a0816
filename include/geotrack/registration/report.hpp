// SPDX-License-Identifier: MIT
/// @file RegistrationReport: the homography of one frame, its status, counts and per-step timings.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string_view>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::registration {

/// What the failure policy did (stabilo).
enum class Fallback : std::uint8_t {
  none,       ///< the estimate is used
  identity,   ///< benchmark mode: failure -> identity
  last_good,  ///< the last successful homography
  unchanged,  ///< no successful homography yet: boxes stay as they are (identity)
};

[[nodiscard]] constexpr std::string_view to_string(Fallback f) noexcept {
  switch (f) {
    case Fallback::none:
      return "none";
    case Fallback::identity:
      return "identity";
    case Fallback::last_good:
      return "last_good";
    case Fallback::unchanged:
      return "unchanged";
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

  StepTimings& operator+=(const StepTimings& o) noexcept {
    grey_ms += o.grey_ms, clahe_ms += o.clahe_ms, mask_ms += o.mask_ms, resize_ms += o.resize_ms;
    detect_ms += o.detect_ms, match_ms += o.match_ms, fit_ms += o.fit_ms, total_ms += o.total_ms;
    return *this;
  }
};

/// The steps of StepTimings by name (total_ms excluded), for reports that list every step.
struct StepField {
  const char* name;
  double StepTimings::*ms;
};
inline constexpr StepField kStepFields[] = {{"grey", &StepTimings::grey_ms},     {"clahe", &StepTimings::clahe_ms},
                                            {"mask", &StepTimings::mask_ms},     {"resize", &StepTimings::resize_ms},
                                            {"detect", &StepTimings::detect_ms}, {"match", &StepTimings::match_ms},
                                            {"fit", &StepTimings::fit_ms}};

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
  /// The estimate's own error: per-axis sd (px) of the frame corners it maps, from the inliers'
  /// residuals (registration/error_estimate.hpp); NaN when not estimated (failure, reference frame).
  double error_px = std::numeric_limits<double>::quiet_NaN();
  StepTimings ms{};
  [[nodiscard]] bool ok() const noexcept { return status == Status::ok; }
};

/// The failure policy (stabilo), applied to reports in frame order:
/// an ok estimate is used and remembered; otherwise benchmark mode gives the identity, else the
/// last good homography, else the identity ("unchanged": no good homography yet). The one place
/// of this rule: Registrar applies it frame by frame, StabilizationRunner after a parallel batch.
class FailurePolicy {
 public:
  /// Sets `r.ref_from_cur` and `r.fallback` from `r.status` and `r.estimate`.
  void apply(RegistrationReport& r, bool benchmark_mode) {
    if (r.status == Status::ok) {
      r.ref_from_cur = r.estimate;
      r.fallback = Fallback::none;
      last_good_ = r.estimate;
    } else if (benchmark_mode) {
      r.ref_from_cur = Homography::Identity();
      r.fallback = Fallback::identity;
    } else if (last_good_) {
      r.ref_from_cur = *last_good_;
      r.fallback = Fallback::last_good;
    } else {
      r.ref_from_cur = Homography::Identity();
      r.fallback = Fallback::unchanged;
    }
  }
  /// Forgets the last good homography (a new reference, a cut in the video).
  void reset() noexcept { last_good_.reset(); }
  [[nodiscard]] const std::optional<Homography>& last_good() const noexcept { return last_good_; }
  /// Restores a saved state (checkpoints): the last good homography, or none.
  void restore(std::optional<Homography> last_good) noexcept { last_good_ = std::move(last_good); }

 private:
  std::optional<Homography> last_good_;
};

}  // namespace geotrack::registration
