// SPDX-License-Identifier: MIT
/// @file COCO JSON detection files: a data set (`images`, `annotations`, `categories`) or a
/// results array (`[{image_id, category_id, bbox, score}, ...]`). Needs nlohmann-json (header-only).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "geotrack/io/detection_sets.hpp"

namespace geotrack::io {

/// Options of the COCO readers.
struct CocoOptions {
  /// false: class id = category_id (default); true: the i-th category in ascending id order
  /// becomes class i (COCO files are often 1-based while YOLO classes are 0-based).
  bool zero_based_categories = false;
  bool skip_crowd = true;  ///< drop annotations with iscrowd = 1 (they are not treated as ignore regions)
};

/// A COCO data set read into a DetectionSet, with the image-id table that results arrays refer to.
struct CocoDataset {
  DetectionSet set;
  std::map<std::int64_t, std::string> image_names;  ///< image id -> image key (file_name stem)
  std::map<std::int64_t, ClassId> category_class;   ///< category id -> class id
};

namespace detail {

[[nodiscard]] inline nlohmann::json parse_json_file(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for numbers such as 1e999
    throw make_error({path.string()}, std::string("invalid JSON: ") + e.what());
  }
}

[[nodiscard]] inline const nlohmann::json& member(const nlohmann::json& obj, const char* key, const std::string& file,
                                                  const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) throw make_error({file, 0, where + "." + key}, "missing key");
  return obj[key];
}

[[nodiscard]] inline double number(const nlohmann::json& v, const std::string& file, const std::string& where) {
  if (!v.is_number()) throw make_error({file, 0, where}, "expected a number", v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw make_error({file, 0, where}, "value is not finite", v.dump());
  return d;
}

[[nodiscard]] inline std::int64_t integer(const nlohmann::json& v, const std::string& file, const std::string& where) {
  if (!v.is_number_integer()) throw make_error({file, 0, where}, "expected an integer", v.dump());
  return v.get<std::int64_t>();
}

/// One annotation or result: `bbox` = [x, y, w, h] top-left corner and size in pixels.
inline void add_annotation(const nlohmann::json& a, const std::string& file, const std::string& where,
                           const std::map<std::int64_t, std::string>& image_names,
                           const std::map<std::int64_t, ClassId>& category_class, const CocoOptions& opt,
                           DetectionSet& set) {
  if (opt.skip_crowd && a.contains("iscrowd") && a["iscrowd"].is_number() && a["iscrowd"].get<double>() != 0) return;
  const auto image_id = integer(member(a, "image_id", file, where), file, where + ".image_id");
  const auto cat = integer(member(a, "category_id", file, where), file, where + ".category_id");
  const auto& bb = member(a, "bbox", file, where);
  if (!bb.is_array() || bb.size() != 4)
    throw make_error({file, 0, where + ".bbox"}, "expected [x, y, w, h]", bb.dump());
  const BoxTlwh t{number(bb[0], file, where + ".bbox[0]"), number(bb[1], file, where + ".bbox[1]"),
                  number(bb[2], file, where + ".bbox[2]"), number(bb[3], file, where + ".bbox[3]")};
  const double score = a.contains("score") ? number(a["score"], file, where + ".score") : 1.0;
  const auto img = image_names.find(image_id);
  if (img == image_names.end())
    throw make_error({file, 0, where + ".image_id"}, "image id not in the data set's images", value_text(image_id));
  ClassId cls = static_cast<ClassId>(cat);
  if (const auto c = category_class.find(cat); c != category_class.end())
    cls = c->second;
  else if (opt.zero_based_categories)
    throw make_error({file, 0, where + ".category_id"}, "category not in the data set's categories", value_text(cat));
  auto& im = set.images[img->second];
  im.name = img->second;
  im.boxes.push_back({Box::from_tlwh(t), cls, score});
}

}  // namespace detail

/// Reads a COCO data set file (`images`, `annotations`, optional `categories`; annotations may carry
/// a `score`, so a data set can also hold predictions). Every image listed gets an entry, even
/// without annotations. @throws Error naming the file and the JSON path of a bad value.
[[nodiscard]] inline CocoDataset read_coco_dataset(const std::filesystem::path& path, const CocoOptions& opt = {}) {
  const std::string file = path.string();
  const auto j = detail::parse_json_file(path);
  if (!j.is_object())
    throw make_error({file}, "a COCO data set must be a JSON object (a results array needs the data set)");
  CocoDataset out;
  if (j.contains("categories")) {
    std::map<std::int64_t, std::string> cats;
    const auto& cs = j["categories"];
    if (!cs.is_array()) throw make_error({file, 0, "categories"}, "expected an array");
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const std::string w = "categories[" + std::to_string(i) + "]";
      const auto id = detail::integer(detail::member(cs[i], "id", file, w), file, w + ".id");
      cats[id] =
          cs[i].contains("name") && cs[i]["name"].is_string() ? cs[i]["name"].get<std::string>() : std::to_string(id);
    }
    ClassId k = 0;
    for (const auto& [id, name] : cats) {
      const ClassId c = opt.zero_based_categories ? k++ : static_cast<ClassId>(id);
      out.category_class[id] = c;
      out.set.class_names[c] = name;
    }
  }
  const auto& imgs = detail::member(j, "images", file, "$");
  if (!imgs.is_array()) throw make_error({file, 0, "images"}, "expected an array");
  for (std::size_t i = 0; i < imgs.size(); ++i) {
    const std::string w = "images[" + std::to_string(i) + "]";
    const auto id = detail::integer(detail::member(imgs[i], "id", file, w), file, w + ".id");
    const auto& fn = detail::member(imgs[i], "file_name", file, w);
    if (!fn.is_string()) throw make_error({file, 0, w + ".file_name"}, "expected a string", fn.dump());
    const std::string name = std::filesystem::path(fn.get<std::string>()).stem().string();
    out.image_names[id] = name;
    auto& im = out.set.images[name];
    im.name = name;
    if (imgs[i].contains("width")) im.width = detail::number(imgs[i]["width"], file, w + ".width");
    if (imgs[i].contains("height")) im.height = detail::number(imgs[i]["height"], file, w + ".height");
  }
  if (j.contains("annotations")) {
    const auto& as = j["annotations"];
    if (!as.is_array()) throw make_error({file, 0, "annotations"}, "expected an array");
    for (std::size_t i = 0; i < as.size(); ++i)
      detail::add_annotation(as[i], file, "annotations[" + std::to_string(i) + "]", out.image_names, out.category_class,
                             opt, out.set);
  }
  return out;
}

/// Reads a COCO results file: a JSON array of `{image_id, category_id, bbox, score}` whose ids
/// refer to `dataset` (the ground truth); a data-set object is accepted too.
[[nodiscard]] inline DetectionSet read_coco_results(const std::filesystem::path& path, const CocoDataset& dataset,
                                                    const CocoOptions& opt = {}) {
  const std::string file = path.string();
  const auto j = detail::parse_json_file(path);
  if (j.is_object()) return read_coco_dataset(path, opt).set;
  if (!j.is_array()) throw make_error({file}, "expected a JSON array of results");
  DetectionSet set;
  set.class_names = dataset.set.class_names;
  for (const auto& [id, name] : dataset.image_names) {
    auto& im = set.images[name];
    im.name = name;
    const auto& g = dataset.set.images.at(name);
    im.width = g.width, im.height = g.height;
  }
  for (std::size_t i = 0; i < j.size(); ++i)
    detail::add_annotation(j[i], file, "[" + std::to_string(i) + "]", dataset.image_names, dataset.category_class, opt,
                           set);
  return set;
}

}  // namespace geotrack::io
