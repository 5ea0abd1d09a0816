// SPDX-License-Identifier: MIT
/// @file The kernels of geotrack's ORB (features/orb.hpp), each in a portable, an AVX2 and an
/// AVX-512 (F + BW) version with identical results: FAST-9 scores of a row, 3 x 3 non-maximum
/// suppression of a row, the Harris sums of a 7 x 7 block, the intensity-centroid moments of the
/// circular 31 x 31 patch, and the 256 rotated rBRIEF tests of a keypoint. Integer kernels are
/// exact by construction; the one floating-point step (rotating the test pattern) is written so
/// that no compiler can fuse its multiply and subtract (an FMA would change the rounding).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "geotrack/features/detail/orb_pattern.hpp"
#include "geotrack/features/orb_path.hpp"

#if GEOTRACK_X86
#include <immintrin.h>
#endif

#include "geotrack/core/fp_exact.hpp"

// GCC 12 reports the AVX-512 intrinsics' own placeholder (_mm512_undefined) operands as
// uninitialised once they are inlined into these kernels (false positives).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace geotrack::features::detail {

/// Half the ORB patch (31 x 31): the radius of the orientation disc.
inline constexpr int kOrbHalfPatch = 15;
/// ceil(15 * sqrt(2)) = 22 (OpenCV's descPatchSize): the smallest edge threshold accepted.
inline constexpr int kOrbDescRadius = 22;
/// Largest |offset| a rotated test reaches: |(x, y)| <= 13 sqrt(2) = 18.4, rounded: 18.
inline constexpr int kOrbTestReach = 18;

/// The FAST-9 circle of radius 3 (Bresenham, 16 pixels) in circular order, as (dx, dy).
inline constexpr std::array<std::array<int, 2>, 16> kFastCircle = {{{0, 3},
                                                                    {1, 3},
                                                                    {2, 2},
                                                                    {3, 1},
                                                                    {3, 0},
                                                                    {3, -1},
                                                                    {2, -2},
                                                                    {1, -3},
                                                                    {0, -3},
                                                                    {-1, -3},
                                                                    {-2, -2},
                                                                    {-3, -1},
                                                                    {-3, 0},
                                                                    {-3, 1},
                                                                    {-2, 2},
                                                                    {-1, 3}}};

using geotrack::detail::no_contract;  // core/fp_exact.hpp

/// Row end of the circular patch: umax[v] = the largest |u| of row v (v = 0..15), symmetric in u
/// and v (the disc of radius 15 as ORB's intensity centroid uses it).
[[nodiscard]] inline std::array<int, kOrbHalfPatch + 2> orb_umax() {
  std::array<int, kOrbHalfPatch + 2> umax{};
  const int h = kOrbHalfPatch;
  const int vmax = static_cast<int>(std::floor(h * std::sqrt(2.f) / 2 + 1));
  const int vmin = static_cast<int>(std::ceil(h * std::sqrt(2.f) / 2));
  for (int v = 0; v <= vmax; ++v)
    umax[v] = static_cast<int>(std::nearbyint(std::sqrt(static_cast<double>(h * h - v * v))));
  for (int v = h, v0 = 0; v >= vmin; --v) {  // mirror the octant so that the disc is symmetric
    while (umax[v0] == umax[v0 + 1]) ++v0;
    umax[v] = v0;
    ++v0;
  }
  return umax;
}

/// One kernel call's view of an 8-bit image.
struct ImageView {
  const std::uint8_t* data = nullptr;
  std::ptrdiff_t step = 0;  ///< bytes per row
  int width = 0, height = 0;
  [[nodiscard]] const std::uint8_t* row(int y) const noexcept { return data + y * step; }
};

/// Pixel offsets of the FAST circle for a row stride.
[[nodiscard]] inline std::array<std::ptrdiff_t, 16> fast_offsets(std::ptrdiff_t step) noexcept {
  std::array<std::ptrdiff_t, 16> o{};
  for (std::size_t k = 0; k < 16; ++k) o[k] = kFastCircle[k][0] + kFastCircle[k][1] * step;
  return o;
}

// ------------------------------------------------------------------------------------------------
// FAST-9 score. With d+_k = max(I_k - I_p, 0) and d-_k = max(I_p - I_k, 0) over the circle,
// M = max over the 16 arcs of 9 contiguous pixels of max(min d+, min d-); p is a corner when
// M > t, and its score is M - 1 (the largest threshold at which it is still a corner, minus one:
// FAST's score as OpenCV stores it), else 0. Arc minima by doubling: min over 2, 4, 8, then 9.

