// SPDX-License-Identifier: MIT
/// @file Camera-motion compensation policies without OpenCV: `NoGmc`, `ExternalWarps` (2x3 warps
/// per frame, e.g. from a file) and `RegistrarGmc` (the frame-to-frame warp derived from the
/// stabilisation homographies, so one registration serves tracking and stabilisation). The
/// reference's sparse optical flow is `SparseOptFlowGmc` in sparse_gmc.hpp (OpenCV).
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstddef>
#include <map>
#include <utility>

#include "geotrack/core/archive.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/tracking/concepts.hpp"
#include "geotrack/tracking/types.hpp"

namespace geotrack::tracking {

/// No compensation: identity every frame. Input is unused (pass nullptr to the tracker).
struct NoGmc {
  struct Input {};
  [[nodiscard]] Affine2 estimate(const Input& /*unused*/) const noexcept { return identity_warp(); }
  void reset() noexcept {}
};

/// Externally supplied warps, looked up by the 0-based video frame index (the Input). A frame
/// without a warp gets the identity. As in the reference, the warp of frame k is applied as given
/// when frame k is processed, even after a skipped (empty) frame.
class ExternalWarps {
 public:
  using Input = FrameIndex;
  ExternalWarps() = default;
  explicit ExternalWarps(std::map<FrameIndex, Affine2> warps) : warps_(std::move(warps)) {}
  [[nodiscard]] Affine2 estimate(const FrameIndex& k) const {
    const auto it = warps_.find(k);
    return it == warps_.end() ? identity_warp() : it->second;
  }
  void reset() noexcept {}
  [[nodiscard]] const std::map<FrameIndex, Affine2>& warps() const noexcept { return warps_; }

 private:
  std::map<FrameIndex, Affine2> warps_;
};

/// The affine part of a homography (normalised so that H(2,2) = 1, perspective row dropped);
/// identity when H is not finite or H(2,2) ~ 0.
[[nodiscard]] inline Affine2 affine_part(const Homography& H) noexcept {
  if (!H.allFinite() || std::abs(H(2, 2)) < 1e-12) return identity_warp();
  const Homography n = H / H(2, 2);
  return n.topRows<2>();
}

/// Camera motion from the stabilisation: given each processed frame's `ref_from_cur` homography
/// (the registrar's output, H_{k->ref}), the warp previous processed frame -> this frame is
/// cur_from_prev = (ref_from_cur)^-1 * ref_from_prev, whose affine part is returned. The first
/// frame, or a frame whose homography is not finite or singular, gives the identity; an invalid
/// homography leaves the previous one in place, so the next valid frame warps across the gap.
class RegistrarGmc {
 public:
  using Input = Homography;  ///< ref_from_cur of the frame being processed
  // A deferred template (any call deduces it) so that a translation unit that does not call it
  // does not instantiate Eigen's 3x3 inverse and product (compile cost).
  template <class H = Homography>
  [[nodiscard]] Affine2 estimate(const H& ref_from_cur) {
    if (!ref_from_cur.allFinite() || std::abs(ref_from_cur.determinant()) < 1e-12) return identity_warp();
    Affine2 out = identity_warp();
    if (has_prev_) {
      const Homography cur_from_prev = ref_from_cur.inverse() * ref_from_prev_;
      out = affine_part(cur_from_prev);
    }
    ref_from_prev_ = ref_from_cur, has_prev_ = true;
    return out;
  }
  void reset() noexcept { has_prev_ = false; }
  /// Checkpoints (BasicTracker::save_state): the previous frame's homography.
  void save_state(ArchiveWriter& a) const {
    a.section("registrar gmc");
    a.put_bool(has_prev_);
    for (int i = 0; i < 9; ++i) a.put(ref_from_prev_.data()[i]);
  }
  void load_state(ArchiveReader& a) {
    a.section("registrar gmc");
    has_prev_ = a.get_bool("registrar_gmc.has_prev");
    for (int i = 0; i < 9; ++i) ref_from_prev_.data()[i] = a.get<double>("registrar_gmc.ref_from_prev");
  }

 private:
  Homography ref_from_prev_ = Homography::Identity();
  bool has_prev_ = false;
};

}  // namespace geotrack::tracking
