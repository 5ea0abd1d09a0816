// SPDX-License-Identifier: MIT
/// @file The SIMD paths a kernel's tests run on this CPU: the portable path, then AVX2 and
/// AVX-512 where the CPU has them (the kernels' `is_supported`, found by argument-dependent lookup).
#pragma once

#include <vector>

namespace geotrack::test {

/// `Path::portable`, then `Path::avx2` and `Path::avx512` where `is_supported(path)`.
template <class Path>
std::vector<Path> supported_paths() {
  std::vector<Path> p{Path::portable};
  for (const Path s : {Path::avx2, Path::avx512})
    if (is_supported(s)) p.push_back(s);
  return p;
}

}  // namespace geotrack::test
