// SPDX-License-Identifier: MIT
/// @file Helpers of the training-data commands (`sample-frames`, `detect`, `labels`): finding the
/// image of a label file, writing images atomically, drawing label overlays and masks.
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/labels.hpp"

namespace geotrack::cli {

/// Image file extensions the training-data commands read, in the order they are tried.
inline const std::vector<std::string>& image_extensions() {
  static const std::vector<std::string> e = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp",
                                             ".JPG", ".JPEG", ".PNG", ".BMP", ".TIF", ".TIFF", ".WEBP"};
  return e;
}

[[nodiscard]] inline bool is_image_file(const std::filesystem::path& p) {
  const auto& e = image_extensions();
  return std::find(e.begin(), e.end(), p.extension().string()) != e.end();
}

/// The image `<dir>/<stem>.<ext>` for the first extension that exists ('' when none).
[[nodiscard]] inline std::filesystem::path find_image(const std::filesystem::path& dir, const std::string& stem) {
  for (const auto& e : image_extensions()) {
    const auto p = dir / (stem + e);
    if (std::filesystem::is_regular_file(p)) return p;
  }
  return {};
}

/// Reads an image (BGR). @throws Error naming the file when it cannot be decoded.
[[nodiscard]] inline cv::Mat read_image(const std::filesystem::path& p) {
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_COLOR);
  if (m.empty()) throw make_error({p.string()}, "cannot read the image (missing or not an image)");
  return m;
}

/// Encodes `img` by the extension of `path` (JPEG at `jpeg_quality`) and writes it atomically.
/// @throws Error naming the file when encoding or writing fails.
inline void write_image(const std::filesystem::path& path, const cv::Mat& img, int jpeg_quality = 95) {
  std::vector<uchar> buf;
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  std::string ext = path.extension().string();
  if (ext.empty()) ext = ".jpg";
  if (!cv::imencode(ext, img, buf, params)) throw make_error({path.string()}, "cannot encode the image");
  io::AtomicWriter w(path);
  w.stream().write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
  w.commit();
}

/// A colour per class (BGR), distinct for the first classes.
[[nodiscard]] inline cv::Scalar class_colour(ClassId c) {
  static const std::array<cv::Scalar, 8> p = {cv::Scalar(0, 200, 255), cv::Scalar(255, 80, 0),  cv::Scalar(60, 60, 255),
                                              cv::Scalar(0, 220, 0),   cv::Scalar(255, 0, 200), cv::Scalar(255, 255, 0),
                                              cv::Scalar(128, 0, 255), cv::Scalar(0, 128, 128)};
  return p[static_cast<std::size_t>(c < 0 ? 0 : c) % p.size()];
}

/// The pixel corners of a label on a `w` x `h` image.
[[nodiscard]] inline std::vector<cv::Point> label_polygon(const io::TrainingLabel& t, int w, int h) {
  const auto c = t.corners();
  std::vector<cv::Point> pts;
  for (int k = 0; k < 4; ++k)
    pts.emplace_back(static_cast<int>(std::lround(c[2 * k] * w)), static_cast<int>(std::lround(c[2 * k + 1] * h)));
  return pts;
}

/// Draws the labels on `img` (outlines, the class name above each box when `names`).
inline void draw_labels(cv::Mat& img, const io::TrainingLabels& labels, const io::ClassMap* names = nullptr) {
  const int thick = std::max(1, img.cols / 1280);
  for (const auto& t : labels) {
    const auto pts = label_polygon(t, img.cols, img.rows);
    cv::polylines(img, pts, true, class_colour(t.cls), thick, cv::LINE_AA);
    if (names != nullptr) {
      const auto top = *std::min_element(pts.begin(), pts.end(), [](auto a, auto b) { return a.y < b.y; });
      cv::putText(img, names->name(t.cls), top + cv::Point(0, -3), cv::FONT_HERSHEY_SIMPLEX, 0.4 * thick,
                  class_colour(t.cls), thick, cv::LINE_AA);
    }
  }
}

/// Blacks out the labels' boxes (filled polygons): the vehicle masks of registration assets.
inline void mask_labels(cv::Mat& img, const io::TrainingLabels& labels) {
  for (const auto& t : labels) {
    const std::vector<std::vector<cv::Point>> poly = {label_polygon(t, img.cols, img.rows)};
    cv::fillPoly(img, poly, cv::Scalar(0, 0, 0));
  }
}

}  // namespace geotrack::cli
