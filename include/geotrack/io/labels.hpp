// SPDX-License-Identifier: MIT
/// @file Training-label files: YOLO horizontal boxes (`class xc yc w h`) and YOLO-OBB oriented
/// boxes (`class x1 y1 x2 y2 x3 y3 x4 y4`), all normalised to [0, 1] by the image size; their
/// conversions (OBB -> HBB by the enclosing axis-aligned box, HBB -> OBB as its 4 corners), class
/// maps (`names.txt` or `0=car,1=bus`), COCO data-set writing with image paths relative to a root
/// (forward slashes), and label statistics (boxes per file, per class, box sizes).
/// Used by `geotrack labels`, `geotrack detect` and `geotrack sample-frames`.
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/io/coco.hpp"
#include "geotrack/io/detection_sets.hpp"

namespace geotrack::io {

/// One label of a training file, normalised coordinates. A horizontal box keeps `xc yc w h` in
/// `v[0..3]`; an oriented box keeps its 4 corners `x1 y1 ... x4 y4` in `v[0..7]`.
struct TrainingLabel {
  ClassId cls = 0;
  bool oriented = false;      ///< true: YOLO-OBB corners; false: YOLO `xc yc w h`
  std::array<double, 8> v{};  ///< normalised values (4 used by a horizontal box)
  double score = 1;           ///< confidence (a 6th YOLO field), 1 when absent
  bool has_score = false;     ///< the file gave a confidence

  /// The enclosing axis-aligned box `xc yc w h` (normalised); a horizontal box as it is.
  [[nodiscard]] std::array<double, 4> hbb() const {
    if (!oriented) return {v[0], v[1], v[2], v[3]};
    double x1 = v[0], x2 = v[0], y1 = v[1], y2 = v[1];
    for (int i = 1; i < 4; ++i) {
      x1 = std::min(x1, v[2 * i]), x2 = std::max(x2, v[2 * i]);
      y1 = std::min(y1, v[2 * i + 1]), y2 = std::max(y2, v[2 * i + 1]);
    }
    return {(x1 + x2) / 2, (y1 + y2) / 2, x2 - x1, y2 - y1};
  }
  /// The 4 corners (normalised), clockwise in image coordinates from the top-left corner for a
  /// horizontal box; an oriented box as it is.
  [[nodiscard]] std::array<double, 8> corners() const {
    if (oriented) return v;
    const double x1 = v[0] - v[2] / 2, x2 = v[0] + v[2] / 2, y1 = v[1] - v[3] / 2, y2 = v[1] + v[3] / 2;
    return {x1, y1, x2, y1, x2, y2, x1, y2};
  }
  /// This label as a horizontal box (OBB -> HBB by the enclosing box).
  [[nodiscard]] TrainingLabel to_hbb() const {
    TrainingLabel t = *this;
    const auto h = hbb();
    t.oriented = false, t.v = {h[0], h[1], h[2], h[3], 0, 0, 0, 0};
    return t;
  }
  /// This label as an oriented box (HBB -> OBB as its 4 corners).
  [[nodiscard]] TrainingLabel to_obb() const {
    TrainingLabel t = *this;
    t.oriented = true, t.v = corners();
    return t;
  }
};
using TrainingLabels = std::vector<TrainingLabel>;

/// Reads a YOLO (5 or 6 fields) or YOLO-OBB (9 or 10 fields) label file; both kinds may mix.
/// @throws Error naming the file, line and field of a malformed line or a non-finite value.
[[nodiscard]] inline TrainingLabels read_training_labels(const std::filesystem::path& path) {
  LineReader r(path);
  TrainingLabels out;
  std::string_view line;
  static constexpr const char* hbb_names[6] = {"class", "xc", "yc", "w", "h", "conf"};
  static constexpr const char* obb_names[10] = {"class", "x1", "y1", "x2", "y2", "x3", "y3", "x4", "y4", "conf"};
  while (r.next(line)) {
    if (trim(line).empty()) continue;
    const auto f = split_fields(line);
    const bool obb = f.size() == 9 || f.size() == 10;
    if (!obb && f.size() != 5 && f.size() != 6)
      throw make_error(
          r.where(),
          "expected 5 or 6 fields (class xc yc w h [conf]) or 9 or 10 (class x1 y1 ... x4 y4 [conf]), found " +
              value_text(f.size()));
    const char* const* names = obb ? obb_names : hbb_names;
    TrainingLabel t;
    t.oriented = obb;
    const auto cls = parse_int(f[0], r.where(names[0]));
    if (cls < 0 || cls > std::numeric_limits<ClassId>::max())
      throw make_error(r.where(names[0]), "class id out of range", f[0]);
    t.cls = static_cast<ClassId>(cls);
    const std::size_t nv = obb ? 8 : 4;
    for (std::size_t i = 1; i < f.size(); ++i) {
      const double d = parse_double(f[i], r.where(names[i]));
      if (!std::isfinite(d)) throw make_error(r.where(names[i]), "value is not finite", f[i]);
      if (i <= nv)
        t.v[i - 1] = d;
      else
        t.score = d, t.has_score = true;
    }
    if (!obb && (t.v[2] < 0 || t.v[3] < 0))
      throw make_error(r.where(t.v[2] < 0 ? "w" : "h"), "negative box size", line);
    out.push_back(t);
  }
  return out;
}

namespace detail {
inline void append_fixed(std::string& line, double v) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, " %.6f", v);
  if (n > 0 && n < static_cast<int>(sizeof buf))
    line.append(buf, static_cast<std::size_t>(n));
  else
    line += " " + std::to_string(v);  // huge magnitudes: written whole
}
}  // namespace detail

