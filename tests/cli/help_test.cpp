// SPDX-License-Identifier: MIT
/// @file Every option of every geotrack subcommand has help text that states its default (or is
/// required; flags are off unless given), checked on the help output of the built program.
#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <sstream>

#include "cli_support.hpp"

using namespace geotrack;

namespace {
std::vector<std::string> subcommands(const std::string& top_help) {
  // CLI11 lists them under "Subcommands:" as "  name   description".
  std::vector<std::string> out;
  std::istringstream in(top_help);
  std::string line;
  bool on = false;
  while (std::getline(in, line)) {
    if (line.rfind("Subcommands:", 0) == 0) {
      on = true;
      continue;
    }
    if (!on || line.size() < 3 || line[0] != ' ') continue;
    std::istringstream w(line);
    std::string name;
    w >> name;
    if (!name.empty()) out.push_back(name);
  }
  return out;
}
std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

TEST_CASE("cli: every option of every subcommand documents its default") {
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  REQUIRE(test::run_geotrack("--help", dir / "top.log") == 0);
  const auto cmds = subcommands(test::slurp(dir / "top.log"));
  REQUIRE(cmds.size() >= 6);
  for (const char* mine : {"extract", "batch", "visualize", "config"})
    CHECK(std::find(cmds.begin(), cmds.end(), mine) != cmds.end());
  for (const auto& c : cmds) {
    CAPTURE(c);
    REQUIRE(test::run_geotrack(c + " --help", dir / (c + ".log")) == 0);
    std::istringstream in(test::slurp(dir / (c + ".log")));
    std::string line, option, text;
    bool value_type = false;
    bool in_options = false;
    auto check_option = [&] {
      if (option.empty() || option.find("--help") != std::string::npos) return;
      // A flag (no value type after its name, e.g. `--dry-run   Print ...`) is off unless given.
      if (!value_type) return;
      const std::string t = lower(text);
      INFO("option: " << option << " | help: " << text);
      CHECK((t.find("default") != std::string::npos || t.find("required") != std::string::npos));
    };
    while (std::getline(in, line)) {
      if (line.rfind("Options:", 0) == 0 || line.rfind("Positionals:", 0) == 0) {
        in_options = line.rfind("Options:", 0) == 0;
        continue;
      }
      if (!in_options) continue;
      if (line.rfind("  -", 0) == 0) {
        check_option();
        const auto end = line.find(' ', 2);
        option = line.substr(2, end - 2);
        text = line;
        const auto next = line.find_first_not_of(' ', end);
        value_type = next != std::string::npos && next < 30 && std::isupper(static_cast<unsigned char>(line[next])) &&
                     std::isupper(static_cast<unsigned char>(line[next + 1]));
      } else if (line.rfind("      ", 0) == 0) {
        text += line;  // continuation
      } else if (!line.empty() && line[0] != ' ') {
        in_options = false;
      }
    }
    check_option();
  }
}
