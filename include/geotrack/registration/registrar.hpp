// SPDX-License-Identifier: MIT
/// @file Registrar<FeatureDetector, DescriptorMatcher, RobustFitter>: registers every frame to a
/// fixed reference frame with vehicle boxes as exclusion masks (paper §3.4;
/// stabilo), and the paper's configuration `PaperRegistrar`.
///
/// Thread safety: one Registrar per thread. The cached reference (`SharedReference`) is immutable
/// and may be shared read-only between registrars: build it once with `make_reference` (or take
/// `reference()` from one registrar) and hand it to the others with `set_reference(ref)`.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/grey_half.hpp"
#include "geotrack/features/concepts.hpp"
#include "geotrack/features/opencv_detectors.hpp"
#include "geotrack/matching/brute_force.hpp"
#include "geotrack/matching/concepts.hpp"
#include "geotrack/matching/filters.hpp"
#include "geotrack/registration/concepts.hpp"
#include "geotrack/registration/error_estimate.hpp"
#include "geotrack/registration/mask.hpp"
#include "geotrack/registration/options.hpp"
#include "geotrack/registration/reference_frame.hpp"
#include "geotrack/registration/report.hpp"
#include "geotrack/robust/opencv_fitter.hpp"
#include "geotrack/robust/types.hpp"

namespace geotrack::registration {

/// Intermediate results of one `register_frame`, for tests and diagnostics.
struct RegistrationTrace {
  features::Features current;                           ///< current frame's features (full-res px)
  matching::Matches matches;                            ///< kept matches (query = reference index)
  std::vector<robust::Correspondence> correspondences;  ///< src = current, dst = reference
  std::vector<std::uint8_t> inlier_mask;
};

/// A frame's features with the detection's status and timings (Registrar::detect_frame).
struct FrameFeatures {
  Status status = Status::empty_input;
  features::Features features;  ///< full-resolution keypoints and their descriptors
  StepTimings ms{};             ///< grey ... detect, and total_ms of the detection
};

namespace detail {

class StepClock {
 public:
  StepClock() : t_(std::chrono::steady_clock::now()) {}
  /// Milliseconds since the last lap (or construction).
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - t_).count();
    t_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point t_;
};

/// @throws Error for a frame that is not 8-bit with 1, 3 or 4 channels.
inline void check_frame_type(const cv::Mat& frame) {
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3 && frame.channels() != 4))
    throw make_error({"", 0, "frame"}, "registration needs an 8-bit frame with 1, 3 (BGR) or 4 (BGRA) channels",
                     std::to_string(frame.type()));
}

}  // namespace detail

/// Registers frames to a reference frame.
/// @tparam F feature detector (features::FeatureDetector), e.g. features::Orb
/// @tparam M descriptor matcher (matching::DescriptorMatcher), e.g. matching::BruteForceMatcher
/// @tparam R robust fitter (robust::RobustFitter), e.g. robust::OpenCvFitter
template <features::FeatureDetector F, matching::DescriptorMatcher M, robust::RobustFitter R>
class Registrar {
 public:
  using Options = RegistrarOptions;
  using Detector = F;
  using Matcher = M;
  using Fitter = R;

  /// @throws Error for invalid options (see registration::validate).
  explicit Registrar(Options options = {}, F detector = F(), M matcher = M(), R fitter = R())
      : options_(std::move(options)),
        detector_(std::move(detector)),
        matcher_(std::move(matcher)),
        fitter_(std::move(fitter)) {
    validate(options_);
  }

  /// Computes the reference frame's features (K_ref features, its own boxes as mask) without
  /// storing them. Status: ok, empty_input or too_few_features (no keypoint); the report's
  /// keypoints_ref and timings are filled.
  /// @throws Error for a frame that is not 8-bit with 1, 3 or 4 channels.
  [[nodiscard]] std::pair<SharedReference, RegistrationReport> make_reference(const cv::Mat& frame,
                                                                              std::span<const Box> boxes);

