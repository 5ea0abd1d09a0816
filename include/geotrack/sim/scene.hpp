// SPDX-License-Identifier: MIT
/// @file The scene of a synthetic flight: a real top-down Songdo frame with its annotated vehicles
/// removed by push-pull inpainting (the background / orthophoto) and the vehicle sprites cut from its boxes.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <filesystem>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/io/yolo.hpp"

namespace geotrack::sim {

/// Number of Songdo classes (0 car, 1 bus, 2 truck, 3 motorcycle).
inline constexpr int kNumClasses = 4;

/// A vehicle appearance cut from an annotated box: BGR image with its length along +x, an alpha
/// mask (CV_32F in [0, 1]) with feathered, rounded corners, and its size in scene pixels.
struct Sprite {
  cv::Mat bgr;    ///< CV_8UC3, cols = length_px, rows = width_px
  cv::Mat alpha;  ///< CV_32FC1, same size
  ClassId class_id = 0;
  double length_px = 0;  ///< along the heading (scene px)
  double width_px = 0;   ///< across the heading (scene px)
  int source_box = 0;    ///< index of the annotated box it came from
};

/// The scene: original image, background with vehicles removed, sprites grouped by class.
struct Scene {
  cv::Mat image;       ///< original scene (BGR)
  cv::Mat background;  ///< vehicles removed (BGR), same size
  Detections boxes;    ///< annotated boxes in scene pixels
  std::array<std::vector<Sprite>, kNumClasses> sprites;
};

/// How the scene is prepared.
struct SceneOptions {
  double mask_enlarge = 0.35;  ///< inpainting mask = annotated box grown by this ratio (+35 %)
  int mask_dilate_px = 6;      ///< extra dilation of the mask (scene px), default 6
  int inpaint_downscale = 2;   ///< inpaint at 1/this resolution and upsample the filled pixels, default 2
  int border_margin_px = 3;    ///< boxes closer than this to the image border give no sprite
  double feather_px = 1.2;     ///< sprite alpha edge softness (Gaussian sigma, px)
};

inline void validate(const SceneOptions& o) {
  if (!(o.mask_enlarge >= 0 && o.mask_enlarge < 3))
    throw make_error({"", 0, "mask_enlarge"}, "must be in [0, 3)", value_text(o.mask_enlarge));
  if (o.inpaint_downscale < 1 || o.inpaint_downscale > 8)
    throw make_error({"", 0, "inpaint_downscale"}, "must be in [1, 8]", value_text(o.inpaint_downscale));
}

namespace detail {

/// Rounded-rectangle alpha, feathered by a Gaussian, inset by half a pixel.
inline cv::Mat rounded_alpha(int cols, int rows, double feather_px) {
  cv::Mat m(rows, cols, CV_32F, cv::Scalar(0));
  const int r = std::max(1, static_cast<int>(std::lround(0.22 * std::min(cols, rows))));
  const int in = 1;
  cv::rectangle(m, cv::Point(in + r, in), cv::Point(cols - 1 - in - r, rows - 1 - in), cv::Scalar(1), cv::FILLED);
  cv::rectangle(m, cv::Point(in, in + r), cv::Point(cols - 1 - in, rows - 1 - in - r), cv::Scalar(1), cv::FILLED);
  for (const cv::Point c : {cv::Point(in + r, in + r), cv::Point(cols - 1 - in - r, in + r),
                            cv::Point(in + r, rows - 1 - in - r), cv::Point(cols - 1 - in - r, rows - 1 - in - r)})
    cv::circle(m, c, r, cv::Scalar(1), cv::FILLED, cv::LINE_AA);
  if (feather_px > 0) cv::GaussianBlur(m, m, cv::Size(0, 0), feather_px);
  return m;
}

}  // namespace detail

/// Fills the pixels where `mask` != 0 by push-pull interpolation (a normalised-convolution
/// Gaussian pyramid: averages of the valid pixels pushed down, then pulled back up into the holes).
/// Smooth, seam-free and fast at 4K; used instead of cv::inpaint, whose module (photo) is not
/// among the toolkit's OpenCV components.
[[nodiscard]] inline cv::Mat push_pull_fill(const cv::Mat& image, const cv::Mat& mask) {
  GEOTRACK_ASSERT(image.type() == CV_8UC3 && mask.type() == CV_8U && image.size() == mask.size(),
                  "BGR image and 8-bit mask");
  cv::Mat f, valid;
  image.convertTo(f, CV_32FC3);
  cv::compare(mask, 0, valid, cv::CMP_EQ);
  valid.convertTo(valid, CV_32F, 1.0 / 255);
  std::vector<cv::Mat> I{}, W{};
  cv::Mat v3;
  cv::merge(std::vector<cv::Mat>{valid, valid, valid}, v3);
  I.push_back(f.mul(v3));
  W.push_back(v3);
  while (std::min(I.back().cols, I.back().rows) > 8) {
    cv::Mat i2, w2;
    cv::pyrDown(I.back(), i2);
    cv::pyrDown(W.back(), w2);
    I.push_back(i2);
    W.push_back(w2);
  }
  cv::Mat c;
  cv::divide(I.back(), cv::max(W.back(), 1e-6), c);
  for (std::size_t l = I.size() - 1; l-- > 0;) {
    cv::Mat up;
    cv::pyrUp(c, up, I[l].size());
    cv::Mat wl = cv::min(W[l], 1.0);
    cv::Mat one_minus;
    cv::subtract(cv::Scalar::all(1.0), wl, one_minus);
    // normalised value of the level where it has support, the coarser estimate where it has none
    cv::Mat norm;
    cv::divide(I[l], cv::max(wl, 1e-6), norm);
    c = norm.mul(wl) + up.mul(one_minus);
  }
  cv::Mat out;
  c.convertTo(out, CV_8UC3);
  image.copyTo(out, mask == 0);
  return out;
}

/// Removes the annotated vehicles from `image`: push-pull fill over enlarged box masks at
/// 1 / `inpaint_downscale` resolution, upsampled into the masked pixels with a feathered seam.
[[nodiscard]] inline cv::Mat remove_vehicles(const cv::Mat& image, const Detections& boxes,
                                             const SceneOptions& o = {}) {
  validate(o);
  cv::Mat mask(image.size(), CV_8U, cv::Scalar(0));
  for (const auto& d : boxes) {
    const BoxXyxy b = d.box.enlarged(o.mask_enlarge).clipped(image.cols, image.rows).xyxy();
    cv::rectangle(mask, cv::Point(static_cast<int>(std::floor(b.x1)), static_cast<int>(std::floor(b.y1))),
                  cv::Point(static_cast<int>(std::ceil(b.x2)), static_cast<int>(std::ceil(b.y2))), cv::Scalar(255),
                  cv::FILLED);
  }
  if (o.mask_dilate_px > 0)
    cv::dilate(
        mask, mask,
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * o.mask_dilate_px + 1, 2 * o.mask_dilate_px + 1)));
  cv::Mat small, small_mask;
  const double f = 1.0 / o.inpaint_downscale;
  cv::resize(image, small, cv::Size(), f, f, cv::INTER_AREA);
  cv::resize(mask, small_mask, small.size(), 0, 0, cv::INTER_NEAREST);
  cv::dilate(small_mask, small_mask, cv::Mat());
  const cv::Mat filled = push_pull_fill(small, small_mask);
  cv::Mat up;
  cv::resize(filled, up, image.size(), 0, 0, cv::INTER_CUBIC);
  cv::Mat soft;
  mask.convertTo(soft, CV_32F, 1.0 / 255);
  cv::GaussianBlur(soft, soft, cv::Size(0, 0), 2.0);
  cv::Mat out = image.clone();
  for (int y = 0; y < image.rows; ++y) {
    const float* a = soft.ptr<float>(y);
    const cv::Vec3b* u = up.ptr<cv::Vec3b>(y);
    cv::Vec3b* d = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < image.cols; ++x) {
      if (a[x] <= 0.f) continue;
      for (int c = 0; c < 3; ++c) d[x][c] = cv::saturate_cast<uchar>(a[x] * u[x][c] + (1.f - a[x]) * d[x][c]);
    }
  }
  return out;
}

