// SPDX-License-Identifier: MIT
/// @file The error model: one exception type for bad input, a status enum for data outcomes,
/// and a precondition assertion with a replaceable handler.
#pragma once

#include <charconv>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace geotrack {

/// Root exception for bad configuration and unreadable or malformed input.
/// Messages name the file, line, field and offending value where they are known.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where in an input a value came from; every part is optional.
struct SourceLocation {
  std::string file;       ///< path of the input file ("" when not from a file)
  std::int64_t line = 0;  ///< 1-based line number (0 = unknown)
  std::string field;      ///< column or key name ("" = unknown)
};

/// A number as messages show it, one way everywhere: integers as they are, floating-point values
/// in the shortest form that reads back to the same value (0.1 as "0.1", 1e-9 as "1e-09"; never
/// std::to_string's fixed six decimals, which show 1e-9 as "0.000000"). Files that must
/// round-trip use core/numeric.hpp's formatters (python_repr, format_g with 17 digits).
template <class T>
requires std::is_arithmetic_v<T>
[[nodiscard]] std::string value_text(T v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_floating_point_v<T>) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  } else {
    return std::to_string(v);
  }
}

/// Builds the standard message "FILE:LINE: field 'F': WHAT (value 'V')" and returns an Error.
[[nodiscard]] inline Error make_error(const SourceLocation& where, std::string_view what, std::string_view value = {}) {
  std::ostringstream s;
  if (!where.file.empty()) {
    s << where.file;
    if (where.line > 0) s << ':' << where.line;
    s << ": ";
  }
  if (!where.field.empty()) s << "field '" << where.field << "': ";
  s << what;
  if (!value.empty()) s << " (value '" << value << "')";
  return Error(s.str());
}

/// Outcome of a data-dependent operation: not an error, a result the caller inspects.
enum class Status : std::uint8_t {
  ok = 0,
  empty_input,       ///< nothing to work on (empty frame, no boxes, no rows)
  too_few_features,  ///< a feature detector found too few keypoints
  too_few_matches,   ///< fewer correspondences than the minimal sample
  no_consensus,      ///< a robust fit found no model with enough support
  degenerate,        ///< degenerate geometry (collinear points, singular matrix, point at infinity)
  size_mismatch,     ///< inputs of incompatible sizes (a frame unlike the reference)
  not_available,     ///< the requested feature is not available in this build
  failed,            ///< an underlying library reported failure
};

[[nodiscard]] constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::empty_input:
      return "empty_input";
    case Status::too_few_features:
      return "too_few_features";
    case Status::too_few_matches:
      return "too_few_matches";
    case Status::no_consensus:
      return "no_consensus";
    case Status::degenerate:
      return "degenerate";
    case Status::size_mismatch:
      return "size_mismatch";
    case Status::not_available:
      return "not_available";
    case Status::failed:
      return "failed";
  }
  return "unknown";
}

/// Signature of the handler called when a GEOTRACK_ASSERT fails.
using AssertHandler = void (*)(const char* expr, const char* msg, const char* file, int line);

namespace detail {
[[noreturn]] inline void default_assert_handler(const char* expr, const char* msg, const char* file, int line) {
  std::ostringstream s;
  s << file << ':' << line << ": precondition failed: " << expr;
  if (msg && *msg) s << " (" << msg << ')';
  throw std::logic_error(s.str());
}
inline AssertHandler& assert_handler_slot() noexcept {
  static AssertHandler handler = nullptr;
  return handler;
}
inline void assert_failed(const char* expr, const char* msg, const char* file, int line) {
  if (AssertHandler h = assert_handler_slot()) h(expr, msg, file, line);
  default_assert_handler(expr, msg, file, line);
}
}  // namespace detail

/// Replaces the assertion handler (nullptr restores the default, which throws std::logic_error).
/// If a custom handler returns, the default handler runs after it. Not thread-safe: set it once
/// at start-up.
inline AssertHandler set_assert_handler(AssertHandler h) noexcept {
  AssertHandler old = detail::assert_handler_slot();
  detail::assert_handler_slot() = h;
  return old;
}

}  // namespace geotrack

/// Precondition check, on unless GEOTRACK_DISABLE_ASSERTS (or NDEBUG without
/// GEOTRACK_ENABLE_ASSERTS) is defined.
#if defined(GEOTRACK_DISABLE_ASSERTS) || (defined(NDEBUG) && !defined(GEOTRACK_ENABLE_ASSERTS))
#define GEOTRACK_ASSERT(expr, msg) ((void)0)
#else
#define GEOTRACK_ASSERT(expr, msg) \
  ((expr) ? (void)0 : ::geotrack::detail::assert_failed(#expr, msg, __FILE__, __LINE__))
#endif
