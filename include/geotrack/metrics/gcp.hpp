// SPDX-License-Identifier: MIT
/// @file Ground-control-point validation of a homography (paper §3.5.3, Table tab:ortho_error):
/// the reprojection error of GCP correspondences (frame pixel -> orthophoto pixel).
#pragma once

#include <cmath>
#include <filesystem>
#include <vector>

#include "geotrack/core/csv_table.hpp"
#include "geotrack/core/homography.hpp"

namespace geotrack::metrics {

/// One ground control point seen in both images (pixels).
struct Gcp {
  Vec2 frame_px;  ///< in the registered (source) image
  Vec2 ortho_px;  ///< in the orthophoto (destination) image
};

struct GcpError {
  Status status = Status::ok;  ///< empty_input without GCPs, degenerate when a GCP maps to infinity
  double mean_px = 0;          ///< mean Euclidean error (px)
  double sd_px = 0;            ///< population standard deviation (ddof 0, NumPy's default) (px)
  double max_px = 0;
  std::vector<double> errors_px;
};

/// || ortho - H(frame) || per GCP, with mean, sd and max.
[[nodiscard]] inline GcpError gcp_error(const Homography& ortho_from_frame, const std::vector<Gcp>& gcps) {
  GcpError e;
  if (gcps.empty()) {
    e.status = Status::empty_input;
    return e;
  }
  for (const auto& g : gcps) {
    const auto m = apply(ortho_from_frame, g.frame_px);
    if (!m) {
      e.status = Status::degenerate;
      return e;
    }
    e.errors_px.push_back((m.point - g.ortho_px).norm());
  }
  double s = 0;
  for (double v : e.errors_px) s += v, e.max_px = std::max(e.max_px, v);
  e.mean_px = s / static_cast<double>(e.errors_px.size());
  double ss = 0;
  for (double v : e.errors_px) ss += (v - e.mean_px) * (v - e.mean_px);
  e.sd_px = std::sqrt(ss / static_cast<double>(e.errors_px.size()));
  return e;
}

/// Reads GCPs from a CSV with the columns `frame_x, frame_y, ortho_x, ortho_y` (any order, more
/// columns allowed). @throws Error naming the file, line and column.
[[nodiscard]] inline std::vector<Gcp> read_gcps(const std::filesystem::path& path) {
  const io::CsvTable t(path);
  const auto fx = t.numbers("frame_x"), fy = t.numbers("frame_y"), ox = t.numbers("ortho_x"), oy = t.numbers("ortho_y");
  std::vector<Gcp> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(fx[i]) || !std::isfinite(fy[i]) || !std::isfinite(ox[i]) || !std::isfinite(oy[i]))
      throw make_error({t.file(), t.line_of(i), "frame_x"}, "GCP coordinates must be finite numbers");
    out.push_back({{fx[i], fy[i]}, {ox[i], oy[i]}});
  }
  return out;
}

}  // namespace geotrack::metrics
