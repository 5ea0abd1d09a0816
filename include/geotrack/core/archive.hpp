// SPDX-License-Identifier: MIT
/// @file A small binary archive for checkpoints: little-endian fixed-width values, exact IEEE-754
/// bits for doubles, length-prefixed strings and vectors, named sections that are checked on
/// reading. A truncated or foreign archive is an Error naming the archive and the field, never a
/// crash or a silently wrong value. Standard library only.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack {

static_assert(std::endian::native == std::endian::little, "geotrack archives assume a little-endian machine");

/// Appends values to a byte buffer (write the buffer where you like: io::AtomicWriter for files).
class ArchiveWriter {
 public:
  /// Arithmetic values and enums, as their exact bytes (doubles keep every bit, NaN included).
  template <class T>
  requires(std::is_arithmetic_v<T> || std::is_enum_v<T>) void put(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  void put_bool(bool b) { put<std::uint8_t>(b ? 1 : 0); }
  void put_string(std::string_view s) {
    put<std::uint64_t>(s.size());
    buf_.append(s.data(), s.size());
  }
  /// Raw bytes with their length.
  void put_bytes(std::span<const unsigned char> b) {
    put<std::uint64_t>(b.size());
    buf_.append(reinterpret_cast<const char*>(b.data()), b.size());
  }
  /// A vector of arithmetic values (or of trivially copyable structs of them), length first.
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  /// Marks the start of a named part; the reader checks the name (catches a misaligned read).
  void section(std::string_view name) { put_string(name); }

  [[nodiscard]] const std::string& bytes() const noexcept { return buf_; }
  [[nodiscard]] std::string take() noexcept { return std::move(buf_); }

 private:
  std::string buf_;
};

/// Reads an ArchiveWriter's bytes back in the same order.
/// Every getter throws Error("<label>: field '<name>': ...") when the bytes run out or a
/// length is implausible.
class ArchiveReader {
 public:
  /// @param label names the archive in errors (its file path).
  ArchiveReader(std::string_view bytes, std::string label) : data_(bytes), label_(std::move(label)) {}

  template <class T>
  requires(std::is_arithmetic_v<T> || std::is_enum_v<T>) [[nodiscard]] T get(std::string_view field) {
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  [[nodiscard]] bool get_bool(std::string_view field) {
    const auto b = get<std::uint8_t>(field);
    if (b > 1) throw fail(field, "not a boolean", std::to_string(b));
    return b == 1;
  }
  [[nodiscard]] std::string get_string(std::string_view field) {
    const auto n = length(field, 1);
    std::string s(data_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  [[nodiscard]] std::vector<unsigned char> get_bytes(std::string_view field) {
    const auto n = length(field, 1);
    std::vector<unsigned char> b(n);
    if (n > 0) std::memcpy(b.data(), data_.data() + pos_, n);
    pos_ += n;
    return b;
  }
  template <class T>
  requires std::is_trivially_copyable_v<T>
  [[nodiscard]] std::vector<T> get_vector(std::string_view field) {
    const auto n = length(field, sizeof(T));
    std::vector<T> v(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  /// Checks that the next part is the section `name`. @throws Error naming both names.
  void section(std::string_view name) {
    const std::string got = get_string(name);
    if (got != name)
      throw fail(name, "archive section expected here, found '" + got + "' (corrupt or foreign checkpoint)");
  }

  [[nodiscard]] bool at_end() const noexcept { return pos_ == data_.size(); }
  /// Bytes not read yet.
  [[nodiscard]] std::size_t remaining() const noexcept { return data_.size() - pos_; }
  [[nodiscard]] std::size_t position() const noexcept { return pos_; }
  [[nodiscard]] const std::string& label() const noexcept { return label_; }
  /// An Error about `field` of this archive.
  [[nodiscard]] Error fail(std::string_view field, std::string_view what, std::string_view value = {}) const {
    return make_error({label_, 0, std::string(field)}, what, value);
  }

 private:
  void need(std::size_t n, std::string_view field) const {
    if (data_.size() - pos_ < n)
      throw fail(field, "archive ends early (truncated checkpoint): " + std::to_string(n) + " bytes needed at offset " +
                            std::to_string(pos_) + " of " + std::to_string(data_.size()));
  }
  std::size_t length(std::string_view field, std::size_t element) {
    const auto n = get<std::uint64_t>(field);
    if (n > (data_.size() - pos_) / element)
      throw fail(field, "length larger than the rest of the archive (corrupt checkpoint)", std::to_string(n));
    return static_cast<std::size_t>(n);
  }

  std::string_view data_;
  std::size_t pos_ = 0;
  std::string label_;
};

}  // namespace geotrack