/// One label as a line of its format (`%.6f`, no trailing newline); the score is written when
/// `with_score` and the label has one.
[[nodiscard]] inline std::string format_training_label(const TrainingLabel& t, bool with_score = true) {
  std::string line = std::to_string(t.cls);
  const std::size_t nv = t.oriented ? 8 : 4;
  for (std::size_t i = 0; i < nv; ++i) detail::append_fixed(line, t.v[i]);
  if (with_score && t.has_score) detail::append_fixed(line, t.score);
  return line;
}

/// Writes labels atomically, one per line (an empty file for an image without labels).
inline void write_training_labels(const std::filesystem::path& path, const TrainingLabels& labels,
                                  bool with_score = true) {
  AtomicWriter w(path);
  for (const auto& t : labels) w.stream() << format_training_label(t, with_score) << '\n';
  w.commit();
}

/// Pixel detections of a `width` x `height` image as horizontal training labels.
[[nodiscard]] inline TrainingLabels labels_from_detections(const Detections& dets, double width, double height,
                                                           bool with_score = false) {
  TrainingLabels out;
  out.reserve(dets.size());
  for (const auto& d : dets) {
    const auto y = d.box.yolo(width, height);
    TrainingLabel t;
    t.cls = d.class_id, t.v = {y.xc, y.yc, y.w, y.h, 0, 0, 0, 0}, t.score = d.score, t.has_score = with_score;
    out.push_back(t);
  }
  return out;
}

/// Class names by id: from `0=car,1=bus` or from a names file (one name a line, the i-th
/// non-blank line = class i).
struct ClassMap {
  std::map<ClassId, std::string> names;
  /// The name of `c` (its number when the map does not list it).
  [[nodiscard]] std::string name(ClassId c) const {
    const auto it = names.find(c);
    return it == names.end() ? std::to_string(c) : it->second;
  }
};

/// Parses `--classes`: an existing file (names, one a line) or `id=name[,id=name...]`; '' = the
/// paper's six classes (car, bus, truck, motorcycle, pedestrian, bicycle).
/// @throws Error naming the option, the file and line, or the malformed entry.
[[nodiscard]] inline ClassMap parse_class_map(const std::string& spec) {
  ClassMap m;
  if (spec.empty()) {
    const auto n = paper_class_names();
    for (std::size_t i = 0; i < n.size(); ++i) m.names[static_cast<ClassId>(i)] = n[i];
    return m;
  }
  if (std::filesystem::is_regular_file(spec)) {
    LineReader r(spec);
    std::string_view line;
    ClassId k = 0;
    while (r.next(line)) {
      const auto t = trim(line);
      if (t.empty()) continue;
      m.names[k++] = std::string(t);
    }
    if (m.names.empty()) throw make_error({spec}, "the class-names file lists no class");
    return m;
  }
  for (const auto& part : split(spec, ',')) {
    const auto t = trim(part);
    const auto eq = t.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == t.size())
      throw make_error({"", 0, "--classes"}, "expected a names file or id=name[,id=name...]", std::string(t));
    const auto id = parse_int(trim(t.substr(0, eq)), {"", 0, "--classes"});
    if (id < 0 || id > std::numeric_limits<ClassId>::max())
      throw make_error({"", 0, "--classes"}, "class id out of range", std::string(t));
    if (!m.names.emplace(static_cast<ClassId>(id), std::string(trim(t.substr(eq + 1)))).second)
      throw make_error({"", 0, "--classes"}, "class id given twice", std::string(t));
  }
  return m;
}

