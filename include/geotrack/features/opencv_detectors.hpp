// SPDX-License-Identifier: MIT
/// @file The OpenCV feature-detector policies: ORB, SIFT, RootSIFT, BRISK, KAZE, AKAZE
/// (paper §3.4.1; as stabilo configures them).
///
/// Thread safety: a policy object is not shared between threads (it holds no OpenCV state
/// between calls, but one Registrar per thread owns its own copy anyway).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/features/concepts.hpp"
#include "geotrack/features/threshold_models.hpp"
#include "geotrack/features/types.hpp"

namespace geotrack::features {

/// True when this build's OpenCV has SIFT's `enable_precise_upscale` (OpenCV >= 4.8).
inline constexpr bool kHasSiftPreciseUpscale = CV_VERSION_MAJOR > 4 || (CV_VERSION_MAJOR == 4 && CV_VERSION_MINOR >= 8);

namespace detail {

inline void check_inputs(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
  GEOTRACK_ASSERT(grey.empty() || grey.type() == CV_8UC1, "feature detection needs an 8-bit grey image");
  GEOTRACK_ASSERT(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == grey.size()),
                  "the mask must be CV_8UC1 and the size of the image");
  GEOTRACK_ASSERT(max_features > 0, "the wanted feature count must be positive");
  (void)grey, (void)mask, (void)max_features;
}

/// Runs one OpenCV Feature2D on the image; an empty image gives empty features.
inline Features run(cv::Feature2D& f, const cv::Mat& grey, const cv::Mat& mask, DescriptorKind kind) {
  Features out;
  out.kind = kind;
  if (grey.empty()) return out;
  f.detectAndCompute(grey, mask, out.keypoints, out.descriptors);
  if (out.keypoints.empty()) out.descriptors.release();
  return out;
}

/// Threshold for a model-driven detector: the fixed one when given, else the model (or the
/// default when the model is switched off).
inline double model_threshold(const std::optional<double>& fixed, bool use_model, ThresholdDetector d, bool mask,
                              bool clahe, int k, double fallback) {
  if (fixed) return *fixed;
  if (!use_model) return fallback;
  return threshold_model(d, mask, clahe)(static_cast<double>(k));
}

[[noreturn]] inline void bad_option(const char* field, const std::string& what, double value) {
  throw make_error({"", 0, field}, what, value_text(value));
}

}  // namespace detail

/// ORB (the paper's choice): only the feature count is set, everything else is OpenCV's default.
struct Orb {
  using Descriptor = std::uint8_t;
  struct Options {};
  explicit Orb(Options = {}) {}
  [[nodiscard]] static constexpr DescriptorKind kind() noexcept { return DescriptorKind::binary; }
  /// @param max_features wanted number of keypoints (`nfeatures`).
  [[nodiscard]] Features detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
    detail::check_inputs(grey, mask, max_features);
    const auto f = cv::ORB::create(max_features);
    return detail::run(*f, grey, mask, kind());
  }
};

/// SIFT: only the feature count is set.
struct Sift {
  using Descriptor = float;
  struct Options {
    /// OpenCV >= 4.8's precise upscaling of the first octave. Off by default (the reference's
    /// default); requesting it on an older OpenCV throws an Error saying so.
    bool enable_precise_upscale = false;
  };
  /// @throws Error "needs OpenCV >= 4.8" when `enable_precise_upscale` is not available.
  Sift() : Sift(Options{}) {}
  explicit Sift(Options o) : options_(o) { validate(o); }
  static void validate(const Options& o) {
    if (o.enable_precise_upscale && !kHasSiftPreciseUpscale)
      throw make_error({"", 0, "enable_precise_upscale"},
                       "SIFT precise upscale needs OpenCV >= 4.8; this build has OpenCV " CV_VERSION, "true");
  }
  [[nodiscard]] static constexpr DescriptorKind kind() noexcept { return DescriptorKind::floating; }
  [[nodiscard]] Features detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
    detail::check_inputs(grey, mask, max_features);
#if CV_VERSION_MAJOR > 4 || (CV_VERSION_MAJOR == 4 && CV_VERSION_MINOR >= 8)
    const auto f = cv::SIFT::create(max_features, 3, 0.04, 10, 1.6, CV_32F, options_.enable_precise_upscale);
#else
    const auto f = cv::SIFT::create(max_features);
#endif
    return detail::run(*f, grey, mask, kind());
  }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  Options options_;
};

