// SPDX-License-Identifier: MIT
/// @file The `update` overloads of the trackers with camera motion and appearance (OC-SORT /
/// Deep OC-SORT, TrackTrack), written once: each overload estimates the frame's warp with the GMC
/// policy (or takes it from the caller), computes the embeddings with the embedder (or takes them),
/// and hands both to the tracker's own `step(dets, warp*, embeddings*)`; `coast` likewise hands the
/// warp of a frame without detections to its `coast_step(warp*)`.
#pragma once

#include <span>

#include "geotrack/core/tables.hpp"
#include "geotrack/tracking/embedding.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking::detail {

/// CRTP base of a tracker `Derived` with members `gmc_` (TGmc), `embedder_` (TEmbedder), `emb_`
/// (Embeddings scratch), `step(dets, const Affine2*, const Embeddings*)` and
/// `coast_step(const Affine2*)`; Derived befriends it.
template <class Derived, class TGmc, class TEmbedder>
class AppearanceUpdates {
 public:
  /// One frame. @param dets this frame's detections (invalid boxes and NaN scores ignored).
  /// @param input the GMC policy's input, or nullptr (no compensation this frame).
  /// @returns the reported tracks of this frame, valid until the next call.
  std::span<const TrackOutput> update(std::span<const Detection> dets, const typename TGmc::Input* input = nullptr) {
    return run(dets, input, nullptr);
  }
  /// One frame with appearance: the embedder's input (nullptr: none this frame).
  std::span<const TrackOutput> update(std::span<const Detection> dets, const typename TGmc::Input* input,
                                      const typename TEmbedder::Input* emb_input) {
    Derived& self = static_cast<Derived&>(*this);
    if (emb_input == nullptr) return run(dets, input, nullptr);
    self.embedder_.embed(*emb_input, dets, self.emb_);
    return run(dets, input, &self.emb_);
  }
  /// One frame with an external warp (previous frame -> this frame), bypassing the GMC policy.
  std::span<const TrackOutput> update(std::span<const Detection> dets, const Affine2& warp) {
    return static_cast<Derived&>(*this).step(dets, &warp, nullptr);
  }
  /// One frame with an external warp and the detections' embeddings (one row per detection, or empty).
  /// @throws Error when the embeddings' row count differs from the detection count.
  std::span<const TrackOutput> update(std::span<const Detection> dets, const Affine2& warp, const Embeddings& emb) {
    return static_cast<Derived&>(*this).step(dets, &warp, &emb);
  }
  /// A frame the detector did not see (the pipeline's detect-every-N mode): the GMC policy
  /// estimates its warp as in `update` (nullptr: no compensation) and the tracker carries its
  /// tracks through it (the tracker's `coast` documentation says how). @returns the tracks
  /// reported on it, with predicted boxes and `det_index` = kNoDetection, valid until the next call.
  std::span<const TrackOutput> coast(const typename TGmc::Input* input = nullptr) {
    Derived& self = static_cast<Derived&>(*this);
    if (input == nullptr) return self.coast_step(nullptr);
    const Affine2 w = self.gmc_.estimate(*input);
    return self.coast_step(&w);
  }

 private:
  std::span<const TrackOutput> run(std::span<const Detection> dets, const typename TGmc::Input* input,
                                   const Embeddings* e) {
    Derived& self = static_cast<Derived&>(*this);
    if (input == nullptr) return self.step(dets, nullptr, e);
    const Affine2 w = self.gmc_.estimate(*input);
    return self.step(dets, &w, e);
  }
};

}  // namespace geotrack::tracking::detail