/// One image of a COCO data set being written.
struct CocoImageEntry {
  std::string file_name;         ///< path relative to the data set's root, forward slashes
  double width = 0, height = 0;  ///< px
  TrainingLabels labels;         ///< normalised
};

/// A path relative to `root`, with forward slashes (a path outside `root` stays as given,
/// normalised). Backslashes of Windows-written paths become forward slashes too.
[[nodiscard]] inline std::string relative_forward_path(const std::filesystem::path& p,
                                                       const std::filesystem::path& root) {
  std::filesystem::path rel = p;
  if (!root.empty()) {
    std::error_code ec;
    const auto a = std::filesystem::weakly_canonical(p, ec);
    const auto b = std::filesystem::weakly_canonical(root, ec);
    const auto r = a.lexically_relative(b);
    if (!r.empty() && *r.begin() != "..") rel = r;
  }
  std::string s = rel.lexically_normal().generic_string();
  std::replace(s.begin(), s.end(), '\\', '/');
  return s;
}

/// Writes a COCO data set atomically: images (ids 1..n in the given order), annotations (ids
/// 1..m; `bbox` = [x, y, w, h] px, top-left; an oriented box adds its corners as a `segmentation`
/// polygon), categories from `classes` plus every class used, category id = class +
/// `first_category_id`. Doubles are written in their shortest exact form.
inline void write_coco_dataset(const std::filesystem::path& path, const std::vector<CocoImageEntry>& images,
                               const ClassMap& classes, int first_category_id = 1) {
  nlohmann::json j;
  j["info"] = {{"description", "written by geotrack labels convert"}};
  j["images"] = nlohmann::json::array();
  j["annotations"] = nlohmann::json::array();
  std::map<ClassId, std::string> used = classes.names;
  std::int64_t ann_id = 1;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto& im = images[i];
    const auto image_id = static_cast<std::int64_t>(i + 1);
    j["images"].push_back({{"id", image_id}, {"file_name", im.file_name}, {"width", im.width}, {"height", im.height}});
    for (const auto& t : im.labels) {
      const auto h = t.hbb();
      const double w = h[2] * im.width, hh = h[3] * im.height;
      const double x = h[0] * im.width - w / 2, y = h[1] * im.height - hh / 2;
      nlohmann::json a = {{"id", ann_id++},        {"image_id", image_id}, {"category_id", t.cls + first_category_id},
                          {"bbox", {x, y, w, hh}}, {"area", w * hh},       {"iscrowd", 0}};
      if (t.oriented) {
        nlohmann::json poly = nlohmann::json::array();
        for (int k = 0; k < 4; ++k) poly.push_back(t.v[2 * k] * im.width), poly.push_back(t.v[2 * k + 1] * im.height);
        a["segmentation"] = nlohmann::json::array({poly});
      }
      if (t.has_score) a["score"] = t.score;
      j["annotations"].push_back(std::move(a));
      used.emplace(t.cls, classes.name(t.cls));
    }
  }
  j["categories"] = nlohmann::json::array();
  for (const auto& [c, n] : used) j["categories"].push_back({{"id", c + first_category_id}, {"name", n}});
  AtomicWriter w(path);
  w.stream() << j.dump(1) << '\n';
  w.commit();
}

/// A COCO data set read as training labels: per image its file name (as written, backslashes made
/// forward slashes), size and normalised labels; class = category_id - `first_category_id`; an
/// annotation with an 8-value `segmentation` polygon reads as an oriented box when `oriented`.
struct CocoTrainingSet {
  std::vector<CocoImageEntry> images;
  ClassMap classes;
};

