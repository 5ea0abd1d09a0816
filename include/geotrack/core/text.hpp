// SPDX-License-Identifier: MIT
/// @file Text-file plumbing shared by every reader and writer: line-numbered reading, field
/// splitting and parsing with errors that name file, line, field and value, and atomic writes
/// (temporary file + rename, so nothing already written is lost or half-written), and markup
/// escaping. In namespace geotrack, with `io::` names kept for the readers' call sites.
#pragma once

#include <cerrno>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack {

/// Reads a whole file. @throws Error naming the file when it cannot be opened or read.
[[nodiscard]] inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw make_error({path.string()}, "cannot open file for reading");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw make_error({path.string()}, "read error");
  return s.str();
}

/// Writes to `path` through a temporary sibling file renamed into place by `commit()`.
/// If the writer is destroyed without commit (an exception, a crash of the caller's logic), the
/// temporary file is removed and `path` keeps its old content. Every writer has its own temporary
/// name (`<path>.tmp.<pid>.<n>.<clock ticks>`), so writers of the same path in several threads or
/// processes (also on other hosts of a shared file system) never write into each other's file;
/// the last commit wins.
class AtomicWriter {
 public:
  explicit AtomicWriter(std::filesystem::path path) : path_(std::move(path)) {
    static std::atomic<std::uint64_t> serial{0};
    char suffix[64];
    std::snprintf(suffix, sizeof suffix, ".tmp.%ld.%llu.%llx", static_cast<long>(::getpid()),
                  static_cast<unsigned long long>(serial.fetch_add(1, std::memory_order_relaxed)),
                  static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count()));
    tmp_ = path_;
    tmp_ += suffix;
    if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path());
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw make_error({tmp_.string()}, "cannot open file for writing");
  }
  AtomicWriter(const AtomicWriter&) = delete;
  AtomicWriter& operator=(const AtomicWriter&) = delete;
  ~AtomicWriter() {
    if (!committed_) {
      out_.close();
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  [[nodiscard]] std::ostream& stream() noexcept { return out_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  /// Flushes, closes and renames the temporary file onto the target. @throws Error on I/O failure
  /// (a full disk, a file-size limit: the message names the file and the system's reason); the
  /// temporary file is then removed by the destructor and `path` keeps its old content.
  void commit() {
    int e = out_ ? 0 : errno;  // a buffered write already failed: errno still holds its reason
    if (out_) {
      errno = 0;
      out_.flush();
      if (out_) out_.close();
      if (!out_) e = errno;
    }
    if (!out_) {
      throw make_error({path_.string()}, std::string("write error") +
                                             (e ? ": " + std::generic_category().message(e) : std::string()) +
                                             " (the previous content is kept)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw make_error({path_.string()}, "cannot rename temporary file into place: " + ec.message());
    committed_ = true;
  }

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `content` to `path` atomically.
inline void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  AtomicWriter w(path);
  w.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  w.commit();
}

/// Iterates the lines of a text held in memory, tracking 1-based line numbers; strips carriage returns.
class LineReader {
 public:
  /// Reads the file now. @throws Error when it cannot be read.
  explicit LineReader(const std::filesystem::path& path) : file_(path.string()), text_(read_file(path)) {}
  LineReader(std::string file_label, std::string text) : file_(std::move(file_label)), text_(std::move(text)) {}

  /// Next line without its terminator; false at the end of the text.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string::npos ? text_.size() : end;
    line = std::string_view(text_).substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end == std::string::npos ? text_.size() : end + 1;
    ++line_;
    return true;
  }
  [[nodiscard]] std::int64_t line_number() const noexcept { return line_; }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  /// Location of the current line, with an optional field name.
  [[nodiscard]] SourceLocation where(std::string field = {}) const { return {file_, line_, std::move(field)}; }
  /// True when the whole text ended without a final newline (a possibly truncated file).
  [[nodiscard]] bool ends_without_newline() const noexcept { return !text_.empty() && text_.back() != '\n'; }

 private:
  std::string file_;
  std::string text_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 0;
};

[[nodiscard]] inline std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

/// Splits on `sep` and trims each field (empty fields are kept).
[[nodiscard]] inline std::vector<std::string_view> split(std::string_view line, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t p = line.find(sep, start);
    out.push_back(trim(line.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start)));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

/// Splits on runs of blanks (spaces, tabs); no empty fields.
[[nodiscard]] inline std::vector<std::string_view> split_blanks(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

/// Splits on commas when the line has any, else on runs of blanks (MOT/YOLO files accept both).
[[nodiscard]] inline std::vector<std::string_view> split_fields(std::string_view line) {
  if (line.find(',') != std::string_view::npos) return split(line, ',');
  return split_blanks(line);
}

namespace detail {
/// Start of the number after an optional '+' (from_chars takes no '+'); nullptr for a second sign
/// ("+-3", "++3"), which from_chars would otherwise read as the number after it.
[[nodiscard]] inline const char* after_plus(std::string_view f) noexcept {
  if (f.empty() || f.front() != '+') return f.data();
  if (f.size() > 1 && (f[1] == '+' || f[1] == '-')) return nullptr;
  return f.data() + 1;
}
/// The value of a decimal number that from_chars found out of range, the way Python's float()
/// saturates it: +-inf when it overflows, +-0 when it underflows. No strtod: it depends on the
/// C locale (a ',' decimal point would stop it at the '.').
[[nodiscard]] inline double saturated(std::string_view t) noexcept {
  const bool neg = !t.empty() && t.front() == '-';
  if (neg) t.remove_prefix(1);
  // Decimal exponent of the first non-zero digit: its position relative to the point + the exponent.
  long long lead = 0;  // digits before the point, after leading zeros; or -(zeros after the point) - 1
  std::size_t i = 0;
  bool seen_nonzero = false, after_point = false;
  long long zeros_after_point = 0;
  for (; i < t.size() && t[i] != 'e' && t[i] != 'E'; ++i) {
    if (t[i] == '.') {
      after_point = true;
      continue;
    }
    if (!seen_nonzero && t[i] == '0') {
      zeros_after_point += after_point;
      continue;
    }
    if (!seen_nonzero)
      lead = after_point ? -zeros_after_point - 1 : 0, seen_nonzero = true;
    else if (!after_point)
      ++lead;
  }
  long long exp10 = 0;
  if (i < t.size()) {
    ++i;
    const bool eneg = i < t.size() && t[i] == '-';
    if (i < t.size() && (t[i] == '-' || t[i] == '+')) ++i;
    for (; i < t.size() && exp10 < 1000000; ++i) exp10 = exp10 * 10 + (t[i] - '0');
    if (eneg) exp10 = -exp10;
  }
  const double mag = seen_nonzero && lead + exp10 >= 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return neg ? -mag : mag;
}
}  // namespace detail

/// Parses a floating-point field like Python's float(): decimal or exponent notation, an optional
/// sign, `nan`, `inf`, `infinity`; a value beyond the double range saturates to +-inf (overflow) or
/// +-0 (underflow). Independent of the C locale. Empty fields, a second sign ("+-3") and trailing
/// text are errors. @throws Error naming `where` and the value.
[[nodiscard]] inline double parse_double(std::string_view field, const SourceLocation& where) {
  const std::string_view f = trim(field);
  if (f.empty()) throw make_error(where, "expected a number, found an empty field");
  const char* first = detail::after_plus(f);
  const char* const last = f.data() + f.size();
  if (first == nullptr) throw make_error(where, "not a number", f);
  double v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ptr != last || (ec != std::errc() && ec != std::errc::result_out_of_range))
    throw make_error(where, "not a number", f);
  if (ec == std::errc::result_out_of_range)
    return detail::saturated(std::string_view(first, static_cast<std::size_t>(last - first)));
  return v;
}

/// Parses an integer field; accepts an integral float such as `3.0` (NumPy writes those).
/// @throws Error naming `where` and the value.
[[nodiscard]] inline std::int64_t parse_int(std::string_view field, const SourceLocation& where) {
  const std::string_view f = trim(field);
  if (f.empty()) throw make_error(where, "expected an integer, found an empty field");
  std::int64_t v = 0;
  const char* first = detail::after_plus(f);
  if (first == nullptr) throw make_error(where, "not an integer", f);
  const auto [ptr, ec] = std::from_chars(first, f.data() + f.size(), v);
  if (ec == std::errc() && ptr == f.data() + f.size()) return v;
  const double d = parse_double(f, where);
  if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 9.0e15) throw make_error(where, "not an integer", f);
  return static_cast<std::int64_t>(d);
}

/// Splits a size written "WxH" (a frame or image size such as `3840x2160`) at its first 'x' into
/// the width and height fields, untrimmed and unparsed. @throws Error naming `where`, with
/// `message` and the text, when it has no 'x'.
[[nodiscard]] inline std::pair<std::string_view, std::string_view> split_wxh(
    std::string_view s, const SourceLocation& where, std::string_view message = "expected WxH") {
  const auto x = s.find('x');
  if (x == std::string_view::npos) throw make_error(where, message, s);
  return {s.substr(0, x), s.substr(x + 1)};
}

/// "WxH" -> (W, H), each field by parse_double (no range check: the caller's).
/// @throws Error naming `where`: `message` without an 'x', parse_double's for a bad number.
[[nodiscard]] inline std::pair<double, double> parse_wxh(std::string_view s, const SourceLocation& where,
                                                         std::string_view message = "expected WxH") {
  const auto [w, h] = split_wxh(s, where, message);
  const double width = parse_double(w, where);
  return {width, parse_double(h, where)};
}

/// "WxH" -> (W, H), each field by parse_int (no range check: the caller's).
/// @throws Error naming `where`: `message` without an 'x', parse_int's for a bad number.
[[nodiscard]] inline std::pair<std::int64_t, std::int64_t> parse_wxh_int(std::string_view s,
                                                                         const SourceLocation& where,
                                                                         std::string_view message = "expected WxH") {
  const auto [w, h] = split_wxh(s, where, message);
  const std::int64_t width = parse_int(w, where);
  return {width, parse_int(h, where)};
}

/// Escapes &, <, >, " for HTML and XML text and attributes.
[[nodiscard]] inline std::string markup_escape(std::string_view s) {
  std::string o;
  for (const char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

/// The names under io::, where they lived before core/ (hundreds of call sites say io::).
namespace io {
using geotrack::AtomicWriter;
using geotrack::LineReader;
using geotrack::parse_double;
using geotrack::parse_int;
using geotrack::parse_wxh;
using geotrack::parse_wxh_int;
using geotrack::read_file;
using geotrack::split;
using geotrack::split_blanks;
using geotrack::split_fields;
using geotrack::split_wxh;
using geotrack::trim;
using geotrack::write_file_atomic;
}  // namespace io

}  // namespace geotrack
