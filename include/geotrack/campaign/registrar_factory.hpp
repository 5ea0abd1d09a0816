// SPDX-License-Identifier: MIT
/// @file The campaign's registrar: a combination's parameters turned into a
/// registration::RegistrationConfig in benchmark mode (failure -> identity, as the reference's
/// campaign), built by registration::make_registrar, behind the runner's TrialRegistrar interface.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <utility>

#include "geotrack/campaign/runner.hpp"
#include "geotrack/campaign/spec.hpp"
#include "geotrack/registration/make_registrar.hpp"
#include "geotrack/registration/config.hpp"

namespace geotrack::campaign {

/// The registration policies of the campaign's trials. Both give the same estimates for every
/// combination: `exact_fast` replaces OpenCV's ORB by geotrack's (features::SimdOrb, identical
/// keypoints and descriptors) and, with `matcher_name bf`, cv::BFMatcher by geotrack's exact SIMD
/// k-NN (Hamming or L2, identical matches); the fitter stays OpenCV's (the reference's).
enum class CampaignPolicies : std::uint8_t {
  exact_fast,  ///< geotrack's exact fast ORB and matcher (the default)
  opencv,      ///< OpenCV's detector and matcher as named by the combination
};

/// "exact-fast" or "opencv" (the program's names).
[[nodiscard]] constexpr std::string_view to_string(CampaignPolicies p) noexcept {
  return p == CampaignPolicies::opencv ? "opencv" : "exact-fast";
}

/// The registration configuration of a combination (benchmark mode on, mask margin 0.15).
/// @throws Error naming the parameter for a value the registration does not accept.
[[nodiscard]] inline registration::RegistrationConfig to_config(
    const RegistrationParams& p, CampaignPolicies policies = CampaignPolicies::exact_fast) {
  namespace reg = registration;
  reg::RegistrationConfig c;
  c.detector = reg::parse_detector_kind(p.detector_name, {"", 0, "detector_name"});
  c.matcher = reg::parse_matcher_kind(p.matcher_name, {"", 0, "matcher_name"});
  c.filter = matching::parse_filter_kind(p.filter_type);
  c.ratio = p.filter_ratio;
  c.model = reg::parse_model_kind(p.transformation_type, {"", 0, "transformation_type"});
  c.method = p.ransac_method;
  c.threshold_px = p.ransac_epipolar_threshold;
  c.confidence = p.ransac_confidence;
  c.max_iterations = p.ransac_max_iter;
  c.max_features = p.max_features;
  c.ref_multiplier = p.ref_multiplier;
  c.downsample = p.downsample_ratio;
  c.clahe = p.clahe;
  c.mask = p.mask_use;
  c.benchmark_mode = true;
  const bool ours = policies == CampaignPolicies::exact_fast;
  c.orb = ours ? reg::OrbImpl::geotrack : reg::OrbImpl::opencv;
  c.matcher_impl = ours ? reg::MatcherImpl::geotrack : reg::MatcherImpl::opencv;
  reg::validate(c);
  return c;
}

/// Adapts a registration::AnyRegistrar to the runner.
class OpenCvTrialRegistrar {
 public:
  explicit OpenCvTrialRegistrar(registration::AnyRegistrar r) : r_(std::move(r)) {}
  void set_reference(const cv::Mat& frame, std::span<const Box> boxes) { (void)r_.set_reference(frame, boxes); }
  /// The reference features, to be shared (ReferenceSharingRegistrar).
  [[nodiscard]] registration::SharedReference reference() const { return r_.reference(); }
  void set_reference(registration::SharedReference ref) { r_.set_reference(std::move(ref)); }
  [[nodiscard]] Estimate register_frame(const cv::Mat& frame, std::span<const Box> boxes) {
    const registration::RegistrationReport rep = r_.register_frame(frame, boxes);
    return {rep.status, rep.ref_from_cur};
  }
  [[nodiscard]] registration::FrameFeatures detect_frame(const cv::Mat& frame, std::span<const Box> boxes) {
    return r_.detect_frame(frame, boxes);
  }
  [[nodiscard]] Estimate register_features(const registration::FrameFeatures& cur) {
    const registration::RegistrationReport rep = r_.register_features(cur);
    return {rep.status, rep.ref_from_cur};
  }

 private:
  registration::AnyRegistrar r_;
};

/// The factory the `geotrack sweep` command uses: the combination's registration policies, by
/// default with geotrack's exact fast ORB and matcher (`CampaignPolicies`).
/// (Deferred like registration::make_registrar: docs/architecture.md, "Compile cost".)
template <class = void>
[[nodiscard]] RegistrarFactory opencv_registrar_factory(CampaignPolicies policies = CampaignPolicies::exact_fast) {
  return [policies](const RegistrationParams& p) {
    return AnyRegistrar(OpenCvTrialRegistrar(registration::make_registrar(to_config(p, policies))));
  };
}

}  // namespace geotrack::campaign
