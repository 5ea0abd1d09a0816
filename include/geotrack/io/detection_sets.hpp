// SPDX-License-Identifier: MIT
/// @file Detection data sets for evaluation: ground truth or predictions of many images, read from
/// YOLO label folders or Pascal VOC XML folders (COCO JSON: io/coco.hpp). Boxes are in pixels.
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
#include "geotrack/io/detail/xml.hpp"
#include "geotrack/io/text.hpp"
#include "geotrack/io/yolo.hpp"

namespace geotrack::io {

/// The boxes of one image.
struct LabeledImage {
  std::string name;     ///< image key: the file stem ("00003" for 00003.jpg / 00003.txt / 00003.xml)
  double width = 0;     ///< image width (px), 0 when unknown
  double height = 0;    ///< image height (px), 0 when unknown
  Detections boxes;     ///< pixels; score 1 for ground truth without a score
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
[[nodiscard]] inline DetectionSet read_yolo_folder(const std::filesystem::path& dir,
                                                   const std::function<ImageSize(const std::filesystem::path&)>& size_of) {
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

/// Options of the Pascal VOC reader.
struct VocOptions {
  std::vector<std::string> class_names = paper_class_names();  ///< name of class id i
  bool skip_difficult = false;  ///< drop objects with <difficult>1</difficult> (default: keep them)
};

/// Reads one Pascal VOC annotation: `<annotation><filename/><size><width/><height/></size>
/// <object><name/><difficult/><bndbox><xmin/><ymin/><xmax/><ymax/></bndbox>[<score/>|<confidence/>]
/// </object>...</annotation>`. Corners are taken as they are (no 1-based shift, paper convention:
/// no half-pixel shifts); a missing score reads as 1. The image name is the XML file's stem.
/// @throws Error naming the file, line and element for missing or malformed values.
[[nodiscard]] inline LabeledImage read_voc_file(const std::filesystem::path& path, const VocOptions& opt = {}) {
  const std::string text = read_file(path);
  const auto root = detail::XmlParser(path.string(), text).parse();
  const std::string file = path.string();
  if (root.name != "annotation") throw make_error({file, root.line, root.name}, "root element must be <annotation>");
  auto number = [&](const detail::XmlElement& parent, std::string_view n) {
    const auto* e = parent.child(n);
    if (!e) throw make_error({file, parent.line, std::string(n)}, "missing element <" + std::string(n) + ">");
    const double v = parse_double(e->text, {file, e->line, std::string(n)});
    if (!std::isfinite(v)) throw make_error({file, e->line, std::string(n)}, "value is not finite", e->text);
    return v;
  };
  LabeledImage im;
  im.name = path.stem().string();
  if (const auto* size = root.child("size")) im.width = number(*size, "width"), im.height = number(*size, "height");
  for (const auto& obj : root.children) {
    if (obj.name != "object") continue;
    const auto* nm = obj.child("name");
    if (!nm) throw make_error({file, obj.line, "name"}, "missing element <name> in <object>");
    if (opt.skip_difficult) {
      if (const auto* d = obj.child("difficult"); d && trim(d->text) == "1") continue;
    }
    const auto* bb = obj.child("bndbox");
    if (!bb) throw make_error({file, obj.line, "bndbox"}, "missing element <bndbox> in <object>");
    const BoxXyxy c{number(*bb, "xmin"), number(*bb, "ymin"), number(*bb, "xmax"), number(*bb, "ymax")};
    if (c.x2 < c.x1 || c.y2 < c.y1) throw make_error({file, bb->line, "bndbox"}, "xmax < xmin or ymax < ymin");
    double score = 1.0;
    if (obj.child("score")) score = number(obj, "score");
    else if (obj.child("confidence")) score = number(obj, "confidence");
    const std::string cls(trim(nm->text));
    im.boxes.push_back({Box::from_xyxy(c), class_from_name(cls, opt.class_names, {file, nm->line, "name"}), score});
  }
  return im;
}

/// Reads every `*.xml` in `dir` (not recursive) as Pascal VOC annotations.
[[nodiscard]] inline DetectionSet read_voc_folder(const std::filesystem::path& dir, const VocOptions& opt = {}) {
  if (!std::filesystem::is_directory(dir)) throw make_error({dir.string()}, "not a folder of VOC XML files");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".xml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  DetectionSet set;
  for (std::size_t i = 0; i < opt.class_names.size(); ++i) set.class_names[static_cast<ClassId>(i)] = opt.class_names[i];
  for (const auto& f : files) {
    auto im = read_voc_file(f, opt);
    set.images.emplace(im.name, std::move(im));
  }
  return set;
}

}  // namespace geotrack::io