/// Reads a COCO data set for conversion. @throws Error naming the file and the JSON path of a bad
/// value (a missing image size, a category below `first_category_id`).
[[nodiscard]] inline CocoTrainingSet read_coco_training_set(const std::filesystem::path& path,
                                                            int first_category_id = 1, bool oriented = false) {
  const std::string file = path.string();
  const auto j = detail::parse_json_file(path);
  if (!j.is_object()) throw make_error({file}, "a COCO data set must be a JSON object");
  CocoTrainingSet out;
  if (j.contains("categories") && j["categories"].is_array())
    for (std::size_t i = 0; i < j["categories"].size(); ++i) {
      const auto& c = j["categories"][i];
      const std::string w = "categories[" + std::to_string(i) + "]";
      const auto id = detail::integer(detail::member(c, "id", file, w), file, w + ".id");
      out.classes.names[static_cast<ClassId>(id - first_category_id)] =
          c.contains("name") && c["name"].is_string() ? c["name"].get<std::string>() : std::to_string(id);
    }
  const auto& imgs = detail::member(j, "images", file, "$");
  if (!imgs.is_array()) throw make_error({file, 0, "images"}, "expected an array");
  std::map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < imgs.size(); ++i) {
    const std::string w = "images[" + std::to_string(i) + "]";
    const auto id = detail::integer(detail::member(imgs[i], "id", file, w), file, w + ".id");
    const auto& fn = detail::member(imgs[i], "file_name", file, w);
    if (!fn.is_string()) throw make_error({file, 0, w + ".file_name"}, "expected a string", fn.dump());
    CocoImageEntry e;
    e.file_name = fn.get<std::string>();
    std::replace(e.file_name.begin(), e.file_name.end(), '\\', '/');
    e.width = detail::number(detail::member(imgs[i], "width", file, w), file, w + ".width");
    e.height = detail::number(detail::member(imgs[i], "height", file, w), file, w + ".height");
    if (!(e.width > 0 && e.height > 0))
      throw make_error({file, 0, w + ".width"}, "image size must be positive", fn.dump());
    if (!index.emplace(id, out.images.size()).second)
      throw make_error({file, 0, w + ".id"}, "image id given twice", value_text(id));
    out.images.push_back(std::move(e));
  }
  if (j.contains("annotations")) {
    const auto& as = j["annotations"];
    if (!as.is_array()) throw make_error({file, 0, "annotations"}, "expected an array");
    for (std::size_t i = 0; i < as.size(); ++i) {
      const auto& a = as[i];
      const std::string w = "annotations[" + std::to_string(i) + "]";
      const auto image_id = detail::integer(detail::member(a, "image_id", file, w), file, w + ".image_id");
      const auto it = index.find(image_id);
      if (it == index.end())
        throw make_error({file, 0, w + ".image_id"}, "image id not in the data set's images", value_text(image_id));
      auto& im = out.images[it->second];
      const auto cat = detail::integer(detail::member(a, "category_id", file, w), file, w + ".category_id");
      if (cat < first_category_id)
        throw make_error(
            {file, 0, w + ".category_id"},
            "below the first category id " + std::to_string(first_category_id) + " (give --first-category-id)",
            value_text(cat));
      const auto& bb = detail::member(a, "bbox", file, w);
      if (!bb.is_array() || bb.size() != 4)
        throw make_error({file, 0, w + ".bbox"}, "expected [x, y, w, h]", bb.dump());
      double b[4];
      for (int k = 0; k < 4; ++k) b[k] = detail::number(bb[k], file, w + ".bbox[" + std::to_string(k) + "]");
      TrainingLabel t;
      t.cls = static_cast<ClassId>(cat - first_category_id);
      t.v = {
          (b[0] + b[2] / 2) / im.width, (b[1] + b[3] / 2) / im.height, b[2] / im.width, b[3] / im.height, 0, 0, 0, 0};
      if (oriented && a.contains("segmentation") && a["segmentation"].is_array() && a["segmentation"].size() == 1 &&
          a["segmentation"][0].is_array() && a["segmentation"][0].size() == 8) {
        t.oriented = true;
        for (int k = 0; k < 8; ++k)
          t.v[k] =
              detail::number(a["segmentation"][0][k], file, w + ".segmentation") / (k % 2 == 0 ? im.width : im.height);
      }
      if (a.contains("score")) t.score = detail::number(a["score"], file, w + ".score"), t.has_score = true;
      im.labels.push_back(t);
    }
  }
  return out;
}

/// Summary statistics of a list of values (empty: all 0, count 0).
struct ValueStats {
  std::size_t count = 0;
  double min = 0, p50 = 0, mean = 0, max = 0;
};
[[nodiscard]] inline ValueStats value_stats(std::vector<double> v) {
  ValueStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.count = v.size(), s.min = v.front(), s.max = v.back();
  const std::size_t n = v.size();
  s.p50 = n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;  // NumPy's median
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(n);
  return s;
}

/// Label counts of one file.
struct LabelFileCount {
  std::filesystem::path file;
  std::size_t boxes = 0;
  std::map<ClassId, std::size_t> per_class;
};

/// Files ranked by box count, most first (ties by file name).
inline void rank_by_box_count(std::vector<LabelFileCount>& files) {
  std::stable_sort(files.begin(), files.end(), [](const LabelFileCount& a, const LabelFileCount& b) {
    return a.boxes != b.boxes ? a.boxes > b.boxes : a.file.filename() < b.file.filename();
  });
}

}  // namespace geotrack::io
