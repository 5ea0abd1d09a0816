// SPDX-License-Identifier: MIT
/// @file The visibility test (paper Appendix A, eq. visibility_filter): a box is fully visible
/// when it lies more than `margin_px` inside the frame, pixel coordinates running 0 .. W-1.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack::traffic {

/// Frame size and margin of the visibility test.
struct VisibilityOptions {
  double frame_width_px = 3840;   ///< W (px), > 0
  double frame_height_px = 2160;  ///< H (px), > 0
  double margin_px = 4;           ///< epsilon (px), >= 0 (reference: eps = visibility_margin = 4)
};
inline void validate(const VisibilityOptions& o) {
  if (!(o.frame_width_px > 0)) throw make_error({"", 0, "frame_width_px"}, "must be > 0", value_text(o.frame_width_px));
  if (!(o.frame_height_px > 0))
    throw make_error({"", 0, "frame_height_px"}, "must be > 0", value_text(o.frame_height_px));
  if (!(o.margin_px >= 0)) throw make_error({"", 0, "margin_px"}, "must be >= 0", value_text(o.margin_px));
}

/// x - w/2 > eps, x + w/2 < W - (eps + 1), likewise for y (box centre x, y and size w, h in px).
/// NaN boxes are not visible.
[[nodiscard]] inline bool is_visible(double x, double y, double w, double h, const VisibilityOptions& o) noexcept {
  return x - w / 2 > o.margin_px && x + w / 2 < o.frame_width_px - o.margin_px - 1 && y - h / 2 > o.margin_px &&
         y + h / 2 < o.frame_height_px - o.margin_px - 1;
}

/// The visibility flag of every row (1 visible, 0 not). Spans must have equal sizes.
[[nodiscard]] inline std::vector<std::uint8_t> visibility(std::span<const double> x, std::span<const double> y,
                                                          std::span<const double> w, std::span<const double> h,
                                                          const VisibilityOptions& o) {
  GEOTRACK_ASSERT(x.size() == y.size() && x.size() == w.size() && x.size() == h.size(), "column sizes differ");
  std::vector<std::uint8_t> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) out[i] = is_visible(x[i], y[i], w[i], h[i], o) ? 1 : 0;
  return out;
}

}  // namespace geotrack::traffic
