// SPDX-License-Identifier: MIT
/// @file geotrack::instances: geotrack's own robust fitter (the MAGSAC++/MSAC loop over the
/// homography, affine and similarity estimators), compiled once (docs/architecture.md,
/// "Compile cost").
#include "geotrack/robust/fitter.hpp"

namespace geotrack::robust {
template Report Fitter::fit<>(std::span<const Correspondence>);
}  // namespace geotrack::robust
