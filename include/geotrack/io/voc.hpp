// SPDX-License-Identifier: MIT
/// @file Pascal VOC XML annotations (ground truth or predictions, one file per image) read through
/// pugixml (Debian's libpugixml-dev; link pugixml::pugixml, part of geotrack::geotrack).
#pragma once

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/io/detection_sets.hpp"

namespace geotrack::io {

/// Options of the Pascal VOC reader.
struct VocOptions {
  std::vector<std::string> class_names = paper_class_names();  ///< name of class id i
  bool skip_difficult = false;  ///< drop objects with `<difficult>1</difficult>` (default: keep them)
};

namespace detail {

/// 1-based line of each byte offset of a text (for pugixml's offsets).
class LineIndex {
 public:
  explicit LineIndex(std::string_view text) {
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') newlines_.push_back(i);
  }
  [[nodiscard]] std::int64_t line_of(std::ptrdiff_t offset) const {
    if (offset < 0) return 0;
    const auto it = std::lower_bound(newlines_.begin(), newlines_.end(), static_cast<std::size_t>(offset));
    return static_cast<std::int64_t>(it - newlines_.begin()) + 1;
  }

 private:
  std::vector<std::size_t> newlines_;
};

/// The text of an element: its PCDATA and CDATA children concatenated (entities decoded).
[[nodiscard]] inline std::string xml_text(const pugi::xml_node& n) {
  std::string s;
  for (const pugi::xml_node c : n.children())
    if (c.type() == pugi::node_pcdata || c.type() == pugi::node_cdata) s += c.value();
  return s;
}

}  // namespace detail

/// Reads one Pascal VOC annotation: `<annotation><filename/><size><width/><height/></size>`
/// `<object><name/><difficult/><bndbox><xmin/><ymin/><xmax/><ymax/></bndbox>[<score/>|<confidence/>]`
/// `</object>...</annotation>`. Corners are taken as they are (no 1-based shift, paper convention:
/// no half-pixel shifts); a missing score reads as 1. The image name is the XML file's stem.
/// Well-formedness is pugixml's (elements, attributes, comments, CDATA, DOCTYPE, the predefined and
/// numeric entities; an unknown entity stays as written); exactly one root element.
/// @throws Error naming the file, line and element for malformed XML, missing or malformed values,
/// non-finite values, inverted boxes or unknown class names.
[[nodiscard]] inline LabeledImage read_voc_file(const std::filesystem::path& path, const VocOptions& opt = {}) {
  const std::string text = read_file(path);
  const std::string file = path.string();
  const detail::LineIndex lines(text);
  pugi::xml_document doc;
  const pugi::xml_parse_result res =
      doc.load_buffer(text.data(), text.size(), pugi::parse_default | pugi::parse_doctype);
  if (!res) {
    std::string what = std::string("malformed XML: ") + res.description();
    if (res.status == pugi::status_end_element_mismatch) {
      const auto off = static_cast<std::size_t>(std::max<std::ptrdiff_t>(res.offset, 0));
      if (off >= text.size() || text.compare(off, 1, ">") == 0) {
        what = "missing end tag (the file ends inside an element)";
      } else {
        std::size_t e = off;
        while (e < text.size() && text[e] != '>' && text[e] != ' ' && text[e] != '\n' && text[e] != '\t' &&
               text[e] != '\r')
          ++e;
        what = "end tag </" + text.substr(off, e - off) + "> does not match its start tag";
      }
    }
    throw make_error({file, lines.line_of(res.offset), ""}, what);
  }
  const pugi::xml_node root = doc.document_element();
  int roots = 0;
  for (const pugi::xml_node c : doc.children()) roots += c.type() == pugi::node_element;
  if (roots != 1) throw make_error({file, 0, ""}, "expected exactly one root element, found " + std::to_string(roots));
  auto line = [&](const pugi::xml_node& n) { return lines.line_of(n.offset_debug()); };
  if (std::string_view(root.name()) != "annotation")
    throw make_error({file, line(root), root.name()}, "root element must be <annotation>");
  auto number = [&](const pugi::xml_node& parent, const char* n) {
    const pugi::xml_node e = parent.child(n);
    if (!e) throw make_error({file, line(parent), n}, "missing element <" + std::string(n) + ">");
    const std::string t = detail::xml_text(e);
    const double v = parse_double(t, {file, line(e), n});
    if (!std::isfinite(v)) throw make_error({file, line(e), n}, "value is not finite", t);
    return v;
  };
  LabeledImage im;
  im.name = path.stem().string();
  if (const pugi::xml_node size = root.child("size"))
    im.width = number(size, "width"), im.height = number(size, "height");
  for (const pugi::xml_node obj : root.children("object")) {
    const pugi::xml_node nm = obj.child("name");
    if (!nm) throw make_error({file, line(obj), "name"}, "missing element <name> in <object>");
    if (opt.skip_difficult) {
      if (const pugi::xml_node d = obj.child("difficult"); d && trim(detail::xml_text(d)) == "1") continue;
    }
    const pugi::xml_node bb = obj.child("bndbox");
    if (!bb) throw make_error({file, line(obj), "bndbox"}, "missing element <bndbox> in <object>");
    const BoxXyxy c{number(bb, "xmin"), number(bb, "ymin"), number(bb, "xmax"), number(bb, "ymax")};
    if (c.x2 < c.x1 || c.y2 < c.y1) throw make_error({file, line(bb), "bndbox"}, "xmax < xmin or ymax < ymin");
    const Box box = Box::from_xyxy(c);
    if (!std::isfinite(box.cx) || !std::isfinite(box.cy) || !std::isfinite(box.w) || !std::isfinite(box.h))
      throw make_error({file, line(bb), "bndbox"}, "box out of range (its size or centre is not finite)");
    double score = 1.0;
    if (obj.child("score"))
      score = number(obj, "score");
    else if (obj.child("confidence"))
      score = number(obj, "confidence");
    const std::string cls(trim(detail::xml_text(nm)));
    im.boxes.push_back({box, class_from_name(cls, opt.class_names, {file, line(nm), "name"}), score});
  }
  return im;
}

/// Reads every `*.xml` in `dir` (not recursive) as Pascal VOC annotations.
/// @throws Error when the folder is missing or a file is malformed (as read_voc_file).
[[nodiscard]] inline DetectionSet read_voc_folder(const std::filesystem::path& dir, const VocOptions& opt = {}) {
  if (!std::filesystem::is_directory(dir)) throw make_error({dir.string()}, "not a folder of VOC XML files");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".xml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  DetectionSet set;
  for (std::size_t i = 0; i < opt.class_names.size(); ++i)
    set.class_names[static_cast<ClassId>(i)] = opt.class_names[i];
  for (const auto& f : files) {
    auto im = read_voc_file(f, opt);
    set.images.emplace(im.name, std::move(im));
  }
  return set;
}

}  // namespace geotrack::io