  /// Sets (and caches) the reference frame; it is never updated afterwards. Clears the failure
  /// policy's last good homography. Returns the reference's report (see make_reference).
  RegistrationReport set_reference(const cv::Mat& frame, std::span<const Box> boxes) {
    auto [ref, rep] = make_reference(frame, boxes);
    set_reference(std::move(ref));
    return rep;
  }

  /// Adopts a reference built elsewhere (e.g. shared between threads).
  void set_reference(SharedReference ref) {
    reference_ = std::move(ref);
    failure_.reset();
  }

  [[nodiscard]] const SharedReference& reference() const noexcept { return reference_; }
  [[nodiscard]] bool has_reference() const noexcept { return static_cast<bool>(reference_); }

  /// The detection half of `register_frame`: the frame's features (grey -> CLAHE -> mask ->
  /// resize -> detect), with status empty_input, size_mismatch, too_few_features or ok. For
  /// callers that register one frame under several matcher/fitter settings (the campaign).
  /// @throws Error for a frame that is not 8-bit 1/3/4-channel.
  [[nodiscard]] FrameFeatures detect_frame(const cv::Mat& frame, std::span<const Box> boxes);

  /// The matching half of `register_frame`: matches `cur` (from detect_frame of this registrar
  /// or of one with the same detector and detection options) against the reference, fits, and
  /// applies the failure policy. The report's timings include cur's detection timings.
  /// @pre a reference is set (set_reference); asserted (GEOTRACK_ASSERT).
  RegistrationReport register_features(const FrameFeatures& cur, RegistrationTrace* trace = nullptr);

  /// Registers one frame: the homography current -> reference, counts and timings, after the
  /// failure policy (benchmark mode: identity; else the last good homography; else unchanged).
  /// Same as register_features(detect_frame(frame, boxes)).
  /// @param boxes the frame's vehicle boxes (centre/size px), masked out when masks are on.
  /// @param trace optional intermediate results.
  /// @pre a reference is set (asserted). @throws Error for a frame that is not 8-bit 1/3/4-channel.
  RegistrationReport register_frame(const cv::Mat& frame, std::span<const Box> boxes,
                                    RegistrationTrace* trace = nullptr) {
    GEOTRACK_ASSERT(reference_, "register_frame called before set_reference");
    return register_features(detect_frame(frame, boxes), trace);
  }

  /// Forgets the last good homography (e.g. at a cut in the video).
  void reset_history() noexcept { failure_.reset(); }
  /// The failure policy's state, and its restoration (checkpoints).
  [[nodiscard]] const FailurePolicy& failure_policy() const noexcept { return failure_; }
  void set_failure_policy(const FailurePolicy& f) noexcept { failure_ = f; }

  [[nodiscard]] const Options& options() const noexcept { return options_; }
  [[nodiscard]] F& detector() noexcept { return detector_; }
  [[nodiscard]] M& matcher() noexcept { return matcher_; }
  [[nodiscard]] R& fitter() noexcept { return fitter_; }

 private:
  /// grey -> CLAHE -> mask -> resize -> detect -> keypoints / ratio. Without CLAHE at the
  /// paper's ratio 0.5, grey conversion and resize run fused in strips (`geotrack::detail::grey_half`,
  /// byte-identical; timed as grey). The image buffers are members, reused across frames.
  Status detect(const cv::Mat& frame, std::span<const Box> boxes, int k, features::Features& out, StepTimings& t);

  Status match_and_fit(const features::Features& cur, RegistrationReport& rep, RegistrationTrace* trace);

  Options options_;
  [[no_unique_address]] F detector_;
  [[no_unique_address]] M matcher_;
  [[no_unique_address]] R fitter_;
  SharedReference reference_;
  FailurePolicy failure_;  ///< the last good homography, in frame order
  struct Buffers {
    cv::Mat strip, grey, equalised, mask, small_grey, small_mask;
  } buffers_;  ///< per-frame images, reallocated only when the frame size changes
};

