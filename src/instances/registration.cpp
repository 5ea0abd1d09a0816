// SPDX-License-Identifier: MIT
/// @file geotrack::instances: the paper's, the exact fast and the fast registrar and `make_registrar` (every
/// detector x matcher x fitter a configuration can name), compiled once (docs/architecture.md,
/// "Compile cost").
#include "geotrack/registration/make_registrar.hpp"
#include "geotrack/registration/fast_registrar.hpp"
#include "geotrack/registration/registrar.hpp"

namespace geotrack::registration {
template class Registrar<features::Orb, matching::BruteForceMatcher, robust::OpenCvFitter>;
template class Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::Fitter>;
template class Registrar<features::SimdOrb, matching::BinaryKnnMatcher, robust::OpenCvFitter>;
template AnyRegistrar make_registrar<>(const RegistrationConfig&);
}  // namespace geotrack::registration
