// SPDX-License-Identifier: MIT
/// @file geotrack::instances: BoT-SORT with each shipped camera-motion policy, ByteTrack, OC-SORT,
/// Deep OC-SORT, FastTracker and TrackTrack with the policy sets the CLI uses, compiled once (docs/architecture.md,
/// "Compile cost").
#include "geotrack/tracking/sparse_gmc.hpp"
#include "geotrack/tracking/fasttracker.hpp"
#include "geotrack/tracking/ocsort.hpp"
#include "geotrack/tracking/tracker.hpp"
#include "geotrack/tracking/tracktrack.hpp"

namespace geotrack::tracking {
template class BasicTracker<KalmanXywh, NoGmc>;
template class BasicTracker<KalmanXywh, ExternalWarps>;
template class BasicTracker<KalmanXywh, RegistrarGmc>;
template class BasicTracker<KalmanXywh, SparseOptFlowGmc>;
template class BasicTracker<KalmanXyah, NoGmc>;
template class BasicOcSort<NoGmc, NoEmbedder>;
template class BasicOcSort<ExternalWarps, NoEmbedder>;
template class BasicOcSort<RegistrarGmc, NoEmbedder>;
template class BasicOcSort<NoGmc, EmbeddingTable>;
template class BasicOcSort<RegistrarGmc, EmbeddingTable>;
template class FastTracker<NoGmc>;
template class FastTracker<ExternalWarps>;
template class FastTracker<RegistrarGmc>;
template class TrackTrack<NoGmc, NoEmbedder>;
template class TrackTrack<ExternalWarps, NoEmbedder>;
template class TrackTrack<RegistrarGmc, NoEmbedder>;
template class TrackTrack<NoGmc, EmbeddingTable>;
template class TrackTrack<RegistrarGmc, EmbeddingTable>;
}  // namespace geotrack::tracking