template <features::FeatureDetector F, matching::DescriptorMatcher M, robust::RobustFitter R>
std::pair<SharedReference, RegistrationReport> Registrar<F, M, R>::make_reference(const cv::Mat& frame,
                                                                                  std::span<const Box> boxes) {
  detail::StepClock total;
  RegistrationReport rep;
  auto ref = std::make_shared<ReferenceFrame>();
  ref->size = frame.size();
  ref->max_features = options_.reference_features();
  ref->downsample = options_.downsample;
  rep.status = detect(frame, boxes, ref->max_features, ref->features, rep.ms);
  rep.keypoints_ref = ref->features.size();
  rep.ms.total_ms = total.lap();
  return {std::move(ref), rep};
}

template <features::FeatureDetector F, matching::DescriptorMatcher M, robust::RobustFitter R>
FrameFeatures Registrar<F, M, R>::detect_frame(const cv::Mat& frame, std::span<const Box> boxes) {
  detail::StepClock total;
  FrameFeatures f;
  f.features.kind = detector_.kind();
  if (frame.empty()) {
    f.status = Status::empty_input;
  } else if (!options_.allow_size_mismatch && reference_ && frame.size() != reference_->size) {
    f.status = Status::size_mismatch;
  } else {
    f.status = detect(frame, boxes, options_.max_features, f.features, f.ms);
  }
  f.ms.total_ms = total.lap();
  return f;
}

template <features::FeatureDetector F, matching::DescriptorMatcher M, robust::RobustFitter R>
RegistrationReport Registrar<F, M, R>::register_features(const FrameFeatures& cur, RegistrationTrace* trace) {
  GEOTRACK_ASSERT(reference_, "register_features called before set_reference");
  detail::StepClock total;
  RegistrationReport rep;
  rep.ms = cur.ms;
  rep.keypoints_ref = reference_->features.size();
  rep.keypoints_cur = cur.features.size();
  if (trace) trace->current = cur.features;
  rep.status = cur.status == Status::ok ? match_and_fit(cur.features, rep, trace) : cur.status;
  rep.warn_few_matches = rep.good_matches < static_cast<std::size_t>(std::max(0, options_.warn_good_matches));
  rep.warn_few_inliers = rep.inliers < static_cast<std::size_t>(std::max(0, options_.warn_inliers));
  failure_.apply(rep, options_.benchmark_mode);
  rep.ms.total_ms = cur.ms.total_ms + total.lap();
  return rep;
}