inline void fast_scores_portable(const ImageView& im, int y, int x0, int x1, int t, std::uint8_t* out) {
  const auto off = fast_offsets(im.step);
  const std::uint8_t* r = im.row(y);
  for (int x = x0; x < x1; ++x) {
    const std::uint8_t* p = r + x;
    const int c = p[0];
    // Every arc of 9 holds pixel 0 or 8 and pixel 4 or 12: test those four first.
    const int hi = c + t, lo = c - t;
    const int p0 = p[off[0]], p4 = p[off[4]], p8 = p[off[8]], p12 = p[off[12]];
    const bool bright = (p0 > hi || p8 > hi) && (p4 > hi || p12 > hi);
    const bool dark = (p0 < lo || p8 < lo) && (p4 < lo || p12 < lo);
    if (!bright && !dark) {
      out[x] = 0;
      continue;
    }
    int best = 0;
    for (int pol = 0; pol < 2; ++pol) {
      if (!(pol == 0 ? bright : dark)) continue;  // that kind cannot be a corner
      int d[16];
      for (int k = 0; k < 16; ++k) {
        const int v = p[off[static_cast<std::size_t>(k)]];
        d[k] = std::max(pol == 0 ? v - c : c - v, 0);
      }
      int m2[16], m4[16];
      for (int k = 0; k < 16; ++k) m2[k] = std::min(d[k], d[(k + 1) & 15]);
      for (int k = 0; k < 16; ++k) m4[k] = std::min(m2[k], m2[(k + 2) & 15]);
      for (int k = 0; k < 16; ++k) best = std::max(best, std::min(std::min(m4[k], m4[(k + 4) & 15]), d[(k + 8) & 15]));
    }
    out[x] = static_cast<std::uint8_t>(best > t ? best - 1 : 0);
  }
}

/// 3 x 3 non-maximum suppression of row y of a score image (rows y-1, y, y+1 given): calls
/// `emit(x)` in increasing x for every x in [x0, x1) whose score is strictly greater than its 8
/// neighbours' (hence > 0) and whose mask byte is non-zero (mask may be null).
template <class Emit>
inline void fast_nms_portable(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* down,
                              const std::uint8_t* mask, int x0, int x1, Emit&& emit) {
  for (int x = x0; x < x1; ++x) {
    const int s = mid[x];
    if (s == 0) continue;
    if (s > mid[x - 1] && s > mid[x + 1] && s > up[x - 1] && s > up[x] && s > up[x + 1] && s > down[x - 1] &&
        s > down[x] && s > down[x + 1] && (!mask || mask[x] != 0))
      emit(x);
  }
}

// ------------------------------------------------------------------------------------------------
// Harris sums over the 7 x 7 block centred on (x, y) of the 3 x 3 Sobel gradients:
// a = sum Ix^2, b = sum Iy^2, c = sum Ix Iy (integers, exact).

struct HarrisSums {
  int a = 0, b = 0, c = 0;
};

inline HarrisSums harris_sums_portable(const ImageView& im, int x, int y) {
  HarrisSums s;
  const std::ptrdiff_t st = im.step;
  for (int dy = -3; dy <= 3; ++dy) {
    const std::uint8_t* p = im.row(y + dy) + x;
    for (int dx = -3; dx <= 3; ++dx) {
      const std::uint8_t* q = p + dx;
      const int ix = (q[1] - q[-1]) * 2 + (q[-st + 1] - q[-st - 1]) + (q[st + 1] - q[st - 1]);
      const int iy = (q[st] - q[-st]) * 2 + (q[st - 1] - q[-st - 1]) + (q[st + 1] - q[-st + 1]);
      s.a += ix * ix;
      s.b += iy * iy;
      s.c += ix * iy;
    }
  }
  return s;
}

/// The Harris response from its sums, in OpenCV's float evaluation order (blockSize 7, k = 0.04).
[[nodiscard]] inline float harris_response(const HarrisSums& s) noexcept {
  constexpr float k = 0.04f;
  const float scale = 1.f / (static_cast<float>((1 << 2) * 7) * 255.f);
  const float scale4 = no_contract(no_contract(no_contract(scale * scale) * scale) * scale);
  const auto fa = static_cast<float>(s.a), fb = static_cast<float>(s.b), fc = static_cast<float>(s.c);
  const float ab = no_contract(fa * fb);
  const float cc = no_contract(fc * fc);
  const float sum = fa + fb;
  const float ks = no_contract(no_contract(k * sum) * sum);
  const float det = no_contract(ab - cc);
  return no_contract(det - ks) * scale4;
}

// ------------------------------------------------------------------------------------------------
// Intensity centroid moments over the disc of radius 15: m10 = sum u I, m01 = sum v I.

struct Moments {
  int m10 = 0, m01 = 0;
};

