// SPDX-License-Identifier: MIT
/// @file Floating-point helpers for code that must round exactly like another implementation:
/// `no_contract` keeps the compiler from fusing a multiply with the following add (FMA), which
/// would change the rounding (GCC contracts by default, also in vector intrinsics' code).
#pragma once

#include "geotrack/core/platform.hpp"

namespace geotrack::detail {

/// Keeps a floating-point value in a register so that the compiler cannot contract the
/// operation that produced it with the next one into a fused multiply-add.
template <class T>
inline T no_contract(T v) noexcept {
#if defined(__GNUC__) && GEOTRACK_X86
  __asm__("" : "+x"(v));
#elif defined(__GNUC__)
  __asm__("" : "+w"(v));
#else
  volatile T keep = v;
  v = keep;
#endif
  return v;
}

#if GEOTRACK_X86 && defined(__GNUC__)
/// The same for vector registers (AVX2 / AVX-512 paths).
__attribute__((target("avx2"))) inline __m256 no_contract_v(__m256 v) noexcept {
  __asm__("" : "+v"(v));
  return v;
}
__attribute__((target("avx2"))) inline __m256d no_contract_v(__m256d v) noexcept {
  __asm__("" : "+v"(v));
  return v;
}
__attribute__((target("avx512f"))) inline __m512 no_contract_v(__m512 v) noexcept {
  __asm__("" : "+v"(v));
  return v;
}
__attribute__((target("avx512f"))) inline __m512d no_contract_v(__m512d v) noexcept {
  __asm__("" : "+v"(v));
  return v;
}
#endif

}  // namespace geotrack::detail