/// Cuts one sprite per annotated box that is away from the image border; vertical boxes are
/// rotated by 90 degrees so that every sprite has its length along +x.
[[nodiscard]] inline std::array<std::vector<Sprite>, kNumClasses> cut_sprites(const cv::Mat& image,
                                                                              const Detections& boxes,
                                                                              const SceneOptions& o = {}) {
  std::array<std::vector<Sprite>, kNumClasses> out;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const auto& d = boxes[i];
    if (d.class_id < 0 || d.class_id >= kNumClasses) continue;
    const BoxXyxy b = d.box.xyxy();
    const int x1 = static_cast<int>(std::lround(b.x1)), y1 = static_cast<int>(std::lround(b.y1));
    const int x2 = static_cast<int>(std::lround(b.x2)), y2 = static_cast<int>(std::lround(b.y2));
    if (x1 < o.border_margin_px || y1 < o.border_margin_px || x2 > image.cols - o.border_margin_px ||
        y2 > image.rows - o.border_margin_px || x2 - x1 < 8 || y2 - y1 < 8)
      continue;
    cv::Mat crop = image(cv::Rect(x1, y1, x2 - x1, y2 - y1)).clone();
    if (crop.rows > crop.cols) cv::rotate(crop, crop, cv::ROTATE_90_CLOCKWISE);
    Sprite s;
    s.bgr = crop;
    s.alpha = detail::rounded_alpha(crop.cols, crop.rows, o.feather_px);
    s.class_id = d.class_id;
    s.length_px = crop.cols;
    s.width_px = crop.rows;
    s.source_box = static_cast<int>(i);
    out[static_cast<std::size_t>(d.class_id)].push_back(std::move(s));
  }
  return out;
}

/// Loads a scene image and its YOLO box file, removes the vehicles and cuts the sprites.
/// @throws Error when the image cannot be read or the box file is malformed.
[[nodiscard]] inline Scene load_scene(const std::filesystem::path& image_path, const std::filesystem::path& boxes_path,
                                      const SceneOptions& o = {}) {
  validate(o);
  Scene s;
  s.image = cv::imread(image_path.string(), cv::IMREAD_COLOR);
  if (s.image.empty()) throw make_error({image_path.string()}, "cannot read the scene image");
  s.boxes = io::read_yolo_labels(boxes_path, s.image.cols, s.image.rows);
  s.background = remove_vehicles(s.image, s.boxes, o);
  s.sprites = cut_sprites(s.image, s.boxes, o);
  if (s.sprites[0].empty())
    throw make_error({boxes_path.string()}, "the scene has no usable car box (class 0) for sprites");
  return s;
}

}  // namespace geotrack::sim
