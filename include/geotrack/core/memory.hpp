// SPDX-License-Identifier: MIT
/// @file Peak resident memory of this process (Linux /proc), for reports on large-image work, and
/// the allocator setting that keeps frame-sized buffers in the heap between frames.
#pragma once

#include <algorithm>
#include <cstddef>
#include <fstream>
#include <string>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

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

/// Makes glibc's malloc keep frame-sized blocks (up to `max_block` bytes, capped at glibc's
/// limit of 32 MiB on 64-bit) in the heap when they are freed, instead of returning them to the
/// kernel with munmap and faulting fresh zeroed pages in on the next frame. Video work allocates
/// and frees the same few frame-sized buffers every frame (OpenCV's ORB builds its pyramid anew on
/// every call); with glibc's dynamic defaults a 4K registration takes ~20 000 page faults per frame
/// and a third of its CPU time in the kernel (docs/performance.md). Process-wide: call it once at
/// start-up in a program that processes video (the geotrack program and the benchmarks do).
/// Returns false where the C library is not glibc or refused the setting.
inline bool keep_frame_buffers_in_heap(std::size_t max_block = std::size_t{32} << 20) {
#if defined(__GLIBC__)
  constexpr std::size_t glibc_max = std::size_t{4} * 1024 * 1024 * sizeof(long);
  const int threshold = static_cast<int>(std::min(max_block, glibc_max));
  const bool mmap_ok = mallopt(M_MMAP_THRESHOLD, threshold) == 1;
  const bool trim_ok = mallopt(M_TRIM_THRESHOLD, 8 * threshold) == 1;
  return mmap_ok && trim_ok;
#else
  (void)max_block;
  return false;
#endif
}

}  // namespace geotrack
