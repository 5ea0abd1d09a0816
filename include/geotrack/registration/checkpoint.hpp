// SPDX-License-Identifier: MIT
/// @file Checkpoints of the stabilisation: the cached reference frame (its keypoints and
/// descriptors, exactly as computed) and the failure policy's last good homography, written to and
/// read from a geotrack archive, so a resumed run registers against the very same reference.
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>

#include "geotrack/core/archive.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/registration/reference_frame.hpp"
#include "geotrack/registration/report.hpp"

namespace geotrack::registration {

/// Writes a reference frame (may be null: no reference yet).
inline void save_reference(ArchiveWriter& a, const SharedReference& ref) {
  a.section("reference frame");
  a.put_bool(static_cast<bool>(ref));
  if (!ref) return;
  a.put<std::int32_t>(ref->size.width), a.put<std::int32_t>(ref->size.height);
  a.put<std::int32_t>(ref->max_features), a.put(ref->downsample);
  a.put<std::uint8_t>(ref->features.kind == features::DescriptorKind::binary ? 0 : 1);
  const auto& kps = ref->features.keypoints;
  a.put<std::uint64_t>(kps.size());
  for (const cv::KeyPoint& k : kps) {
    a.put(k.pt.x), a.put(k.pt.y), a.put(k.size), a.put(k.angle), a.put(k.response);
    a.put<std::int32_t>(k.octave), a.put<std::int32_t>(k.class_id);
  }
  const cv::Mat d =
      ref->features.descriptors.isContinuous() ? ref->features.descriptors : ref->features.descriptors.clone();
  a.put<std::int32_t>(d.rows), a.put<std::int32_t>(d.cols), a.put<std::int32_t>(d.type());
  a.put_bytes({d.data, d.total() * d.elemSize()});
}

/// Reads what save_reference wrote. @throws Error for a truncated or inconsistent archive.
[[nodiscard]] inline SharedReference load_reference(ArchiveReader& a) {
  a.section("reference frame");
  if (!a.get_bool("reference.present")) return nullptr;
  auto ref = std::make_shared<ReferenceFrame>();
  ref->size.width = a.get<std::int32_t>("reference.width");
  ref->size.height = a.get<std::int32_t>("reference.height");
  ref->max_features = a.get<std::int32_t>("reference.max_features");
  ref->downsample = a.get<double>("reference.downsample");
  const auto kind = a.get<std::uint8_t>("reference.kind");
  if (kind > 1) throw a.fail("reference.kind", "not a descriptor kind (corrupt checkpoint)", std::to_string(kind));
  ref->features.kind = kind == 0 ? features::DescriptorKind::binary : features::DescriptorKind::floating;
  const auto n = a.get<std::uint64_t>("reference.keypoints");
  if (n > 50'000'000)
    throw a.fail("reference.keypoints", "implausible keypoint count (corrupt checkpoint)", std::to_string(n));
  ref->features.keypoints.resize(static_cast<std::size_t>(n));
  for (cv::KeyPoint& k : ref->features.keypoints) {
    k.pt.x = a.get<float>("keypoint.x"), k.pt.y = a.get<float>("keypoint.y");
    k.size = a.get<float>("keypoint.size"), k.angle = a.get<float>("keypoint.angle");
    k.response = a.get<float>("keypoint.response");
    k.octave = a.get<std::int32_t>("keypoint.octave"), k.class_id = a.get<std::int32_t>("keypoint.class_id");
  }
  const auto rows = a.get<std::int32_t>("descriptors.rows"), cols = a.get<std::int32_t>("descriptors.cols");
  const auto type = a.get<std::int32_t>("descriptors.type");
  const auto bytes = a.get_bytes("descriptors.data");
  if (rows < 0 || cols < 0 || (rows > 0 && type != CV_8UC1 && type != CV_32FC1))
    throw a.fail("descriptors", "descriptor matrix of an unknown type (corrupt checkpoint)", std::to_string(type));
  if (rows > 0) {
    cv::Mat d(rows, cols, type);
    if (bytes.size() != d.total() * d.elemSize() || static_cast<std::size_t>(rows) != ref->features.keypoints.size())
      throw a.fail("descriptors", "descriptor matrix does not match the keypoints (corrupt checkpoint)");
    std::memcpy(d.data, bytes.data(), bytes.size());
    ref->features.descriptors = d;
  }
  return ref;
}

/// Writes the failure policy's state.
inline void save_failure_policy(ArchiveWriter& a, const FailurePolicy& f) {
  a.section("failure policy");
  a.put_bool(f.last_good().has_value());
  if (f.last_good())
    for (int i = 0; i < 9; ++i) a.put(f.last_good()->data()[i]);
}

/// Reads what save_failure_policy wrote.
[[nodiscard]] inline FailurePolicy load_failure_policy(ArchiveReader& a) {
  a.section("failure policy");
  FailurePolicy f;
  if (a.get_bool("failure_policy.has_last_good")) {
    Homography H;
    for (int i = 0; i < 9; ++i) H.data()[i] = a.get<double>("failure_policy.last_good");
    f.restore(H);
  }
  return f;
}

}  // namespace geotrack::registration