inline Moments ic_moments_portable(const ImageView& im, int x, int y, const std::array<int, kOrbHalfPatch + 2>& umax) {
  Moments m;
  const std::uint8_t* c = im.row(y) + x;
  const std::ptrdiff_t st = im.step;
  for (int u = -kOrbHalfPatch; u <= kOrbHalfPatch; ++u) m.m10 += u * c[u];
  for (int v = 1; v <= kOrbHalfPatch; ++v) {
    int vsum = 0;
    const int d = umax[static_cast<std::size_t>(v)];
    for (int u = -d; u <= d; ++u) {
      const int plus = c[u + v * st], minus = c[u - v * st];
      vsum += plus - minus;
      m.m10 += u * (plus + minus);
    }
    m.m01 += v * vsum;
  }
  return m;
}

// ------------------------------------------------------------------------------------------------
// rBRIEF: test i compares the smoothed pixels at the rotated, rounded offsets of its two points;
// rotation x' = x cos - y sin, y' = x sin + y cos in float, rounded half to even.

[[nodiscard]] inline int round_even(float v) noexcept { return static_cast<int>(std::nearbyint(v)); }

inline void brief_portable(const std::uint8_t* centre, std::ptrdiff_t step, float cosa, float sina,
                           std::uint8_t* desc) {
  const auto value = [&](int px, int py) {
    const auto fx = static_cast<float>(px), fy = static_cast<float>(py);
    const float x = no_contract(fx * cosa) - no_contract(fy * sina);
    const float y = no_contract(fx * sina) + no_contract(fy * cosa);
    return centre[round_even(y) * step + round_even(x)];
  };
  for (int i = 0; i < 32; ++i) {
    int byte = 0;
    for (int k = 0; k < 8; ++k) {
      const OrbTest& t = kOrbPattern31[static_cast<std::size_t>(8 * i + k)];
      byte |= (value(t.x0, t.y0) < value(t.x1, t.y1)) << k;
    }
    desc[i] = static_cast<std::uint8_t>(byte);
  }
}

/// The pattern as float coordinate arrays (first and second point of each test), for the SIMD
/// rBRIEF kernels.
struct BriefTables {
  alignas(64) float x0[256], y0[256], x1[256], y1[256];
};
[[nodiscard]] inline const BriefTables& brief_tables() {
  static const BriefTables t = [] {
    BriefTables b{};
    for (std::size_t i = 0; i < 256; ++i) {
      b.x0[i] = kOrbPattern31[i].x0;
      b.y0[i] = kOrbPattern31[i].y0;
      b.x1[i] = kOrbPattern31[i].x1;
      b.y1[i] = kOrbPattern31[i].y1;
    }
    return b;
  }();
  return t;
}

#if GEOTRACK_X86
// ------------------------------------------------------------------------------------------------
// AVX-512 (F + BW): 64 pixels per FAST step, 16 tests per rBRIEF step.

using geotrack::detail::no_contract_v;  // core/fp_exact.hpp

/// max over the 16 arcs of 9 of the arc minimum of d_k = sat(I_k - c) (bright) or sat(c - I_k)
/// (dark), by doubling: windows of 2, 4, 8, then 9 = two overlapping windows of 8. Written so
/// that about 20 vectors are live at a time (no spills with 32 registers).
/// kMode 0: bright, 1: dark, 2: per lane (dark where `dark` is set, bright elsewhere).
template <int kMode>
__attribute__((target("avx512f,avx512bw,avx512vl"))) inline __m512i fast_arc_max_avx512(const std::uint8_t* p,
                                                                                        const std::ptrdiff_t* off,
                                                                                        __m512i c, __mmask64 dark = 0) {
  __m512i a[16], b[16];
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) {
    const __m512i v = _mm512_loadu_si512(p + off[k]);
    if constexpr (kMode == 0)
      a[k] = _mm512_subs_epu8(v, c);
    else if constexpr (kMode == 1)
      a[k] = _mm512_subs_epu8(c, v);
    else
      a[k] = _mm512_mask_subs_epu8(_mm512_subs_epu8(v, c), dark, c, v);
  }
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) b[k] = _mm512_min_epu8(a[k], a[(k + 1) & 15]);  // windows of 2
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) a[k] = _mm512_min_epu8(b[k], b[(k + 2) & 15]);  // 4
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) b[k] = _mm512_min_epu8(a[k], a[(k + 4) & 15]);  // 8
  __m512i best = _mm512_min_epu8(b[15], b[0]);
#pragma GCC unroll 16
  for (int k = 0; k < 15; ++k) best = _mm512_max_epu8(best, _mm512_min_epu8(b[k], b[k + 1]));  // 9
  return best;
}

