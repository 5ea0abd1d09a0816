// SPDX-License-Identifier: MIT
/// @file Appearance embeddings for the trackers that use them (Deep OC-SORT, TrackTrack): one
/// vector per detection box, supplied by the caller like the detections. The `Embedder` concept
/// (a ReID network, a file of vectors, ...), `NoEmbedder` (no appearance: the trackers fall back
/// to motion alone) and `EmbeddingTable` (vectors per 0-based frame, e.g. read by
/// tracking::read_embeddings). No OpenCV: an image-based embedder names its own `Input` type.
#pragma once

#include <cmath>
#include <concepts>
#include <cstddef>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/tracking/concepts.hpp"

namespace geotrack::tracking {

/// One appearance vector per detection of a frame, row-major (rows = detections, in the order
/// of the frame's detection list). `dim == 0` means "no embeddings this frame".
struct Embeddings {
  std::size_t dim = 0;      ///< vector length; 0 = none
  std::vector<float> data;  ///< rows * dim values
  [[nodiscard]] bool empty() const noexcept { return dim == 0 || data.empty(); }
  [[nodiscard]] std::size_t rows() const noexcept { return dim == 0 ? 0 : data.size() / dim; }
  [[nodiscard]] std::span<const float> row(std::size_t i) const noexcept { return {data.data() + i * dim, dim}; }
  void clear() noexcept { dim = 0, data.clear(); }
};

/// Gives the appearance vectors of a frame's detections. `Input` is what it reads per frame (an
/// image for a network, a frame index for a file); the pipeline builds it like a camera-motion
/// input (pipeline::GmcInputFrom). `embed` fills `out` with one row per detection, or clears it
/// when it has nothing for the frame. Minimal conforming type: `NoEmbedder`.
template <class E>
concept Embedder = requires(E& e, const typename E::Input& in, std::span<const Detection> d, Embeddings& out) {
  typename E::Input;
  e.embed(in, d, out);
};

/// No appearance model: every frame has no embeddings.
struct NoEmbedder {
  struct Input {};
  void embed(const Input& /*unused*/, std::span<const Detection> /*unused*/, Embeddings& out) const noexcept {
    out.clear();
  }
};

/// Embeddings looked up by the 0-based frame index (e.g. from a file written by a ReID network
/// run offline, tracking::read_embeddings). A frame without an entry has none. Copies share the table.
class EmbeddingTable {
 public:
  using Input = FrameIndex;
  EmbeddingTable() : frames_(std::make_shared<const std::map<FrameIndex, Embeddings>>()) {}
  explicit EmbeddingTable(std::map<FrameIndex, Embeddings> frames)
      : frames_(std::make_shared<const std::map<FrameIndex, Embeddings>>(std::move(frames))) {}
  /// @throws Error when the frame's row count differs from its number of detections.
  void embed(const FrameIndex& k, std::span<const Detection> d, Embeddings& out) const {
    const auto it = frames_->find(k);
    if (it == frames_->end()) return out.clear();
    if (it->second.rows() != d.size())
      throw make_error({"", 0, "embeddings"}, "frame " + std::to_string(k + 1) + " has " +
                                                  std::to_string(it->second.rows()) + " embeddings for " +
                                                  std::to_string(d.size()) + " detections");
    out = it->second;
  }
  [[nodiscard]] const std::map<FrameIndex, Embeddings>& frames() const noexcept { return *frames_; }

 private:
  std::shared_ptr<const std::map<FrameIndex, Embeddings>> frames_;
};

/// A tracker that also takes appearance: `update(dets, gmc_input, embedder_input)` (Deep OC-SORT,
/// TrackTrack). The pipeline feeds its embedder like its camera-motion policy.
template <class T>
concept AppearanceTracker = Tracker<T> &&
    requires(T& t, std::span<const Detection> d, const typename T::Input* in, const typename T::EmbedderInput* e) {
  typename T::EmbedderInput;
  { t.update(d, in, e) } -> std::convertible_to<std::span<const TrackOutput>>;
};

/// Scales `v` to unit length (unchanged when its norm is 0).
inline void normalize(std::span<float> v) noexcept {
  double n = 0;
  for (const float x : v) n += static_cast<double>(x) * x;
  if (n <= 0) return;
  const auto s = static_cast<float>(1.0 / std::sqrt(n));
  for (float& x : v) x *= s;
}

/// Cosine similarity of two vectors of equal length, in [-1, 1]; 0 when either is zero.
[[nodiscard]] inline double cosine_similarity(std::span<const float> a, std::span<const float> b) noexcept {
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    ab += static_cast<double>(a[i]) * b[i], aa += static_cast<double>(a[i]) * a[i],
        bb += static_cast<double>(b[i]) * b[i];
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

}  // namespace geotrack::tracking
