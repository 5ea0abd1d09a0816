// SPDX-License-Identifier: MIT
/// @file Tests of line-numbered reading, field parsing errors and atomic writes.
#include <doctest/doctest.h>

#include <clocale>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <thread>

#include "geotrack/core/text.hpp"
#include "test_support.hpp"

using namespace geotrack;

TEST_CASE("LineReader numbers lines and strips CR") {
  io::LineReader r("mem.txt", "a,b\r\n\nc");
  std::string_view line;
  REQUIRE(r.next(line));
  CHECK(line == "a,b");
  CHECK(r.line_number() == 1);
  REQUIRE(r.next(line));
  CHECK(line.empty());
  REQUIRE(r.next(line));
  CHECK(line == "c");
  CHECK(r.line_number() == 3);
  CHECK(r.ends_without_newline());
  CHECK_FALSE(r.next(line));
}

TEST_CASE("Fields split on commas or blanks and parse with located errors") {
  CHECK(io::split_fields("1, 2,3").size() == 3);
  CHECK(io::split_fields("1  2\t3").size() == 3);
  CHECK(io::split("a,,b", ',').size() == 3);
  const SourceLocation where{"dets.txt", 4, "score"};
  CHECK(io::parse_double("0.25", where) == 0.25);
  CHECK(std::isnan(io::parse_double("nan", where)));
  CHECK(io::parse_int("3.0", where) == 3);
  try {
    (void)io::parse_double("0.2x", where);
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == "dets.txt:4: field 'score': not a number (value '0.2x')");
  }
  CHECK_THROWS_AS((void)io::parse_int("2.5", where), Error);
  CHECK_THROWS_AS((void)io::parse_double("", where), Error);
}

TEST_CASE("AtomicWriter replaces the file only on commit") {
  test::TempDir dir;
  const auto path = dir / "out.txt";
  io::write_file_atomic(path, "old\n");
  {
    io::AtomicWriter w(path);
    w.stream() << "partial";
    // destroyed without commit: as if an exception had interrupted the writer
  }
  CHECK(io::read_file(path) == "old\n");
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path()), {}) == 1);
  {
    io::AtomicWriter w(path);
    w.stream() << "new\n";
    w.commit();
  }
  CHECK(io::read_file(path) == "new\n");
  CHECK_THROWS_AS((void)io::read_file(dir / "missing.txt"), Error);
}

TEST_CASE("Numbers: a second sign is rejected and out-of-range values saturate like Python's float()") {
  const SourceLocation where{"dets.txt", 2, "w"};
  // from_chars after a skipped '+' read "-3": "+-3" parsed as -3.
  CHECK_THROWS_WITH_AS((void)io::parse_double("+-3", where), "dets.txt:2: field 'w': not a number (value '+-3')",
                       Error);
  CHECK_THROWS_AS((void)io::parse_double("++3", where), Error);
  CHECK_THROWS_AS((void)io::parse_int("+-3", where), Error);
  CHECK_THROWS_AS((void)io::parse_int("+", where), Error);
  CHECK(io::parse_double("+3", where) == 3);
  CHECK(io::parse_int("+7", where) == 7);
  CHECK(std::isnan(io::parse_double("+nan", where)));
  // The overflow fallback ignored trailing text: "1e999abc" was inf.
  CHECK_THROWS_AS((void)io::parse_double("1e999abc", where), Error);
  CHECK_THROWS_AS((void)io::parse_double("1e-999 x", where), Error);
  CHECK_THROWS_AS((void)io::parse_int("1e999abc", where), Error);
  // Saturation as float(): overflow -> +-inf, underflow -> +-0 (denormals are exact).
  CHECK(io::parse_double("1e999", where) == std::numeric_limits<double>::infinity());
  CHECK(io::parse_double("-123.4e400", where) == -std::numeric_limits<double>::infinity());
  CHECK(io::parse_double("+0.0000001e-320", where) == 0.0);
  CHECK(std::signbit(io::parse_double("-1e-400", where)));
  CHECK(io::parse_double("-1e-400", where) == 0.0);
  CHECK(io::parse_double("1e-320", where) > 0);
  CHECK(io::parse_double("0.000e9999999999999999999", where) == 0.0);
  CHECK(io::parse_double("1e-323", where) == std::numeric_limits<double>::denorm_min() * 2);
}

