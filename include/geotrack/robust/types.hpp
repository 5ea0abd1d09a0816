// SPDX-License-Identifier: MIT
/// @file Types shared by every robust fitter (the OpenCV adaptor and geotrack's own framework):
/// correspondences, the model kind, the fit report, and the RobustFitter concept.
#pragma once

#include <Eigen/Core>

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::robust {

/// One point correspondence: `src` in the current frame, `dst` in the reference frame (px).
/// A fitted model maps src -> dst (dst_from_src).
struct Correspondence {
  Vec2 src;
  Vec2 dst;
};

/// The transformation family a fitter estimates.
enum class ModelKind : std::uint8_t {
  projective,  ///< 8-DoF homography
  affine,      ///< 6-DoF affine (bottom row 0 0 1)
  similarity,  ///< 4-DoF rotation + uniform scale + translation
};

/// Smallest number of correspondences that determines a model: 4 (projective), 3 (affine),
/// 2 (similarity).
[[nodiscard]] constexpr std::size_t min_sample_size(ModelKind k) noexcept {
  return k == ModelKind::projective ? 4 : k == ModelKind::affine ? 3 : 2;
}

/// Result of a robust fit, returned by value.
struct Report {
  Status status = Status::failed;             ///< ok, too_few_matches, no_consensus, degenerate, failed
  Homography model = Homography::Identity();  ///< dst_from_src (3x3 also for affine and similarity)
  std::vector<std::uint8_t> inlier_mask;      ///< one flag per input correspondence
  std::size_t num_inliers = 0;
  std::size_t iterations = 0;  ///< 0 when the backend does not report it
  double fit_ms = 0;           ///< wall time of the fit
  [[nodiscard]] bool ok() const noexcept { return status == Status::ok; }
};

/// A robust model fitter over correspondences: the registration's robust-estimation policy.
template <class T>
concept RobustFitter = requires(T& r, std::span<const Correspondence> c) {
  { r.fit(c) } -> std::same_as<Report>;
};

/// Optional: a fitter that says how many correspondences its model needs (both shipped fitters
/// do); the registrar stops with too_few_matches below it. Fitters without it are given >= 4.
template <class T>
concept MinimalSampleAware = requires(const T& r) {
  { r.min_sample_size() } -> std::convertible_to<std::size_t>;
};

/// The number of correspondences below which `fitter` cannot fit its model.
template <RobustFitter T>
[[nodiscard]] std::size_t min_correspondences(const T& fitter) {
  if constexpr (MinimalSampleAware<T>)
    return fitter.min_sample_size();
  else
    return 4;
}

}  // namespace geotrack::robust
