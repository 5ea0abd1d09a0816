// SPDX-License-Identifier: MIT
/// @file OrbPath: the instruction-set paths of geotrack's ORB (features/orb.hpp) and the run-time
/// check of which ones this CPU supports.
#pragma once

#include <cstdint>
#include <string_view>

#include "geotrack/core/platform.hpp"

namespace geotrack::features {

/// Instruction-set path of the ORB kernels (same results on every path).
enum class OrbPath : std::uint8_t {
  automatic,  ///< the fastest path this CPU supports (chosen at run time)
  avx512,     ///< AVX-512 F + BW + VL
  avx2,       ///< AVX2
  portable,   ///< plain C++
};

[[nodiscard]] constexpr std::string_view to_string(OrbPath p) noexcept {
  switch (p) {
    case OrbPath::automatic:
      return "automatic";
    case OrbPath::avx512:
      return "avx512";
    case OrbPath::avx2:
      return "avx2";
    case OrbPath::portable:
      return "portable";
  }
  return "unknown";
}

/// Whether this CPU (and build) can run `p`; `automatic` and `portable` always can.
[[nodiscard]] inline bool is_supported(OrbPath p) noexcept {
  switch (p) {
    case OrbPath::automatic:
    case OrbPath::portable:
      return true;
#if GEOTRACK_X86
    case OrbPath::avx512:
      return geotrack::detail::cpu_has_avx512_bw_vl();
    case OrbPath::avx2:
      return __builtin_cpu_supports("avx2");
#else
    default:
      return false;
#endif
  }
  return false;
}

/// The path `automatic` resolves to on this CPU.
[[nodiscard]] inline OrbPath best_orb_path() noexcept {
  if (is_supported(OrbPath::avx512)) return OrbPath::avx512;
  if (is_supported(OrbPath::avx2)) return OrbPath::avx2;
  return OrbPath::portable;
}

}  // namespace geotrack::features