TEST_CASE("Numbers do not depend on the C locale") {
  // A locale whose decimal point is ',' made the strtod fallback stop at the '.': "1.5e-400" was 1.
  // A locale with only LC_NUMERIC defined (the other categories default), compiled by localedef.
  test::TempDir dir;
  {
    std::ofstream def(dir / "comma.def");
    def << "comment_char %\nescape_char /\nLC_NUMERIC\ndecimal_point \",\"\nthousands_sep \".\"\ngrouping 3;3\nEND "
           "LC_NUMERIC\n";
  }
  const std::string cmd = "localedef -c -i '" + (dir / "comma.def").string() + "' -f UTF-8 '" +
                          (dir / "xx_XX.UTF-8").string() + "' >/dev/null 2>&1";
  const char* old_path = std::getenv("LOCPATH");
  const std::string saved_path = old_path ? old_path : "";
  const std::string saved_locale = std::setlocale(LC_NUMERIC, nullptr);
  (void)std::system(cmd.c_str());  // exits 1 for the missing categories; the locale is written anyway
  ::setenv("LOCPATH", dir.path().c_str(), 1);
  const char* loc = std::setlocale(LC_NUMERIC, "xx_XX.UTF-8");
  if (loc == nullptr) {
    MESSAGE("localedef is not available or its locale does not load: the locale case is not checked");
  } else {
    const SourceLocation where{"f.txt", 1, "x"};
    REQUIRE(std::strtod("2.5", nullptr) == 2.0);  // the locale is active: the C library stops at the '.'
    CHECK(io::parse_double("1.5e-400", where) == 0.0);
    CHECK(io::parse_double("2.5e400", where) == std::numeric_limits<double>::infinity());
    CHECK(io::parse_double("2.5", where) == 2.5);
    CHECK(io::parse_int("3.0", where) == 3);
  }
  std::setlocale(LC_NUMERIC, saved_locale.c_str());
  if (old_path)
    ::setenv("LOCPATH", saved_path.c_str(), 1);
  else
    ::unsetenv("LOCPATH");
}

TEST_CASE("AtomicWriter: writers of one path in several threads never share a temporary file") {
  // Regression: the temporary name was `<path>.tmp.<pid>`, so two threads writing
  // the same path truncated each other's temporary file and one rename failed.
  test::TempDir dir;
  const auto path = dir / "shared.txt";
  const std::string a(1 << 16, 'a'), b(1 << 16, 'b');
  for (int round = 0; round < 50; ++round) {
    std::atomic<int> failures{0};
    const auto writer = [&](const std::string& text) {
      try {
        io::AtomicWriter w(path);
        w.stream() << text;
        w.commit();
      } catch (const Error&) {
        ++failures;
      }
    };
    std::thread t1(writer, std::cref(a)), t2(writer, std::cref(b));
    t1.join(), t2.join();
    REQUIRE(failures == 0);
    const std::string got = io::read_file(path);
    CHECK((got == a || got == b));  // one whole file, never a mixture
  }
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path()), {}) == 1);  // no temporary left
}

TEST_CASE("parse_wxh: sizes written WxH and errors naming the option") {
  const SourceLocation where{"", 0, "--size"};
  CHECK(io::parse_wxh("3840x2160", where) == std::pair<double, double>{3840.0, 2160.0});
  CHECK(io::parse_wxh("7.5x0.25", where) == std::pair<double, double>{7.5, 0.25});
  CHECK(io::parse_wxh_int("1920x1080", where) == std::pair<std::int64_t, std::int64_t>{1920, 1080});
  CHECK(io::split_wxh("12x", where) == std::pair<std::string_view, std::string_view>{"12", ""});
  const auto message = [&](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string none = message([&] { (void)io::parse_wxh("1920*1080", where, "expected WxH such as 1920x1080"); });
  CHECK(none.find("--size") != std::string::npos);
  CHECK(none.find("expected WxH such as 1920x1080") != std::string::npos);
  CHECK(none.find("1920*1080") != std::string::npos);
  CHECK_THROWS_AS((void)io::parse_wxh("ax2", where), Error);
  CHECK_THROWS_AS((void)io::parse_wxh("2x", where), Error);
  CHECK_THROWS_AS((void)io::parse_wxh_int("1920.5x1080", where), Error);
  CHECK(message([&] { (void)io::parse_wxh_int("1920xabc", where); }).find("abc") != std::string::npos);
}
