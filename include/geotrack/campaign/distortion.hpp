// SPDX-License-Identifier: MIT
/// @file The campaign's random distortions (paper §3.4.3, stabilo-optimize): a random
/// homography T * R * S * P and photometric changes (brightness, saturation, blur, fog), drawn in
/// the reference's order from a seeded geotrack::Rng, applied bit-for-bit as the reference does,
/// and the distorted image's vehicle boxes (axis-aligned, clipped).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/campaign/photometric.hpp"
#include "geotrack/campaign/warp_grey.hpp"
#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/homography.hpp"
#include "geotrack/core/rng.hpp"

namespace geotrack::campaign {

/// Ranges of the random distortions; defaults are the paper's (reference §4). Every uniform range
/// is drawn as `U(lo, hi)` with NumPy's legacy generator.
struct DistortionOptions {
  double translation_frac = 0.1;  ///< tx ~ U(-f W, f W), ty ~ U(-f H, f H) (fraction of the size)
  double max_angle_deg = 15.0;    ///< angle ~ U(-a, a) degrees, about the image centre
  double scale_min = 0.95;        ///< scale ~ U(min, max), about the origin
  double scale_max = 1.05;
  double max_perspective = 5e-5;  ///< p1, p2 ~ U(-p, p) (1/px), bottom row [p1, p2, 1]
  double brightness_min = 0.75;   ///< alpha ~ U(min, max), `convertScaleAbs(img, alpha)`
  double brightness_max = 1.25;
  double saturation_min = 0.95;  ///< HSV S channel factor ~ U(min, max)
  double saturation_max = 1.05;
  int blur_draw_max = 5;  ///< b = randint(0, max); Gaussian kernel 2 * (b / 2) + 1 px
  double fog_max = 0.1;   ///< a ~ U(0, max): `addWeighted(img, 1 - a, white, a)`
};

/// @throws Error naming the field when a range is empty, inverted or not finite.
inline void validate(const DistortionOptions& o) {
  auto check = [](bool ok, const char* field, double v) {
    if (!ok) throw make_error({"", 0, field}, "invalid distortion range", value_text(v));
  };
  check(std::isfinite(o.translation_frac) && o.translation_frac >= 0, "translation_frac", o.translation_frac);
  check(std::isfinite(o.max_angle_deg) && o.max_angle_deg >= 0, "max_angle_deg", o.max_angle_deg);
  check(std::isfinite(o.scale_min) && o.scale_min > 0 && o.scale_max >= o.scale_min, "scale_min", o.scale_min);
  check(std::isfinite(o.max_perspective) && o.max_perspective >= 0, "max_perspective", o.max_perspective);
  check(std::isfinite(o.brightness_min) && o.brightness_min >= 0 && o.brightness_max >= o.brightness_min,
        "brightness_min", o.brightness_min);
  check(std::isfinite(o.saturation_min) && o.saturation_min >= 0 && o.saturation_max >= o.saturation_min,
        "saturation_min", o.saturation_min);
  check(o.blur_draw_max >= 1, "blur_draw_max", o.blur_draw_max);
  check(std::isfinite(o.fog_max) && o.fog_max >= 0 && o.fog_max <= 1, "fog_max", o.fog_max);
}

/// One trial's random draws, in the order they are drawn.
struct DistortionDraw {
  double tx = 0, ty = 0;  ///< translation (px)
  double angle_deg = 0;   ///< rotation about the image centre (degrees, OpenCV sign)
  double scale = 1;       ///< isotropic scale about the origin
  double p1 = 0, p2 = 0;  ///< perspective terms (1/px)
  double brightness = 1;  ///< convertScaleAbs alpha
  double saturation = 1;  ///< S channel factor
  int blur_draw = 0;      ///< randint(0, blur_draw_max)
  double fog = 0;         ///< fog weight in [0, fog_max)
  /// Gaussian kernel size: 2 * (b // 2) + 1 (1 = no blur).
  [[nodiscard]] int blur_kernel() const noexcept { return 2 * (blur_draw / 2) + 1; }
};

/// Draws the geometric half of a trial (tx, ty, angle, scale, p1, p2, in the reference order);
/// the photometric fields keep their identity values. For callers that need random warps only.
[[nodiscard]] inline DistortionDraw draw_geometry(Rng& rng, int image_w, int image_h, const DistortionOptions& o = {}) {
  DistortionDraw d;
  const double fx = o.translation_frac * image_w, fy = o.translation_frac * image_h;
  d.tx = rng.uniform(-fx, fx);
  d.ty = rng.uniform(-fy, fy);
  d.angle_deg = rng.uniform(-o.max_angle_deg, o.max_angle_deg);
  d.scale = rng.uniform(o.scale_min, o.scale_max);
  d.p1 = rng.uniform(-o.max_perspective, o.max_perspective);
  d.p2 = rng.uniform(-o.max_perspective, o.max_perspective);
  return d;
}

/// Draws one trial for an image of `image_w` x `image_h` px, in the reference order:
/// tx, ty, angle, scale, p1, p2, brightness, saturation, blur, fog.
[[nodiscard]] inline DistortionDraw draw_distortion(Rng& rng, int image_w, int image_h,
                                                    const DistortionOptions& o = {}) {
  DistortionDraw d = draw_geometry(rng, image_w, image_h, o);
  d.brightness = rng.uniform(o.brightness_min, o.brightness_max);
  d.saturation = rng.uniform(o.saturation_min, o.saturation_max);
  d.blur_draw = static_cast<int>(rng.randint(0, o.blur_draw_max));
  d.fog = rng.uniform(0.0, o.fog_max);
  return d;
}

/// The true homography H = T * R * S * P (distorted_from_original), products left to right.
[[nodiscard]] inline Homography true_homography(const DistortionDraw& d, int image_w, int image_h) {
  Homography t = Homography::Identity(), r = Homography::Identity(), s = Homography::Identity(),
             p = Homography::Identity();
  t(0, 2) = d.tx;
  t(1, 2) = d.ty;
  // cv::getRotationMatrix2D((W/2, H/2), angle, 1), extended to 3x3.
  const cv::Mat r23 = cv::getRotationMatrix2D(
      cv::Point2f(static_cast<float>(image_w / 2.0), static_cast<float>(image_h / 2.0)), d.angle_deg, 1.0);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = r23.at<double>(i, j);
  s(0, 0) = d.scale;
  s(1, 1) = d.scale;
  p(2, 0) = d.p1;
  p(2, 1) = d.p2;
  const Homography tr = t * r;
  const Homography trs = tr * s;
  return trs * p;
}

/// The photometric half of a draw.
[[nodiscard]] inline PhotometricChange photometric_change(const DistortionDraw& d) noexcept {
  return {.brightness = d.brightness, .saturation = d.saturation, .blur_kernel = d.blur_kernel(), .fog = d.fog};
}

/// Brightness, saturation, blur and fog of a draw into `out` with the caller's scratch
/// (campaign/photometric.hpp: strips, byte-identical to the reference chain).
/// @throws Error when the image is not 8-bit 3-channel.
[[nodiscard]] inline PhotometricStatus apply_photometric_into(const cv::Mat& bgr, const DistortionDraw& d, cv::Mat& out,
                                                              PhotometricScratch& scratch) {
  return apply_photometric_into(bgr, photometric_change(d), out, scratch);
}

/// Brightness, saturation, blur and fog applied to a BGR uint8 image, in the reference order
/// (brightness: `convertScaleAbs`, rounding; saturation: S * factor in double, clipped to [0, 255]
/// and truncated; blur: GaussianBlur(k x k, sigma 0); fog: addWeighted with an all-255 image),
/// byte-identical to `detail::apply_photometric_reference`, computed in strips with a scratch per
/// thread.
/// @throws Error when the image is not 8-bit 3-channel.
[[nodiscard]] inline cv::Mat apply_photometric(const cv::Mat& bgr, const DistortionDraw& d) {
  thread_local PhotometricScratch scratch;
  cv::Mat out;
  (void)apply_photometric_into(bgr, d, out, scratch);
  return out;
}

/// `warpPerspective` with its defaults (bilinear, constant black border), output of the same size.
[[nodiscard]] inline cv::Mat warp_image(const cv::Mat& img, const Homography& distorted_from_original) {
  cv::Mat h(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h.at<double>(i, j) = distorted_from_original(i, j);
  cv::Mat out;
  cv::warpPerspective(img, out, h, img.size());
  return out;
}

/// The whole distortion of one trial: photometric changes, then the warp by the true homography.
[[nodiscard]] inline cv::Mat distort_image(const cv::Mat& bgr, const DistortionDraw& d) {
  return warp_image(apply_photometric(bgr, d), true_homography(d, bgr.cols, bgr.rows));
}

/// What a trial gives the registrars.
enum class TrialImage : std::uint8_t {
  colour,  ///< the distorted BGR image (`distort_image`)
  /// its grey conversion, made with the warp in one pass (`warp_perspective_grey`): the bytes of
  /// `cvtColor(distort_image(...), COLOR_BGR2GRAY)`, about half the cost. Registrars that convert
  /// a frame to grey first (all of geotrack's: registration::Registrar, FastRegistrar) estimate
  /// exactly what they estimate from the colour image.
  grey,
};

[[nodiscard]] constexpr std::string_view to_string(TrialImage t) noexcept {
  return t == TrialImage::grey ? "grey" : "colour";
}

/// Buffers of one thread's trials, reused from trial to trial (no 4K allocation in the steady state).
struct TrialScratch {
  PhotometricScratch photometric;
  WarpGreyScratch warp;
  cv::Mat distorted;  ///< the photometric change, before the warp
  cv::Mat image;      ///< the trial image (colour or grey)
};

/// The trial image of draw `d` of scene `bgr`, in `s.image` (valid until the next call with `s`).
/// @throws Error when the image is not 8-bit 3-channel.
inline const cv::Mat& make_trial_image(const cv::Mat& bgr, const DistortionDraw& d, TrialImage kind, TrialScratch& s) {
  (void)apply_photometric_into(bgr, d, s.distorted, s.photometric);
  const Homography h = true_homography(d, bgr.cols, bgr.rows);
  if (kind == TrialImage::grey)
    warp_perspective_grey(s.distorted, h, s.image, s.warp);
  else
    s.image = warp_image(s.distorted, h);
  return s.image;
}

/// The distorted image's boxes: the four corners of each box mapped by H
/// (`cv::perspectiveTransform`, float64), the axis-aligned box of them, then centre and size
/// clipped *independently* to [0, W] and [0, H] (reference §4). A box that maps to infinity keeps
/// the clipped values of whatever OpenCV returns (the reference does the same).
[[nodiscard]] inline std::vector<Box> warp_boxes(std::span<const Box> boxes, const Homography& distorted_from_original,
                                                 int image_w, int image_h) {
  std::vector<cv::Point2d> pts;
  pts.reserve(boxes.size() * 4);
  for (const Box& b : boxes)
    for (const auto& c : corners(b)) pts.emplace_back(c[0], c[1]);
  std::vector<Box> out;
  out.reserve(boxes.size());
  if (pts.empty()) return out;
  cv::Matx33d h;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h(i, j) = distorted_from_original(i, j);
  std::vector<cv::Point2d> mapped;
  cv::perspectiveTransform(pts, mapped, h);
  const double W = image_w, H = image_h;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    double x0 = mapped[4 * i].x, x1 = x0, y0 = mapped[4 * i].y, y1 = y0;
    for (std::size_t k = 1; k < 4; ++k) {
      x0 = std::min(x0, mapped[4 * i + k].x);
      x1 = std::max(x1, mapped[4 * i + k].x);
      y0 = std::min(y0, mapped[4 * i + k].y);
      y1 = std::max(y1, mapped[4 * i + k].y);
    }
    out.push_back({std::clamp((x0 + x1) / 2, 0.0, W), std::clamp((y0 + y1) / 2, 0.0, H), std::clamp(x1 - x0, 0.0, W),
                   std::clamp(y1 - y0, 0.0, H)});
  }
  return out;
}

}  // namespace geotrack::campaign
