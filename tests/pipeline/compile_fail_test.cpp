// SPDX-License-Identifier: MIT
/// @file Must-not-compile test (errors, tier 1: compile time): a Pipeline over a type that is not an
/// ObjectDetector is rejected, and the compiler's message names the concept. The test runs the
/// compiler on tests/pipeline/compile_fail/not_a_detector.cpp itself, with a positive control.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "test_support.hpp"

namespace {
std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
/// Runs the compiler the tests were built with, with the include folders of the build (no
/// hard-coded layout).
int compile(const std::string& extra, const std::filesystem::path& log) {
  namespace d = geotrack::test::detail;
  const auto src = geotrack::test::source_dir();
  const std::string cmd = std::string("'") + d::configured_cxx_compiler() + "' -std=c++20 -fsyntax-only " + extra +
                          " -I'" + (src / "include").string() + "'" + d::configured_system_includes() + " '" +
                          (src / "tests/pipeline/compile_fail/not_a_detector.cpp").string() + "' > '" + log.string() +
                          "' 2>&1";
  return std::system(cmd.c_str());
}
}  // namespace

TEST_CASE("compile-fail: Pipeline over a non-detector does not compile and names ObjectDetector") {
  geotrack::test::TempDir dir;
  // Positive control: the same snippet with a real detector compiles (so a failure below is the
  // concept, not a broken command line).
  const int ok = compile("-DGEOTRACK_POSITIVE_CONTROL", dir / "ok.log");
  const std::string ok_log = read_text(dir / "ok.log");
  INFO(ok_log);
  REQUIRE(ok == 0);
  const int bad = compile("", dir / "bad.log");
  const std::string log = read_text(dir / "bad.log");
  INFO(log);
  CHECK(bad != 0);
  CHECK(log.find("ObjectDetector") != std::string::npos);
  CHECK(log.find("detect") != std::string::npos);
}

TEST_CASE("toolchains: every umbrella header compiles with Clang") {
  // README, "Supported toolchains": GCC builds everything; Clang must at least compile every
  // umbrella header (templates instantiated as the headers use them).
  std::string clang;
  for (const char* c : {"clang++-14", "clang++"})
    if (std::system((std::string("command -v ") + c + " > /dev/null 2>&1").c_str()) == 0) {
      clang = c;
      break;
    }
  if (clang.empty()) {
    std::cout << "GEOTRACK-SKIPPED: no clang++ on PATH (Debian clang-14)" << std::endl;
    return;
  }
  namespace d = geotrack::test::detail;
  geotrack::test::TempDir dir;
  const auto src = geotrack::test::source_dir();
  std::ofstream tu(dir / "all.cpp");
  for (const auto& e : std::filesystem::directory_iterator(src / "include/geotrack"))
    if (e.path().extension() == ".hpp") tu << "#include \"geotrack/" << e.path().filename().string() << "\"\n";
  tu << "int main() { return 0; }\n";
  tu.close();
  // The generated headers (the application layer's presets, the report's assets) too.
  const std::string cmd = clang + " -std=c++20 -fsyntax-only -Wall -I'" + (src / "include").string() + "' -I'" +
                          (geotrack::test::binary_dir() / "generated/include").string() + "'" +
                          d::configured_system_includes() + " '" + (dir / "all.cpp").string() + "' > '" +
                          (dir / "clang.log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string log = read_text(dir / "clang.log");
  INFO(log);
  CHECK(rc == 0);
  CHECK(log.find("error") == std::string::npos);
}
