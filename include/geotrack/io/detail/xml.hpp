// SPDX-License-Identifier: MIT
/// @file A small XML reader for annotation files (Pascal VOC): elements, text, attributes skipped;
/// handles the prolog, comments, DOCTYPE, CDATA and the predefined and numeric entities.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack::io::detail {

/// One XML element: its name, its concatenated text (entities decoded) and its child elements.
struct XmlElement {
  std::string name;
  std::string text;
  std::int64_t line = 0;  ///< 1-based line of the start tag
  std::vector<XmlElement> children;

  /// First child named `n`, or nullptr.
  [[nodiscard]] const XmlElement* child(std::string_view n) const noexcept {
    for (const auto& c : children)
      if (c.name == n) return &c;
    return nullptr;
  }
};

class XmlParser {
 public:
  XmlParser(std::string file, std::string_view text) : file_(std::move(file)), s_(text) {}

  /// Parses the document and returns its root element. @throws Error naming file and line.
  [[nodiscard]] XmlElement parse() {
    skip_misc();
    if (!starts("<")) fail("expected the root element");
    XmlElement root = element(0);
    skip_misc();
    if (pos_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(std::string_view what) const { throw make_error({file_, line_at(pos_), ""}, what); }
  [[nodiscard]] std::int64_t line_at(std::size_t p) const {
    std::int64_t n = 1;
    for (std::size_t i = 0; i < p && i < s_.size(); ++i) n += s_[i] == '\n';
    return n;
  }
  [[nodiscard]] bool starts(std::string_view t) const { return s_.substr(pos_, t.size()) == t; }
  void skip_to(std::string_view t) {
    const std::size_t p = s_.find(t, pos_);
    if (p == std::string_view::npos) fail(std::string("unterminated construct, expected '") + std::string(t) + "'");
    pos_ = p + t.size();
  }
  void skip_ws() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r')) ++pos_;
  }
  /// Whitespace, the XML declaration, processing instructions, comments and DOCTYPE.
  void skip_misc() {
    while (true) {
      skip_ws();
      if (starts("\xEF\xBB\xBF")) pos_ += 3;
      else if (starts("<?")) skip_to("?>");
      else if (starts("<!--")) skip_to("-->");
      else if (starts("<!DOCTYPE")) skip_to(">");
      else return;
    }
  }
  [[nodiscard]] static bool name_char(char c) {
    return c != ' ' && c != '\t' && c != '\n' && c != '\r' && c != '/' && c != '>' && c != '=';
  }
  std::string name() {
    const std::size_t b = pos_;
    while (pos_ < s_.size() && name_char(s_[pos_])) ++pos_;
    if (pos_ == b) fail("expected a tag name");
    return std::string(s_.substr(b, pos_ - b));
  }
  void append_text(std::string& out, std::string_view raw) const {
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '&') {
        out += raw[i];
        continue;
      }
      const std::size_t e = raw.find(';', i);
      if (e == std::string_view::npos) throw make_error({file_, line_at(pos_), ""}, "unterminated entity");
      const std::string_view ent = raw.substr(i + 1, e - i - 1);
      if (ent == "amp") out += '&';
      else if (ent == "lt") out += '<';
      else if (ent == "gt") out += '>';
      else if (ent == "quot") out += '"';
      else if (ent == "apos") out += '\'';
      else if (!ent.empty() && ent[0] == '#') {
        unsigned long cp = 0;
        try {
          cp = ent.size() > 1 && (ent[1] == 'x' || ent[1] == 'X') ? std::stoul(std::string(ent.substr(2)), nullptr, 16)
                                                                  : std::stoul(std::string(ent.substr(1)));
        } catch (const std::exception&) {
          throw make_error({file_, line_at(pos_), ""}, "bad character reference", ent);
        }
        utf8(out, cp);
      } else {
        throw make_error({file_, line_at(pos_), ""}, "unknown entity", ent);
      }
      i = e;
    }
  }
  static void utf8(std::string& out, unsigned long cp) {
    if (cp < 0x80) out += static_cast<char>(cp);
    else if (cp < 0x800) out += static_cast<char>(0xC0 | (cp >> 6)), out += static_cast<char>(0x80 | (cp & 0x3F));
    else if (cp < 0x10000)
      out += static_cast<char>(0xE0 | (cp >> 12)), out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)),
          out += static_cast<char>(0x80 | (cp & 0x3F));
    else
      out += static_cast<char>(0xF0 | (cp >> 18)), out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F)),
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)), out += static_cast<char>(0x80 | (cp & 0x3F));
  }
  XmlElement element(int depth) {
    if (depth > 256) fail("elements nested too deeply");
    XmlElement el;
    el.line = line_at(pos_);
    ++pos_;  // '<'
    el.name = name();
    // Attributes: skipped, quoted values may contain '>'.
    while (true) {
      skip_ws();
      if (pos_ >= s_.size()) fail("unterminated start tag <" + el.name + ">");
      if (starts("/>")) {
        pos_ += 2;
        return el;
      }
      if (s_[pos_] == '>') {
        ++pos_;
        break;
      }
      if (s_[pos_] == '"' || s_[pos_] == '\'') {
        const char q = s_[pos_++];
        const std::size_t e = s_.find(q, pos_);
        if (e == std::string_view::npos) fail("unterminated attribute value");
        pos_ = e + 1;
      } else {
        ++pos_;
      }
    }
    // Content.
    while (true) {
      if (pos_ >= s_.size()) fail("missing end tag </" + el.name + ">");
      if (starts("</")) {
        pos_ += 2;
        const std::string end = name();
        if (end != el.name) fail("end tag </" + end + "> does not match <" + el.name + ">");
        skip_ws();
        if (pos_ >= s_.size() || s_[pos_] != '>') fail("malformed end tag");
        ++pos_;
        return el;
      }
      if (starts("<!--")) {
        skip_to("-->");
      } else if (starts("<![CDATA[")) {
        const std::size_t b = pos_ + 9;
        skip_to("]]>");
        el.text.append(s_.substr(b, pos_ - 3 - b));
      } else if (starts("<?")) {
        skip_to("?>");
      } else if (s_[pos_] == '<') {
        el.children.push_back(element(depth + 1));
      } else {
        const std::size_t e = s_.find('<', pos_);
        const std::size_t stop = e == std::string_view::npos ? s_.size() : e;
        append_text(el.text, s_.substr(pos_, stop - pos_));
        pos_ = stop;
      }
    }
  }

  std::string file_;
  std::string_view s_;
  std::size_t pos_ = 0;
};

}  // namespace geotrack::io::detail
