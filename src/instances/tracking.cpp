// SPDX-License-Identifier: MIT
/// @file geotrack::instances: BoT-SORT with each shipped camera-motion policy and ByteTrack,
/// compiled once (docs/architecture.md, "Compile cost").
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/tracker.hpp"

namespace geotrack::tracking {
template class BasicTracker<KalmanXywh, NoGmc>;
template class BasicTracker<KalmanXywh, ExternalWarps>;
template class BasicTracker<KalmanXywh, RegistrarGmc>;
template class BasicTracker<KalmanXywh, SparseOptFlowGmc>;
template class BasicTracker<KalmanXyah, NoGmc>;
}  // namespace geotrack::tracking
