// SPDX-License-Identifier: MIT
/// @file A consumer of the installed or vendored geotrack headers: maps a box by a homography.
#include <geotrack/core.hpp>

#include <cstdio>

int main() {
  geotrack::Homography ref_from_cur = geotrack::Homography::Identity();
  ref_from_cur(0, 2) = 10.0;
  const auto mapped = geotrack::map_box(ref_from_cur, geotrack::Box{100, 50, 20, 10});
  if (!mapped || mapped.box.cx != 110.0) return 1;
  std::printf("geotrack consumer ok (version %s)\n", GEOTRACK_VERSION_STRING);
  return 0;
}
