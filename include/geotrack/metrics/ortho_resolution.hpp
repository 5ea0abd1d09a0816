// SPDX-License-Identifier: MIT
/// @file The cut-out resolution table (paper §3.5.3, Table tab:ortho_error): a georegistration
/// evaluated against ground control points at several cut-out widths (an evaluation, so it sits in
/// metrics/, above registration/).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/metrics/gcp.hpp"
#include "geotrack/registration/georegistration.hpp"

namespace geotrack::metrics {

/// One row of the cut-out resolution table (paper §3.5.3, Table tab:ortho_error).
struct ResolutionRow {
  int width_px = 0;                            ///< cut-out width the destination was resized to
  registration::GeoregistrationReport report;  ///< registration to the resized cut-out
  GcpError gcp;                                ///< GCP error in full-resolution cut-out pixels
};

/// Registers `src` to `dst` resized to each width (aspect kept, INTER_AREA when shrinking, linear
/// when enlarging), maps the estimate back to full-resolution `dst` pixels and measures the GCPs
/// (given in `src` and full-resolution `dst` pixels).
template <class G>
[[nodiscard]] std::vector<ResolutionRow> resolution_table(G& registrar, const cv::Mat& src, const cv::Mat& dst,
                                                          const std::vector<Gcp>& gcps,
                                                          const std::vector<int>& widths) {
  std::vector<ResolutionRow> rows;
  for (int w : widths) {
    if (w <= 0) throw make_error({"", 0, "resolution"}, "cut-out width must be > 0", value_text(w));
    const double s = static_cast<double>(w) / dst.cols;
    cv::Mat small;
    cv::resize(dst, small, cv::Size(w, std::max(1, static_cast<int>(std::lround(dst.rows * s)))), 0, 0,
               s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    ResolutionRow row{w, registrar.register_pair(src, small), {}};
    const double sx = static_cast<double>(dst.cols) / small.cols, sy = static_cast<double>(dst.rows) / small.rows;
    const Homography full_from_small = Eigen::Vector3d(sx, sy, 1).asDiagonal();
    row.gcp =
        row.report.ok() ? gcp_error(full_from_small * row.report.dst_from_src, gcps) : GcpError{row.report.status};
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace geotrack::metrics