__attribute__((target("avx512f,avx512bw,avx512vl"))) inline void fast_scores_avx512(const ImageView& im, int y, int x0,
                                                                                    int x1, int t, std::uint8_t* out) {
  const auto off = fast_offsets(im.step);
  const std::uint8_t* r = im.row(y);
  const __m512i tv = _mm512_set1_epi8(static_cast<char>(t));
  const __m512i one = _mm512_set1_epi8(1);
  int x = x0;
  for (; x + 64 <= x1; x += 64) {
    const std::uint8_t* p = r + x;
    const __m512i c = _mm512_loadu_si512(p);
    // Candidates: every arc of 9 holds pixel 0 or 8 and pixel 4 or 12. A lane is a bright or a
    // dark candidate (rarely both); one arc pass serves both kinds unless a lane is both.
    const __m512i hi = _mm512_adds_epu8(c, tv), lo = _mm512_subs_epu8(c, tv);
    const __m512i q0 = _mm512_loadu_si512(p + off[0]), q4 = _mm512_loadu_si512(p + off[4]);
    const __m512i q8 = _mm512_loadu_si512(p + off[8]), q12 = _mm512_loadu_si512(p + off[12]);
    const __mmask64 bright = (_mm512_cmpgt_epu8_mask(q0, hi) | _mm512_cmpgt_epu8_mask(q8, hi)) &
                             (_mm512_cmpgt_epu8_mask(q4, hi) | _mm512_cmpgt_epu8_mask(q12, hi));
    const __mmask64 dark = (_mm512_cmplt_epu8_mask(q0, lo) | _mm512_cmplt_epu8_mask(q8, lo)) &
                           (_mm512_cmplt_epu8_mask(q4, lo) | _mm512_cmplt_epu8_mask(q12, lo));
    __m512i m;
    if (!(bright | dark)) {
      m = _mm512_setzero_si512();
    } else if (bright & dark) {
      m = _mm512_max_epu8(fast_arc_max_avx512<0>(p, off.data(), c), fast_arc_max_avx512<1>(p, off.data(), c));
    } else {
      m = fast_arc_max_avx512<2>(p, off.data(), c, dark);
    }
    const __mmask64 corner = _mm512_cmpgt_epu8_mask(m, tv);
    _mm512_storeu_si512(out + x, _mm512_maskz_sub_epi8(corner, m, one));
    if (x + 64 < x1 && x + 128 > x1) x = x1 - 128;  // the last step overlaps (same values)
  }
  if (x < x1) fast_scores_portable(im, y, x, x1, t, out);
}

/// Non-maximum suppression, 64 columns per step; emit(x) in increasing x.
template <class Emit>
__attribute__((target("avx512f,avx512bw,avx512vl"))) inline void fast_nms_avx512(const std::uint8_t* up,
                                                                                 const std::uint8_t* mid,
                                                                                 const std::uint8_t* down,
                                                                                 const std::uint8_t* mask, int x0,
                                                                                 int x1, Emit&& emit) {
  int x = x0;
  for (; x + 64 <= x1; x += 64) {
    const __m512i s = _mm512_loadu_si512(mid + x);
    __mmask64 keep = _mm512_test_epi8_mask(s, s);
    if (!keep) continue;
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(mid + x - 1));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(mid + x + 1));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(up + x - 1));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(up + x));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(up + x + 1));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(down + x - 1));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(down + x));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(down + x + 1));
    if (mask && keep) {
      const __m512i mv = _mm512_loadu_si512(mask + x);
      keep &= _mm512_test_epi8_mask(mv, mv);
    }
    while (keep) {
      emit(x + __builtin_ctzll(keep));
      keep &= keep - 1;
    }
  }
  if (x < x1 && x1 - 64 >= x0) {  // the rest: the last 64 columns, without those already done
    const int xs = x1 - 64;
    std::uint64_t keep = ~std::uint64_t{0} << (x - xs);
    const __m512i s = _mm512_loadu_si512(mid + xs);
    keep &= _mm512_test_epi8_mask(s, s);
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(mid + xs - 1)) &
            _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(mid + xs + 1));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(up + xs - 1)) &
            _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(up + xs));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(up + xs + 1)) &
            _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(down + xs - 1));
    keep &= _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(down + xs)) &
            _mm512_cmpgt_epu8_mask(s, _mm512_loadu_si512(down + xs + 1));
    if (mask && keep) {
      const __m512i mv = _mm512_loadu_si512(mask + xs);
      keep &= _mm512_test_epi8_mask(mv, mv);
    }
    while (keep) {
      emit(xs + __builtin_ctzll(keep));
      keep &= keep - 1;
    }
  } else if (x < x1) {
    fast_nms_portable(up, mid, down, mask, x, x1, emit);
  }
}

// AVX2: 32 pixels per FAST step.
/// Unsigned a > b, as 0xff / 0x00 bytes.
__attribute__((target("avx2"))) inline __m256i gt_bytes_avx2(__m256i a, __m256i b) {
  return _mm256_xor_si256(_mm256_cmpeq_epi8(_mm256_min_epu8(a, b), a), _mm256_set1_epi8(-1));
}

