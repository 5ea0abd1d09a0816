// SPDX-License-Identifier: MIT
/// @file Track stabilisation (paper §3.4, eqs. 4-5; stabilo): every box of
/// frame k is replaced by the axis-aligned box of its four corners mapped by H^{k->ref}.
#pragma once

#include <span>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/homography.hpp"

namespace geotrack::registration {

/// Stabilised boxes and how many could not be mapped (a corner at infinity: kept unchanged).
struct StabilizedBoxes {
  std::vector<Box> boxes;
  std::size_t num_degenerate = 0;
};

/// Maps every box by `ref_from_cur` (corners TL, TR, BR, BL, divided by z; centre = (min+max)/2,
/// size = max - min). A box whose corner maps to infinity is kept unchanged and counted.
[[nodiscard]] inline StabilizedBoxes stabilize_boxes(std::span<const Box> boxes, const Homography& ref_from_cur) {
  StabilizedBoxes out;
  out.boxes.reserve(boxes.size());
  for (const Box& b : boxes) {
    const MappedBox m = map_box(ref_from_cur, b);
    if (m) {
      out.boxes.push_back(m.box);
    } else {
      out.boxes.push_back(b);
      ++out.num_degenerate;
    }
  }
  return out;
}

}  // namespace geotrack::registration