template <features::FeatureDetector F, matching::DescriptorMatcher M, robust::RobustFitter R>
Status Registrar<F, M, R>::detect(const cv::Mat& frame, std::span<const Box> boxes, int k, features::Features& out,
                                  StepTimings& t) {
  out = {};
  out.kind = detector_.kind();
  if (frame.empty()) return Status::empty_input;
  detail::check_frame_type(frame);
  detail::StepClock clock;
  const double r = options_.downsample;
  // A frame that downsamples below 16 px a side has no usable features (the detectors' borders are
  // wider); at 1 px cv::resize and ORB's pyramid throw (tests/pipeline/damaged_media_test.cpp).
  if (cvRound(frame.cols * r) < 16 || cvRound(frame.rows * r) < 16) return Status::too_few_features;
  const bool fused = !options_.clahe && geotrack::detail::can_grey_half(frame, r);
  cv::Mat grey;  // header: the frame itself (grey input) or one of the buffers, never written through
  if (fused) {
    geotrack::detail::grey_half(frame, buffers_.strip, buffers_.small_grey);
    t.grey_ms += clock.lap();
  } else {
    if (frame.channels() == 1) {
      grey = frame;
    } else {
      cv::cvtColor(frame, buffers_.grey, frame.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
      grey = buffers_.grey;
    }
    t.grey_ms += clock.lap();
    if (options_.clahe) {
      cv::createCLAHE(options_.clahe_clip_limit, cv::Size(options_.clahe_tile, options_.clahe_tile))
          ->apply(grey, buffers_.equalised);
      grey = buffers_.equalised;
      t.clahe_ms += clock.lap();
    }
  }
  const bool resized = r != 1.0;
  if (options_.use_masks) {
    exclusion_mask(frame.size(), boxes, options_.mask_margin, buffers_.mask);
    t.mask_ms += clock.lap();
  } else {
    buffers_.mask.release();
    buffers_.small_mask.release();
  }
  if (resized) {
    if (!fused) cv::resize(grey, buffers_.small_grey, cv::Size(), r, r, cv::INTER_LINEAR);
    if (options_.use_masks) cv::resize(buffers_.mask, buffers_.small_mask, cv::Size(), r, r, cv::INTER_LINEAR);
    t.resize_ms += clock.lap();
  }
  out = detector_.detect_and_compute(resized ? buffers_.small_grey : grey,
                                     resized ? buffers_.small_mask : buffers_.mask, k);
  if (resized)
    for (cv::KeyPoint& kp : out.keypoints) {
      kp.pt.x = static_cast<float>(static_cast<double>(kp.pt.x) / r);
      kp.pt.y = static_cast<float>(static_cast<double>(kp.pt.y) / r);
      kp.size = static_cast<float>(static_cast<double>(kp.size) / r);
    }
  t.detect_ms += clock.lap();
  return out.empty() ? Status::too_few_features : Status::ok;
}

template <features::FeatureDetector F, matching::DescriptorMatcher M, robust::RobustFitter R>
Status Registrar<F, M, R>::match_and_fit(const features::Features& cur, RegistrationReport& rep,
                                         RegistrationTrace* trace) {
  const features::Features& ref = reference_->features;
  if (ref.empty()) return Status::too_few_features;

  detail::StepClock clock;
  matching::Matches local_matches;
  matching::Matches& matches = trace ? trace->matches : local_matches;
  matches = matching::select_matches(matcher_, ref, cur, options_.filter);
  rep.good_matches = matches.size();
  rep.ms.match_ms = clock.lap();
  // 4 for a homography, 3 for an affine model, 2 for a similarity (the fitter's model).
  if (matches.size() < robust::min_correspondences(fitter_)) return Status::too_few_matches;

  std::vector<robust::Correspondence> local_corr;
  std::vector<robust::Correspondence>& corr = trace ? trace->correspondences : local_corr;
  corr.resize(matches.size());
  for (std::size_t i = 0; i < matches.size(); ++i) {
    const cv::Point2f& s = cur.keypoints[static_cast<std::size_t>(matches[i].train)].pt;
    const cv::Point2f& d = ref.keypoints[static_cast<std::size_t>(matches[i].query)].pt;
    corr[i] = {Vec2(s.x, s.y), Vec2(d.x, d.y)};
  }
  clock.lap();
  robust::Report fit = fitter_.fit(std::span<const robust::Correspondence>(corr));
  rep.ms.fit_ms = clock.lap();
  rep.inliers = fit.num_inliers;
  if (trace) trace->inlier_mask = fit.inlier_mask;
  if (fit.status != Status::ok) return fit.status;
  rep.estimate = fit.model;
  rep.error_px =
      corner_sigma_px(std::span<const robust::Correspondence>(corr), std::span<const std::uint8_t>(fit.inlier_mask),
                      fit.model, reference_->size.width, reference_->size.height);
  return Status::ok;
}

/// The paper's configuration (§3.4.2): ORB, brute force, OpenCV's MAGSAC++; every option's
/// default is the paper's optimum.
using PaperRegistrar = Registrar<features::Orb, matching::BruteForceMatcher, robust::OpenCvFitter>;

// Compiled once in geotrack::instances when it is linked (docs/architecture.md, "Compile cost").
#ifdef GEOTRACK_INSTANCES
extern template class Registrar<features::Orb, matching::BruteForceMatcher, robust::OpenCvFitter>;
#endif

}  // namespace geotrack::registration