template <int kMode>
__attribute__((target("avx2"))) inline __m256i fast_arc_max_avx2(const std::uint8_t* p, const std::ptrdiff_t* off,
                                                                 __m256i c, __m256i dark = _mm256_setzero_si256()) {
  __m256i a[16], b[16];
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + off[k]));
    if constexpr (kMode == 0)
      a[k] = _mm256_subs_epu8(v, c);
    else if constexpr (kMode == 1)
      a[k] = _mm256_subs_epu8(c, v);
    else
      a[k] = _mm256_blendv_epi8(_mm256_subs_epu8(v, c), _mm256_subs_epu8(c, v), dark);
  }
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) b[k] = _mm256_min_epu8(a[k], a[(k + 1) & 15]);
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) a[k] = _mm256_min_epu8(b[k], b[(k + 2) & 15]);
#pragma GCC unroll 16
  for (int k = 0; k < 16; ++k) b[k] = _mm256_min_epu8(a[k], a[(k + 4) & 15]);
  __m256i best = _mm256_min_epu8(b[15], b[0]);
#pragma GCC unroll 16
  for (int k = 0; k < 15; ++k) best = _mm256_max_epu8(best, _mm256_min_epu8(b[k], b[k + 1]));
  return best;
}

__attribute__((target("avx2"))) inline void fast_scores_avx2(const ImageView& im, int y, int x0, int x1, int t,
                                                             std::uint8_t* out) {
  const auto off = fast_offsets(im.step);
  const std::uint8_t* r = im.row(y);
  const __m256i t1 = _mm256_set1_epi8(static_cast<char>(std::min(t + 1, 255)));
  const __m256i one = _mm256_set1_epi8(1);
  int x = x0;
  for (; x + 32 <= x1; x += 32) {
    const std::uint8_t* p = r + x;
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
    const __m256i tv = _mm256_set1_epi8(static_cast<char>(t));
    const __m256i hi = _mm256_adds_epu8(c, tv), lo = _mm256_subs_epu8(c, tv);
    const __m256i q0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + off[0]));
    const __m256i q4 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + off[4]));
    const __m256i q8 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + off[8]));
    const __m256i q12 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + off[12]));
    const __m256i bright = _mm256_and_si256(_mm256_or_si256(gt_bytes_avx2(q0, hi), gt_bytes_avx2(q8, hi)),
                                            _mm256_or_si256(gt_bytes_avx2(q4, hi), gt_bytes_avx2(q12, hi)));
    const __m256i dark = _mm256_and_si256(_mm256_or_si256(gt_bytes_avx2(lo, q0), gt_bytes_avx2(lo, q8)),
                                          _mm256_or_si256(gt_bytes_avx2(lo, q4), gt_bytes_avx2(lo, q12)));
    const int any = _mm256_movemask_epi8(_mm256_or_si256(bright, dark));
    const int both = _mm256_movemask_epi8(_mm256_and_si256(bright, dark));
    __m256i m;
    if (!any)
      m = _mm256_setzero_si256();
    else if (both)
      m = _mm256_max_epu8(fast_arc_max_avx2<0>(p, off.data(), c), fast_arc_max_avx2<1>(p, off.data(), c));
    else
      m = fast_arc_max_avx2<2>(p, off.data(), c, dark);
    const __m256i corner = _mm256_cmpeq_epi8(_mm256_max_epu8(m, t1), m);  // m >= t + 1
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + x), _mm256_and_si256(_mm256_sub_epi8(m, one), corner));
    if (x + 32 < x1 && x + 64 > x1) x = x1 - 64;  // the last step overlaps (same values)
  }
  if (x < x1) fast_scores_portable(im, y, x, x1, t, out);
}

__attribute__((target("avx2"))) inline __m256i ld256(const std::uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
/// Bit mask of the unsigned bytes with a > b.
__attribute__((target("avx2"))) inline std::uint32_t gt_epu8_avx2(__m256i a, __m256i b) {
  return ~static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_min_epu8(a, b), a)));
}
__attribute__((target("avx2"))) inline std::uint32_t nonzero_avx2(__m256i a) {
  return ~static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(a, _mm256_setzero_si256())));
}

