// SPDX-License-Identifier: MIT
/// @file Helpers shared by the libFuzzer harnesses: the input as text or as a scratch file (the
/// readers take paths), splitting one input into several files, invariant checks that abort with
/// a message, and the exception policy (only geotrack::Error may leave a reader, and its message
/// must name the file).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

#include "geotrack/core/error.hpp"

namespace geotrack::fuzz {

/// The fuzzer's bytes as text (not NUL-terminated; may hold any byte).
[[nodiscard]] inline std::string_view as_text(const std::uint8_t* data, std::size_t size) noexcept {
  return {reinterpret_cast<const char*>(data), size};
}

/// A per-process scratch folder (under $TMPDIR, else /dev/shm when present, else /tmp), removed
/// at exit.
[[nodiscard]] inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path base = "/tmp";
    if (const char* t = std::getenv("TMPDIR"); t && *t)
      base = t;
    else if (std::filesystem::is_directory("/dev/shm"))
      base = "/dev/shm";
    auto d = base / ("geotrack-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes `bytes` to the scratch file `name` (overwritten on every call) and returns its path.
inline std::filesystem::path write_scratch(const std::string& name, std::string_view bytes) {
  const auto p = scratch_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write the scratch file %s\n", p.string().c_str());
    std::abort();
  }
  return p;
}

/// Splits the input at each line that is exactly `----` into at most `max_parts` parts (the last
/// part keeps the rest), for harnesses whose reader takes several files.
[[nodiscard]] inline std::vector<std::string_view> split_parts(std::string_view s, std::size_t max_parts) {
  std::vector<std::string_view> out;
  while (out.size() + 1 < max_parts) {
    const std::size_t p = s.find("\n----\n");
    if (p == std::string_view::npos) break;
    out.push_back(s.substr(0, p + 1));
    s.remove_prefix(p + 6);
  }
  out.push_back(s);
  return out;
}

/// Aborts with a message: an invariant of the harness does not hold (a finding).
[[noreturn]] inline void fail(const char* file, int line, const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "%s:%d: fuzz invariant violated: %s%s%s\n", file, line, what, detail.empty() ? "" : ": ",
               detail.c_str());
  std::abort();
}

/// Equal, counting NaN equal to NaN (and telling -0.0 from 0.0 only when `signed_zero`).
[[nodiscard]] inline bool same(double a, double b, bool signed_zero = false) noexcept {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  if (signed_zero && a == 0 && b == 0) return std::signbit(a) == std::signbit(b);
  return a == b;
}
template <class T>
[[nodiscard]] bool same(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if constexpr (std::is_floating_point_v<T>) {
      if (!same(static_cast<double>(a[i]), static_cast<double>(b[i]))) return false;
    } else if (!(a[i] == b[i])) {
      return false;
    }
  }
  return true;
}

/// Runs `f` (a reader and its invariant checks). A geotrack::Error is the documented outcome of
/// bad input: it is accepted when its message names `label` (the file, when not empty). Every
/// other exception escapes to libFuzzer, which reports it as a crash.
template <class F>
int run(const std::string& label, F&& f) {
  try {
    f();
  } catch (const Error& e) {
    if (!label.empty() && std::string_view(e.what()).find(label) == std::string_view::npos)
      fail(__FILE__, __LINE__, "an error message does not name the file", e.what());
  }
  return 0;
}

/// Runs `f` on text that geotrack wrote itself (a write-back of parsed input): any Error there is
/// a finding (the writer produced a file its own reader rejects).
template <class F>
auto must_parse(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    fail(__FILE__, __LINE__, what, e.what());
  }
}

}  // namespace geotrack::fuzz

/// Checks an invariant of a harness; aborts (a finding) with the condition's text when it fails.
#define GEOTRACK_FUZZ_CHECK(cond, detail)                                   \
  do {                                                                      \
    if (!(cond)) ::geotrack::fuzz::fail(__FILE__, __LINE__, #cond, detail); \
  } while (0)
