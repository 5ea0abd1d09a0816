// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the field parsers every text reader uses (core/text.hpp): parse_double and
/// parse_int against the C library in the "C" locale. Invariants: a field parse_double accepts is a
/// whole decimal number strtod reads to the same value (saturation included); a field parse_int
/// accepts is an integer strtod reads to the same value; split and split_fields return no more bytes than
/// they were given, and no empty field between blanks.
#include <clocale>
#include <cstdlib>

#include "fuzz_support.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const std::string_view s = fuzz::as_text(data, size);
  const std::string z(s);  // NUL-terminated for strtod (stops at an embedded NUL: such input is rejected below)
  const SourceLocation where{"f.txt", 1, "x"};
  auto reference = [&](double& out) {
    const std::string t(io::trim(s));
    if (t.find_first_of("xXpP") != std::string::npos || t.find('\0') != std::string::npos)
      return false;  // strtod's hex floats
    char* end = nullptr;
    out = std::strtod(t.c_str(), &end);
    return !t.empty() && end == t.c_str() + t.size();
  };
  fuzz::run("", [&] {
    const double v = io::parse_double(s, where);
    double r = 0;
    GEOTRACK_FUZZ_CHECK(reference(r), "parse_double accepted what strtod does not read whole: " + z);
    GEOTRACK_FUZZ_CHECK(fuzz::same(v, r, true), z + ": " + format_g(v, 17) + " vs strtod " + format_g(r, 17));
  });
  fuzz::run("", [&] {
    const std::int64_t v = io::parse_int(s, where);
    double r = 0;
    GEOTRACK_FUZZ_CHECK(reference(r), "parse_int accepted what strtod does not read whole: " + z);
    GEOTRACK_FUZZ_CHECK(std::abs(static_cast<double>(v) - r) <= std::abs(r) * 1e-15, z);
  });
  std::size_t kept = 0;
  for (auto f : io::split(s, ',')) kept += f.size();
  GEOTRACK_FUZZ_CHECK(kept <= s.size(), "");
  kept = 0;
  const bool blank_separated = s.find(',') == std::string_view::npos;
  for (auto f : io::split_fields(s)) {
    GEOTRACK_FUZZ_CHECK(!blank_separated || !f.empty(), "split_fields on blanks returned an empty field");
    kept += f.size();
  }
  GEOTRACK_FUZZ_CHECK(kept <= s.size(), "");
  return 0;
}