template <class Emit>
__attribute__((target("avx2"))) inline void fast_nms_avx2(const std::uint8_t* up, const std::uint8_t* mid,
                                                          const std::uint8_t* down, const std::uint8_t* mask, int x0,
                                                          int x1, Emit&& emit) {
  int x = x0;
  for (; x + 32 <= x1; x += 32) {
    const __m256i s = ld256(mid + x);
    std::uint32_t keep = nonzero_avx2(s);
    if (!keep) continue;
    keep &= gt_epu8_avx2(s, ld256(mid + x - 1)) & gt_epu8_avx2(s, ld256(mid + x + 1)) &
            gt_epu8_avx2(s, ld256(up + x - 1)) & gt_epu8_avx2(s, ld256(up + x)) & gt_epu8_avx2(s, ld256(up + x + 1)) &
            gt_epu8_avx2(s, ld256(down + x - 1)) & gt_epu8_avx2(s, ld256(down + x)) &
            gt_epu8_avx2(s, ld256(down + x + 1));
    if (mask && keep) keep &= nonzero_avx2(ld256(mask + x));
    while (keep) {
      emit(x + __builtin_ctz(keep));
      keep &= keep - 1;
    }
  }
  if (x < x1 && x1 - 32 >= x0) {  // the rest: the last 32 columns, without those already done
    const int xs = x1 - 32;
    const __m256i s = ld256(mid + xs);
    std::uint32_t keep = (~std::uint32_t{0} << (x - xs)) & nonzero_avx2(s);
    keep &= gt_epu8_avx2(s, ld256(mid + xs - 1)) & gt_epu8_avx2(s, ld256(mid + xs + 1)) &
            gt_epu8_avx2(s, ld256(up + xs - 1)) & gt_epu8_avx2(s, ld256(up + xs)) &
            gt_epu8_avx2(s, ld256(up + xs + 1)) & gt_epu8_avx2(s, ld256(down + xs - 1)) &
            gt_epu8_avx2(s, ld256(down + xs)) & gt_epu8_avx2(s, ld256(down + xs + 1));
    if (mask && keep) keep &= nonzero_avx2(ld256(mask + xs));
    while (keep) {
      emit(xs + __builtin_ctz(keep));
      keep &= keep - 1;
    }
  } else if (x < x1) {
    fast_nms_portable(up, mid, down, mask, x, x1, emit);
  }
}

/// 8 bytes widened to 16-bit lanes.
__attribute__((target("avx2"))) inline __m128i load8_epi16(const std::uint8_t* p) {
  return _mm_cvtepu8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
}

/// Harris sums with 16-bit gradients of one block row in 8 lanes (7 used).
__attribute__((target("avx2"))) inline HarrisSums harris_sums_avx2(const ImageView& im, int x, int y) {
  const std::ptrdiff_t st = im.step;
  const __m128i keep7 = _mm_setr_epi16(-1, -1, -1, -1, -1, -1, -1, 0);
  __m256i acc = _mm256_setzero_si256();  // lanes 0-3: a pairs, 4-7: b pairs (via two madds)
  __m128i acc_c = _mm_setzero_si128();
#pragma GCC unroll 7
  for (int dy = -3; dy <= 3; ++dy) {
    const std::uint8_t* p = im.row(y + dy) + x - 3;  // columns x-3 .. x+4 (8 lanes, the last unused)
    const __m128i l = load8_epi16(p - 1), r = load8_epi16(p + 1);
    const __m128i ul = load8_epi16(p - st - 1), ur = load8_epi16(p - st + 1), uc = load8_epi16(p - st);
    const __m128i dl = load8_epi16(p + st - 1), dr = load8_epi16(p + st + 1), dc = load8_epi16(p + st);
    __m128i ix = _mm_add_epi16(_mm_slli_epi16(_mm_sub_epi16(r, l), 1),
                               _mm_add_epi16(_mm_sub_epi16(ur, ul), _mm_sub_epi16(dr, dl)));
    __m128i iy = _mm_add_epi16(_mm_slli_epi16(_mm_sub_epi16(dc, uc), 1),
                               _mm_add_epi16(_mm_sub_epi16(dl, ul), _mm_sub_epi16(dr, ur)));
    ix = _mm_and_si128(ix, keep7);
    iy = _mm_and_si128(iy, keep7);
    // |Ix|, |Iy| <= 1020: the pair sums of madd stay below 2^31.
    acc = _mm256_add_epi32(acc, _mm256_set_m128i(_mm_madd_epi16(iy, iy), _mm_madd_epi16(ix, ix)));
    acc_c = _mm_add_epi32(acc_c, _mm_madd_epi16(ix, iy));
  }
  alignas(32) int v[8];
  alignas(16) int w[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(v), acc);
  _mm_store_si128(reinterpret_cast<__m128i*>(w), acc_c);
  return {v[0] + v[1] + v[2] + v[3], v[4] + v[5] + v[6] + v[7], w[0] + w[1] + w[2] + w[3]};
}

