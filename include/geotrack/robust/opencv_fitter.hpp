// SPDX-License-Identifier: MIT
/// @file robust::OpenCvFitter: the RobustFitter adaptor over cv::findHomography (every legacy
/// method code the reference accepts), cv::estimateAffine2D (6-DoF affine) and
/// cv::estimateAffinePartial2D (4-DoF similarity), stabilo.
/// This is the only OpenCV user of `robust/`; the robust umbrella header does not include it.
#pragma once

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <chrono>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/robust/types.hpp"

namespace geotrack::robust {

/// OpenCV's legacy robust-method codes (the values of cv::LMEDS, cv::RANSAC, cv::RHO, cv::USAC_*).
namespace method {
inline constexpr int kLmeds = 4;
inline constexpr int kRansac = 8;
inline constexpr int kRho = 16;
inline constexpr int kUsacDefault = 32;
inline constexpr int kUsacParallel = 33;
inline constexpr int kUsacFundamental8Pts = 34;  ///< a fundamental-matrix solver: always refused
inline constexpr int kUsacFast = 35;
inline constexpr int kUsacAccurate = 36;
inline constexpr int kUsacProsac = 37;
inline constexpr int kUsacMagsac = 38;  ///< MAGSAC++, the paper's choice
}  // namespace method

[[nodiscard]] constexpr std::string_view to_string(ModelKind k) noexcept {
  switch (k) {
    case ModelKind::projective:
      return "projective";
    case ModelKind::affine:
      return "affine";
    case ModelKind::similarity:
      return "similarity";
  }
  return "unknown";
}

/// Whether OpenCV 4.6 supports `code` for `model` (measured: estimateAffine2D takes LMEDS,
/// RANSAC and the USAC codes; estimateAffinePartial2D only LMEDS and RANSAC; RHO is homography
/// only; 34 is never a valid choice here).
[[nodiscard]] constexpr bool method_supported(ModelKind model, int code) noexcept {
  using namespace method;
  const bool usac = code == kUsacDefault || code == kUsacParallel || (code >= kUsacFast && code <= kUsacMagsac);
  switch (model) {
    case ModelKind::projective:
      return code == kLmeds || code == kRansac || code == kRho || usac;
    case ModelKind::affine:
      return code == kLmeds || code == kRansac || usac;
    case ModelKind::similarity:
      return code == kLmeds || code == kRansac;
  }
  return false;
}

/// Robust fit through OpenCV. The model maps src (current frame) to dst (reference frame).
/// Points are passed to OpenCV as float32 in the given order, which (with a deterministic method
/// such as USAC_MAGSAC, USAC_DEFAULT, USAC_ACCURATE, RANSAC) makes the result bit-identical to the
/// reference's call. USAC_PARALLEL is not reproducible run to run.
/// Thread safety: no shared state of its own; OpenCV's RNG for RANSAC/LMEDS is thread-local.
struct OpenCvFitter {
  struct Options {
    ModelKind model = ModelKind::projective;  ///< projective (the paper), affine or similarity
    int method = method::kUsacMagsac;         ///< legacy method code (38 = MAGSAC++)
    double threshold_px = 2.0;                ///< reprojection threshold (px), > 0
    double confidence = 0.999999;             ///< in (0, 1)
    int max_iterations = 5000;                ///< > 0
    int refine_iterations = 10;               ///< Levenberg-Marquardt steps (affine/similarity only), >= 0
  };

  /// @throws Error naming the field and value for an unsupported method/model pair or a bad value.
  OpenCvFitter() : OpenCvFitter(Options{}) {}
  explicit OpenCvFitter(Options o) : options_(o) { validate(o); }

  static void validate(const Options& o) {
    if (o.method == method::kUsacFundamental8Pts)
      throw make_error({"", 0, "method"}, "method 34 (USAC_FM_8PTS) estimates a fundamental matrix, not a homography",
                       std::to_string(o.method));
    if (!method_supported(o.model, o.method)) {
      std::string what = "robust method not supported for the ";
      what += to_string(o.model);
      what += " model by OpenCV " CV_VERSION;
      what += o.model == ModelKind::projective ? " (use 4, 8, 16, 32, 33, 35, 36, 37 or 38)"
              : o.model == ModelKind::affine   ? " (use 4, 8, 32, 33, 35, 36, 37 or 38)"
                                               : " (use 4 = LMEDS or 8 = RANSAC)";
      throw make_error({"", 0, "method"}, what, value_text(o.method));
    }
    if (!(o.threshold_px > 0)) throw make_error({"", 0, "threshold_px"}, "must be > 0", value_text(o.threshold_px));
    if (!(o.confidence > 0 && o.confidence < 1))
      throw make_error({"", 0, "confidence"}, "must be in (0, 1)", value_text(o.confidence));
    if (o.max_iterations <= 0) throw make_error({"", 0, "max_iterations"}, "must be > 0", value_text(o.max_iterations));
    if (o.refine_iterations < 0)
      throw make_error({"", 0, "refine_iterations"}, "must be >= 0", value_text(o.refine_iterations));
  }

  /// Fits the model. Status: too_few_matches below the minimal sample, failed on an OpenCV
  /// exception, no_consensus when OpenCV returns no model, degenerate for a non-finite model.
  [[nodiscard]] Report fit(std::span<const Correspondence> c) const {
    const auto t0 = std::chrono::steady_clock::now();
    Report r;
    const auto done = [&](Status s) {
      r.status = s;
      r.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return r;
    };
    r.inlier_mask.assign(c.size(), 0);
    if (c.size() < robust::min_sample_size(options_.model)) return done(Status::too_few_matches);
    std::vector<cv::Point2f> src(c.size()), dst(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      src[i] = {static_cast<float>(c[i].src.x()), static_cast<float>(c[i].src.y())};
      dst[i] = {static_cast<float>(c[i].dst.x()), static_cast<float>(c[i].dst.y())};
    }
    cv::Mat m;
    std::vector<std::uint8_t> mask;
    try {
      const auto iters = static_cast<std::size_t>(options_.max_iterations);
      const auto refine = static_cast<std::size_t>(options_.refine_iterations);
      switch (options_.model) {
        case ModelKind::projective:
          m = cv::findHomography(src, dst, options_.method, options_.threshold_px, mask, options_.max_iterations,
                                 options_.confidence);
          break;
        case ModelKind::affine:
          m = cv::estimateAffine2D(src, dst, mask, options_.method, options_.threshold_px, iters, options_.confidence,
                                   refine);
          break;
        case ModelKind::similarity:
          m = cv::estimateAffinePartial2D(src, dst, mask, options_.method, options_.threshold_px, iters,
                                          options_.confidence, refine);
          break;
      }
    } catch (const cv::Exception&) {
      return done(Status::failed);
    }
    if (m.empty()) return done(Status::no_consensus);
    m.convertTo(m, CV_64F);
    Homography h = Homography::Identity();
    for (int i = 0; i < m.rows; ++i)
      for (int j = 0; j < 3; ++j) h(i, j) = m.at<double>(i, j);
    if (!h.allFinite()) return done(Status::degenerate);
    r.model = h;
    if (mask.size() == c.size()) r.inlier_mask = std::move(mask);
    for (auto v : r.inlier_mask) r.num_inliers += v != 0;
    return done(Status::ok);
  }

  [[nodiscard]] const Options& options() const noexcept { return options_; }
  /// Correspondences the configured model needs (robust::MinimalSampleAware).
  [[nodiscard]] std::size_t min_sample_size() const noexcept { return robust::min_sample_size(options_.model); }

 private:
  Options options_;
};

}  // namespace geotrack::robust
