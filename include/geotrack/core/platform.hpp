// SPDX-License-Identifier: MIT
/// @file The instruction-set facts the SIMD kernels share: `GEOTRACK_X86` (1 on x86 / x86-64,
/// where <immintrin.h> is included) and the run-time CPU checks several kernels ask alike.
#pragma once

#if !defined(GEOTRACK_X86)
#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#define GEOTRACK_X86 1
#else
#define GEOTRACK_X86 0
#endif
#endif

#if GEOTRACK_X86
#include <immintrin.h>
#endif

namespace geotrack::detail {

/// Whether this CPU (and build) has AVX-512 F + BW + VL (the ORB kernels, the campaign's warp).
[[nodiscard]] inline bool cpu_has_avx512_bw_vl() noexcept {
#if GEOTRACK_X86 && defined(__GNUC__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
#else
  return false;
#endif
}

}  // namespace geotrack::detail