/// Per-row weights of the centroid moments for u = -15..16 (32 lanes): u within the disc row, 0
/// outside, and the 0/1 membership.
struct MomentTables {
  alignas(64) std::int16_t u[kOrbHalfPatch + 1][32];
  alignas(64) std::int16_t in[kOrbHalfPatch + 1][32];
};
[[nodiscard]] inline const MomentTables& moment_tables() {
  static const MomentTables t = [] {
    MomentTables m{};
    const auto umax = orb_umax();
    for (int v = 0; v <= kOrbHalfPatch; ++v)
      for (int i = 0; i < 32; ++i) {
        const int u = i - kOrbHalfPatch;
        const bool inside = std::abs(u) <= umax[static_cast<std::size_t>(v)];
        m.u[v][i] = static_cast<std::int16_t>(inside ? u : 0);
        m.in[v][i] = static_cast<std::int16_t>(inside ? 1 : 0);
      }
    return m;
  }();
  return t;
}

__attribute__((target("avx2"))) inline void load32_epi16(const std::uint8_t* p, __m256i& lo, __m256i& hi) {
  const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  lo = _mm256_cvtepu8_epi16(_mm256_castsi256_si128(b));
  hi = _mm256_cvtepu8_epi16(_mm256_extracti128_si256(b, 1));
}
__attribute__((target("avx2"))) inline void weights32(const std::int16_t* w, __m256i& lo, __m256i& hi) {
  lo = _mm256_load_si256(reinterpret_cast<const __m256i*>(w));
  hi = _mm256_load_si256(reinterpret_cast<const __m256i*>(w + 16));
}

__attribute__((target("avx2"))) inline int hsum_avx2(__m256i v) {
  __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4e));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xb1));
  return _mm_cvtsi128_si32(s);
}

/// Centroid moments, one disc row pair per step, 32 columns in two 16-bit halves.
__attribute__((target("avx2"))) inline Moments ic_moments_avx2(const ImageView& im, int x, int y) {
  const MomentTables& t = moment_tables();
  const std::uint8_t* c = im.row(y) + x - kOrbHalfPatch;
  const std::ptrdiff_t st = im.step;
  __m256i lo, hi, ulo, uhi;
  load32_epi16(c, lo, hi);
  weights32(t.u[0], ulo, uhi);
  __m256i m10 = _mm256_add_epi32(_mm256_madd_epi16(lo, ulo), _mm256_madd_epi16(hi, uhi));
  __m256i m01 = _mm256_setzero_si256();
#pragma GCC unroll 15
  for (int v = 1; v <= kOrbHalfPatch; ++v) {
    __m256i plo, phi, mlo, mhi, ilo, ihi;
    load32_epi16(c + v * st, plo, phi);
    load32_epi16(c - v * st, mlo, mhi);
    weights32(t.u[v], ulo, uhi);
    weights32(t.in[v], ilo, ihi);
    m10 = _mm256_add_epi32(m10, _mm256_add_epi32(_mm256_madd_epi16(_mm256_add_epi16(plo, mlo), ulo),
                                                 _mm256_madd_epi16(_mm256_add_epi16(phi, mhi), uhi)));
    const __m256i vs = _mm256_add_epi32(_mm256_madd_epi16(_mm256_sub_epi16(plo, mlo), ilo),
                                        _mm256_madd_epi16(_mm256_sub_epi16(phi, mhi), ihi));
    m01 = _mm256_add_epi32(m01, _mm256_mullo_epi32(vs, _mm256_set1_epi32(v)));
  }
  return {hsum_avx2(m10), hsum_avx2(m01)};
}

__attribute__((target("avx512f,avx2"))) inline int hsum_avx512(__m512i v) {
  const __m256i lo = _mm512_castsi512_si256(v);
  const __m256i hi = _mm512_castsi512_si256(_mm512_maskz_shuffle_i64x2(0xff, v, v, 0xee));
  return hsum_avx2(_mm256_add_epi32(lo, hi));
}

__attribute__((target("avx512f,avx512bw,avx512vl"))) inline __m512i load32_epi16_avx512(const std::uint8_t* p) {
  return _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}

__attribute__((target("avx512f,avx512bw,avx512vl"))) inline Moments ic_moments_avx512(const ImageView& im, int x,
                                                                                      int y) {
  const MomentTables& t = moment_tables();
  const std::uint8_t* c = im.row(y) + x - kOrbHalfPatch;
  const std::ptrdiff_t st = im.step;
  __m512i m10 = _mm512_madd_epi16(load32_epi16_avx512(c), _mm512_load_si512(t.u[0]));
  __m512i m01 = _mm512_setzero_si512();
#pragma GCC unroll 15
  for (int v = 1; v <= kOrbHalfPatch; ++v) {
    const __m512i p = load32_epi16_avx512(c + v * st), m = load32_epi16_avx512(c - v * st);
    m10 = _mm512_add_epi32(m10, _mm512_madd_epi16(_mm512_add_epi16(p, m), _mm512_load_si512(t.u[v])));
    const __m512i vs = _mm512_madd_epi16(_mm512_sub_epi16(p, m), _mm512_load_si512(t.in[v]));
    m01 = _mm512_add_epi32(m01, _mm512_mullo_epi32(vs, _mm512_set1_epi32(v)));
  }
  return {hsum_avx512(m10), hsum_avx512(m01)};
}

