// SPDX-License-Identifier: MIT
/// @file Detection data sets for evaluation: ground truth or predictions of many images, read from
/// YOLO label folders (Pascal VOC XML: io/voc.hpp, COCO JSON: io/coco.hpp). Boxes are in pixels.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/tables.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/yolo.hpp"

namespace geotrack::io {

/// The boxes of one image.
struct LabeledImage {
  std::string name;   ///< image key: the file stem ("00003" for 00003.jpg / 00003.txt / 00003.xml)
  double width = 0;   ///< image width (px), 0 when unknown
  double height = 0;  ///< image height (px), 0 when unknown
  Detections boxes;   ///< pixels; score 1 for ground truth without a score
};

/// Images keyed by name (sorted, so that evaluation order does not depend on the directory order).
struct DetectionSet {
  std::map<std::string, LabeledImage> images;
  std::map<ClassId, std::string> class_names;  ///< names known from the files (COCO, VOC), may be empty
  [[nodiscard]] std::size_t box_count() const {
    std::size_t n = 0;
    for (const auto& [k, im] : images) n += im.boxes.size();
    return n;
  }
};

/// Image size in pixels.
struct ImageSize {
  double width = 0, height = 0;
};

/// Class names of the paper (§3.2): 0 car, 1 bus, 2 truck, 3 motorcycle, 4 pedestrian, 5 bicycle.
[[nodiscard]] inline std::vector<std::string> paper_class_names() {
  return {"car", "bus", "truck", "motorcycle", "pedestrian", "bicycle"};
}

/// Reads every `*.txt` in `dir` (not recursive; `classes.txt` is skipped) as YOLO labels
/// `class xc yc w h [conf]`; `size_of(label_path)` gives each image's size in pixels.
/// @throws Error when the folder is missing, a file is malformed, or a size is not positive.
[[nodiscard]] inline DetectionSet read_yolo_folder(
    const std::filesystem::path& dir, const std::function<ImageSize(const std::filesystem::path&)>& size_of) {
  if (!std::filesystem::is_directory(dir)) throw make_error({dir.string()}, "not a folder of YOLO label files");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".txt" && e.path().filename() != "classes.txt")
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  DetectionSet set;
  for (const auto& f : files) {
    const ImageSize sz = size_of(f);
    if (!(sz.width > 0 && sz.height > 0))
      throw make_error({f.string()}, "image size unknown (give it, or put the image beside the labels)");
    LabeledImage im{f.stem().string(), sz.width, sz.height, read_yolo_labels(f, sz.width, sz.height)};
    set.images.emplace(im.name, std::move(im));
  }
  return set;
}

/// Same as above with one size for every image.
[[nodiscard]] inline DetectionSet read_yolo_folder(const std::filesystem::path& dir, ImageSize size) {
  return read_yolo_folder(dir, [size](const std::filesystem::path&) { return size; });
}

/// Class-name lookup for VOC: a name maps to its index in `names`; a name that is an integer maps
/// to that integer. @throws Error naming the file, line and the unknown name.
[[nodiscard]] inline ClassId class_from_name(std::string_view n, const std::vector<std::string>& names,
                                             const SourceLocation& where) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<ClassId>(i);
  ClassId v = 0;
  const auto [p, ec] = std::from_chars(n.data(), n.data() + n.size(), v);
  if (ec == std::errc() && p == n.data() + n.size() && v >= 0) return v;
  std::string known;
  for (const auto& s : names) known += (known.empty() ? "" : ",") + s;
  throw make_error(where, "unknown class name (known: " + known + ")", n);
}

}  // namespace geotrack::io