/// RootSIFT (Arandjelovic & Zisserman): the SIFT descriptor divided by (its L1 sum + 1e-8), then
/// the element-wise square root, without L2 renormalisation (as the reference does).
struct RootSift {
  using Descriptor = float;
  using Options = Sift::Options;
  RootSift() = default;
  explicit RootSift(Options o) : sift_(o) {}
  [[nodiscard]] static constexpr DescriptorKind kind() noexcept { return DescriptorKind::floating; }
  [[nodiscard]] Features detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
    Features f = sift_.detect_and_compute(grey, mask, max_features);
    for (int r = 0; r < f.descriptors.rows; ++r) {
      float* d = f.descriptors.ptr<float>(r);
      double l1 = 0;
      for (int c = 0; c < f.descriptors.cols; ++c) l1 += std::abs(d[c]);
      const float denom = static_cast<float>(l1 + 1e-8);
      for (int c = 0; c < f.descriptors.cols; ++c) d[c] = std::sqrt(d[c] / denom);
    }
    return f;
  }

 private:
  Sift sift_;
};

/// Options shared by the threshold-driven detectors (BRISK, KAZE, AKAZE).
struct ThresholdOptions {
  /// A fixed detector threshold; unset = derive it from the wanted count with the reference's
  /// linear model (features/threshold_models.hpp).
  std::optional<double> threshold;
  bool use_model = true;  ///< false = the default threshold (BRISK 130, KAZE/AKAZE 0.01)
  bool masked = true;     ///< pick the model row fitted with exclusion masks on (the default)
  bool clahe = false;     ///< pick the model row fitted with CLAHE on
};

/// BRISK, threshold = round(b + m * K) (an integer FAST threshold).
struct Brisk {
  using Descriptor = std::uint8_t;
  using Options = ThresholdOptions;
  explicit Brisk(Options o = {}) : options_(o) {
    if (o.threshold && !(*o.threshold >= 0))
      detail::bad_option("threshold", "BRISK threshold must be >= 0", *o.threshold);
  }
  [[nodiscard]] static constexpr DescriptorKind kind() noexcept { return DescriptorKind::binary; }
  [[nodiscard]] int threshold_for(int k) const {
    return static_cast<int>(
        round_half_even(detail::model_threshold(options_.threshold, options_.use_model, ThresholdDetector::brisk,
                                                options_.masked, options_.clahe, k, kBriskDefaultThreshold)));
  }
  [[nodiscard]] Features detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
    detail::check_inputs(grey, mask, max_features);
    const auto f = cv::BRISK::create(std::max(0, threshold_for(max_features)));
    return detail::run(*f, grey, mask, kind());
  }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  Options options_;
};

/// KAZE (float descriptors), threshold = b + m * K.
struct Kaze {
  using Descriptor = float;
  using Options = ThresholdOptions;
  explicit Kaze(Options o = {}) : options_(o) {
    if (o.threshold && !(*o.threshold > 0)) detail::bad_option("threshold", "KAZE threshold must be > 0", *o.threshold);
  }
  [[nodiscard]] static constexpr DescriptorKind kind() noexcept { return DescriptorKind::floating; }
  [[nodiscard]] double threshold_for(int k) const {
    return detail::model_threshold(options_.threshold, options_.use_model, ThresholdDetector::kaze, options_.masked,
                                   options_.clahe, k, kKazeDefaultThreshold);
  }
  [[nodiscard]] Features detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
    detail::check_inputs(grey, mask, max_features);
    const auto f = cv::KAZE::create(false, false, static_cast<float>(threshold_for(max_features)));
    return detail::run(*f, grey, mask, kind());
  }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  Options options_;
};

/// AKAZE (binary MLDB descriptors), threshold = b + m * K.
struct Akaze {
  using Descriptor = std::uint8_t;
  using Options = ThresholdOptions;
  explicit Akaze(Options o = {}) : options_(o) {
    if (o.threshold && !(*o.threshold > 0))
      detail::bad_option("threshold", "AKAZE threshold must be > 0", *o.threshold);
  }
  [[nodiscard]] static constexpr DescriptorKind kind() noexcept { return DescriptorKind::binary; }
  [[nodiscard]] double threshold_for(int k) const {
    return detail::model_threshold(options_.threshold, options_.use_model, ThresholdDetector::akaze, options_.masked,
                                   options_.clahe, k, kAkazeDefaultThreshold);
  }
  [[nodiscard]] Features detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
    detail::check_inputs(grey, mask, max_features);
    const auto f = cv::AKAZE::create(cv::AKAZE::DESCRIPTOR_MLDB, 0, 3, static_cast<float>(threshold_for(max_features)));
    return detail::run(*f, grey, mask, kind());
  }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  Options options_;
};

}  // namespace geotrack::features