/// Pixel offsets (y' step + x') of 8 tests' points rotated by (cos, sin).
__attribute__((target("avx2"))) inline __m256i brief_offsets_avx2(const float* px, const float* py, __m256 ca,
                                                                  __m256 sa, __m256i st) {
  const __m256 x = _mm256_load_ps(px), y = _mm256_load_ps(py);
  const __m256 rx = _mm256_sub_ps(no_contract_v(_mm256_mul_ps(x, ca)), no_contract_v(_mm256_mul_ps(y, sa)));
  const __m256 ry = _mm256_add_ps(no_contract_v(_mm256_mul_ps(x, sa)), no_contract_v(_mm256_mul_ps(y, ca)));
  return _mm256_add_epi32(_mm256_mullo_epi32(_mm256_cvtps_epi32(ry), st), _mm256_cvtps_epi32(rx));
}
__attribute__((target("avx512f,avx512bw,avx512vl"))) inline __m512i brief_offsets_avx512(const float* px,
                                                                                         const float* py, __m512 ca,
                                                                                         __m512 sa, __m512i st) {
  const __m512 x = _mm512_load_ps(px), y = _mm512_load_ps(py);
  const __m512 rx = _mm512_sub_ps(no_contract_v(_mm512_mul_ps(x, ca)), no_contract_v(_mm512_mul_ps(y, sa)));
  const __m512 ry = _mm512_add_ps(no_contract_v(_mm512_mul_ps(x, sa)), no_contract_v(_mm512_mul_ps(y, ca)));
  return _mm512_add_epi32(_mm512_mullo_epi32(_mm512_maskz_cvtps_epi32(0xffff, ry), st),
                          _mm512_maskz_cvtps_epi32(0xffff, rx));
}

/// rBRIEF, 8 tests per step (one descriptor byte): rotate, round half to even (the default
/// MXCSR mode of cvtps2dq), gather, compare.
__attribute__((target("avx2"))) inline void brief_avx2(const std::uint8_t* centre, std::ptrdiff_t step, float cosa,
                                                       float sina, std::uint8_t* desc) {
  const BriefTables& t = brief_tables();
  const __m256 ca = _mm256_set1_ps(cosa), sa = _mm256_set1_ps(sina);
  const __m256i st = _mm256_set1_epi32(static_cast<int>(step));
  const __m256i low = _mm256_set1_epi32(0xff);
  // Gathers read 4 bytes at each offset; the patch lies 22 px inside the level, so they stay in
  // the image (the last pixel of a level is followed by at least 3 more rows of it).
  const auto* base = reinterpret_cast<const int*>(centre);
#pragma GCC unroll 4
  for (int i = 0; i < 32; ++i) {
    const __m256i a = _mm256_and_si256(
        _mm256_i32gather_epi32(base, brief_offsets_avx2(t.x0 + 8 * i, t.y0 + 8 * i, ca, sa, st), 1), low);
    const __m256i b = _mm256_and_si256(
        _mm256_i32gather_epi32(base, brief_offsets_avx2(t.x1 + 8 * i, t.y1 + 8 * i, ca, sa, st), 1), low);
    desc[i] = static_cast<std::uint8_t>(_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(b, a))));
  }
}

__attribute__((target("avx512f,avx512bw,avx512vl"))) inline void brief_avx512(const std::uint8_t* centre,
                                                                              std::ptrdiff_t step, float cosa,
                                                                              float sina, std::uint8_t* desc) {
  const BriefTables& t = brief_tables();
  const __m512 ca = _mm512_set1_ps(cosa), sa = _mm512_set1_ps(sina);
  const __m512i st = _mm512_set1_epi32(static_cast<int>(step));
  const __m512i low = _mm512_set1_epi32(0xff);
#pragma GCC unroll 4
  for (int i = 0; i < 16; ++i) {
    const __m512i a = _mm512_and_si512(
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff,
                                    brief_offsets_avx512(t.x0 + 16 * i, t.y0 + 16 * i, ca, sa, st), centre, 1),
        low);
    const __m512i b = _mm512_and_si512(
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), 0xffff,
                                    brief_offsets_avx512(t.x1 + 16 * i, t.y1 + 16 * i, ca, sa, st), centre, 1),
        low);
    const auto bits = static_cast<std::uint16_t>(_mm512_cmplt_epi32_mask(a, b));
    desc[2 * i] = static_cast<std::uint8_t>(bits & 0xff);
    desc[2 * i + 1] = static_cast<std::uint8_t>(bits >> 8);
  }
}
#endif  // GEOTRACK_X86

}  // namespace geotrack::features::detail

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
