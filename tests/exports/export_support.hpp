// SPDX-License-Identifier: MIT
/// @file Helpers of the export tests: shell commands, Python consumers (tests/exports/agree.py),
/// a provenance record for the geo-trax sample.
#pragma once

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "geotrack/exports/crs.hpp"
#include "geotrack/version.hpp"
#include "test_support.hpp"

namespace geotrack::test {
inline const char* kSample = "geotrax-U/results-full/U_video_cut.csv";

inline std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
/// Runs a shell command, output to `log`; returns the exit code.
inline int sh(const std::string& cmd, const std::filesystem::path& log) {
  const int rc = std::system((cmd + " > '" + log.string() + "' 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}
inline bool python_has(const std::string& module) {
  return std::system(("PYTHONPATH=/usr/share/sumo/tools /usr/bin/python3 -c 'import " + module + "' > /dev/null 2>&1")
                         .c_str()) == 0;
}
/// Runs tests/exports/agree.py; CHECKs it agrees and returns its summary line.
inline std::string agree(const TempDir& dir, const std::string& args) {
  const auto log = dir / "agree.log";
  const int rc = sh("PYTHONPATH=/usr/share/sumo/tools /usr/bin/python3 '" +
                        (source_dir() / "tests/exports/agree.py").string() + "' " + args,
                    log);
  const std::string out = file_text(log);
  INFO(out);
  CHECK(rc == 0);
  return out;
}
inline exports::Provenance provenance(const std::filesystem::path& csv) {
  exports::Provenance p;
  p.geotrack_version = GEOTRACK_VERSION_STRING;
  p.config_hash = "0123456789abcdef0123456789abcdef";
  p.source_video = "U_video_cut.mp4";
  p.source_csv = csv.filename().string();
  exports::set_crs(p, geo::epsg5186());
  p.fps = 29.97002997;
  return p;
}

}  // namespace geotrack::test
