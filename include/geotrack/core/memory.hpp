// SPDX-License-Identifier: MIT
/// @file Peak resident memory of this process (Linux /proc), for reports on large-image work.
#pragma once

#include <fstream>
#include <string>

namespace geotrack {

/// Peak resident set size (VmHWM) in MiB, or -1 where /proc is not available.
[[nodiscard]] inline double peak_rss_mib() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
    std::getline(in, key);
  }
  return -1;
}

/// Resets the peak to the current resident size (Linux >= 4.0); false where not permitted.
inline bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  return static_cast<bool>(out);
}

}  // namespace geotrack
