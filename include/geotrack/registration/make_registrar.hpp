// SPDX-License-Identifier: MIT
/// @file `make_registrar(config)`: the registrar a runtime RegistrationConfig describes (detector
/// by name, matcher, robust fitter), wrapped in an AnyRegistrar - for the command line and the
/// campaign. Separate from any_registrar.hpp so that users of the wrapper type (the pipeline's
/// aliases) do not parse every detector, matcher and fitter it can build.
#pragma once

#include <utility>

#include "geotrack/features/opencv_detectors.hpp"
#include "geotrack/features/orb.hpp"
#include "geotrack/matching/binary_knn.hpp"
#include "geotrack/matching/brute_force.hpp"
#include "geotrack/matching/flann.hpp"
#include "geotrack/matching/float_knn.hpp"
#include "geotrack/registration/any_registrar.hpp"
#include "geotrack/registration/config.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/robust/fitter.hpp"
#include "geotrack/robust/opencv_fitter.hpp"

namespace geotrack::registration {

namespace detail {
template <class D, class Mt>
AnyRegistrar make_with(const RegistrationConfig& c, D d, Mt m) {
  if (c.estimator == EstimatorKind::geotrack)
    return AnyRegistrar(Registrar<D, Mt, robust::Fitter>(registrar_options(c), std::move(d), std::move(m),
                                                         robust::Fitter(geotrack_fitter_options(c))));
  return AnyRegistrar(Registrar<D, Mt, robust::OpenCvFitter>(registrar_options(c), std::move(d), std::move(m),
                                                             robust::OpenCvFitter(fitter_options(c))));
}
template <class D>
AnyRegistrar make_with_detector(const RegistrationConfig& c, D d) {
  const MatcherKind matcher = effective_matcher(c);
  if (matcher == MatcherKind::flann) return make_with(c, std::move(d), matching::FlannMatcher());
  if (matcher == MatcherKind::simd) {
    if constexpr (D::kind() == features::DescriptorKind::binary)
      return make_with(c, std::move(d), matching::BinaryKnnMatcher());
    else
      return make_with(c, std::move(d), matching::FloatKnnMatcher());
  }
  return make_with(c, std::move(d), matching::BruteForceMatcher());
}
}  // namespace detail

/// Builds the registrar a runtime configuration describes: detector by name; BF (OpenCV's or
/// geotrack's exact SIMD k-NN), FLANN or geotrack's SIMD matcher; OpenCV's or geotrack's robust
/// fitter; OpenCV's or geotrack's ORB. For the defaults this is a wrapped `ExactFastRegistrar`
/// on AVX2 CPUs (the paper's estimates bit for bit; `PaperRegistrar` elsewhere); `orb = opencv, matcher_impl = opencv`
/// gives `PaperRegistrar` (OpenCV's own ORB and matcher); `matcher = simd, estimator = geotrack` gives `FastRegistrar`.
/// (A function template with an unused parameter: the 30 registrar types it can build are
/// instantiated only in the translation units that call it, or once in `geotrack::instances`;
/// docs/architecture.md, "Compile cost".)
/// @throws Error for an invalid configuration (field and value named), including SIFT's
/// precise upscale on OpenCV < 4.8.
template <class = void>
[[nodiscard]] AnyRegistrar make_registrar(const RegistrationConfig& c);

template <class>
AnyRegistrar make_registrar(const RegistrationConfig& c) {
  validate(c);
  features::ThresholdOptions t;
  t.threshold = c.detector_threshold;
  t.masked = c.mask;
  t.clahe = c.clahe;
  switch (c.detector) {
    case DetectorKind::orb:
      if (resolve(c.orb) == OrbImpl::geotrack) return detail::make_with_detector(c, features::SimdOrb());
      return detail::make_with_detector(c, features::Orb());
    case DetectorKind::sift:
      return detail::make_with_detector(c, features::Sift({c.sift_precise_upscale}));
    case DetectorKind::rsift:
      return detail::make_with_detector(c, features::RootSift({c.sift_precise_upscale}));
    case DetectorKind::brisk:
      return detail::make_with_detector(c, features::Brisk(t));
    case DetectorKind::kaze:
      return detail::make_with_detector(c, features::Kaze(t));
    case DetectorKind::akaze:
      return detail::make_with_detector(c, features::Akaze(t));
  }
  throw make_error({"", 0, "detector"}, "unknown detector");
}

#ifdef GEOTRACK_INSTANCES
extern template AnyRegistrar make_registrar<>(const RegistrationConfig&);
#endif

}  // namespace geotrack::registration
