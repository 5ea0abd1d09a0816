// SPDX-License-Identifier: MIT
/// @file Renders the frames of a flight plan: sprites rotated to their heading and alpha-composited
/// (no shadows) on the background at the output scale, then the whole scene warped with the
/// frame's true homography; optional photometric drift.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

#include "geotrack/core/rng.hpp"
#include "geotrack/sim/flight.hpp"

namespace geotrack::sim {

/// Photometric changes: a slow random walk of brightness (gain) and contrast; off by default.
struct PhotometricOptions {
  double gain_sd = 0;        ///< sd of the gain around 1 (e.g. 0.04), default 0 = off
  double offset_sd = 0;      ///< sd of an additive offset (grey levels, e.g. 4), default 0 = off
  double correlation_s = 8;  ///< correlation time (s), default 8
};

/// Renders frame after frame; holds the background at the output scale.
class Renderer {
 public:
  Renderer(const Scene& scene, const FlightPlan& plan, PhotometricOptions photo = {})
      : scene_(scene), plan_(plan), photo_(photo), rng_(plan.options.seed * 2654435761u + 11u) {
    rc_ = static_cast<double>(plan.options.frame_w) / scene.background.cols * plan.options.drone.view_zoom;
    rc_ = std::min(rc_, 1.0);
    if (rc_ < 1.0)
      cv::resize(scene.background, clean_, cv::Size(), rc_, rc_, cv::INTER_AREA);
    else
      clean_ = scene.background.clone();
    canvas_ = clean_.clone();
    Homography scene_from_canvas = Homography::Identity();
    scene_from_canvas(0, 0) = scene_from_canvas(1, 1) = 1 / rc_;
    scene_from_canvas(0, 2) = scene_from_canvas(1, 2) = 0.5 / rc_ - 0.5;
    scene_from_canvas_ = scene_from_canvas;
    rho_ = std::exp(-1.0 / (plan.options.fps * photo.correlation_s));
  }

  /// The frame k (BGR, frame size). Frames must be rendered in increasing k for the photometric walk.
  [[nodiscard]] cv::Mat render(std::size_t k) {
    std::vector<cv::Rect> dirty;
    const double gsd = plan_.options.traffic.gsd_m_per_px;
    for (const auto& r : plan_.frames[k]) composite(r, gsd, dirty);  // every vehicle touching the frame
    const Homography h = plan_.frame_from_scene[k] * scene_from_canvas_;
    cv::Mat hm(3, 3, CV_64F);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) hm.at<double>(i, j) = h(i, j);
    cv::Mat frame;
    cv::warpPerspective(canvas_, frame, hm, cv::Size(plan_.options.frame_w, plan_.options.frame_h), cv::INTER_LINEAR,
                        cv::BORDER_REFLECT_101);
    for (const auto& d : dirty) clean_(d).copyTo(canvas_(d));
    if (photo_.gain_sd > 0 || photo_.offset_sd > 0) {
      const double q = std::sqrt(1 - rho_ * rho_);
      if (k == 0)
        gain_ = photo_.gain_sd * rng_.standard_normal(), offset_ = photo_.offset_sd * rng_.standard_normal();
      else
        gain_ = rho_ * gain_ + photo_.gain_sd * q * rng_.standard_normal(),
        offset_ = rho_ * offset_ + photo_.offset_sd * q * rng_.standard_normal();
      frame.convertTo(frame, -1, 1 + gain_, offset_);
    }
    return frame;
  }

  /// Canvas pixels per scene pixel (1 at 4K, smaller for small frames).
  [[nodiscard]] double canvas_scale() const noexcept { return rc_; }

 private:
  void composite(const TruthRow& r, double gsd, std::vector<cv::Rect>& dirty) {
    const Sprite& s = scene_.sprites[static_cast<std::size_t>(r.class_id)][static_cast<std::size_t>(r.sprite)];
    (void)gsd;
    // sprite px q -> scene p = c + R (q - q0) -> canvas = (p + 0.5) rc - 0.5
    const double ca = std::cos(r.heading_rad), sa = std::sin(r.heading_rad);
    const double qx = (s.bgr.cols - 1) / 2.0, qy = (s.bgr.rows - 1) / 2.0;
    const double m00 = rc_ * ca, m01 = -rc_ * sa, m10 = rc_ * sa, m11 = rc_ * ca;
    const double cx = (r.scene_px.x() + 0.5) * rc_ - 0.5, cy = (r.scene_px.y() + 0.5) * rc_ - 0.5;
    const double tx = cx - (m00 * qx + m01 * qy), ty = cy - (m10 * qx + m11 * qy);
    const double half = 0.5 * rc_ * std::hypot(s.bgr.cols, s.bgr.rows) + 2;
    cv::Rect roi(static_cast<int>(std::floor(cx - half)), static_cast<int>(std::floor(cy - half)),
                 static_cast<int>(std::ceil(2 * half)) + 1, static_cast<int>(std::ceil(2 * half)) + 1);
    roi &= cv::Rect(0, 0, canvas_.cols, canvas_.rows);
    if (roi.empty()) return;
    cv::Mat m = (cv::Mat_<double>(2, 3) << m00, m01, tx - roi.x, m10, m11, ty - roi.y);
    cv::Mat patch, alpha;
    cv::warpAffine(s.bgr, patch, m, roi.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::warpAffine(s.alpha, alpha, m, roi.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::Mat dst = canvas_(roi);
    for (int y = 0; y < roi.height; ++y) {
      const float* a = alpha.ptr<float>(y);
      const cv::Vec3b* p = patch.ptr<cv::Vec3b>(y);
      cv::Vec3b* d = dst.ptr<cv::Vec3b>(y);
      for (int x = 0; x < roi.width; ++x) {
        const float w = a[x];
        if (w <= 0.002f) continue;
        for (int c = 0; c < 3; ++c) d[x][c] = cv::saturate_cast<uchar>(w * p[x][c] + (1 - w) * d[x][c]);
      }
    }
    dirty.push_back(roi);
  }

  const Scene& scene_;
  const FlightPlan& plan_;
  PhotometricOptions photo_;
  Rng rng_;
  double rc_ = 1, rho_ = 0, gain_ = 0, offset_ = 0;
  cv::Mat clean_, canvas_;
  Homography scene_from_canvas_ = Homography::Identity();
};

}  // namespace geotrack::sim
