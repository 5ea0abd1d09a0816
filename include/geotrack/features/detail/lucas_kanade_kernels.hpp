// SPDX-License-Identifier: MIT
/// @file The kernels of geotrack's pyramidal Lucas-Kanade tracker (features/lucas_kanade.hpp):
/// the image pyramid (OpenCV 4.6's pyrDown and its reflected borders), the Scharr derivatives
/// in 16-bit fixed point, and the two window loops of one point (the gradient matrix and the
/// mismatch vector) in a portable and an AVX2 version with identical results. Every integer
/// operation is OpenCV's; the float sums are accumulated in the order of OpenCV's 4-lane SSE2
/// loops (its video module is built for the SSE2 baseline, without FMA: no_contract here).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "geotrack/core/fp_exact.hpp"
#include "geotrack/core/platform.hpp"
#include "geotrack/features/detail/shi_tomasi_kernels.hpp"  // reflect101

namespace geotrack::features::detail {

inline constexpr int kLkWBits = 14;  ///< OpenCV's W_BITS: bilinear weights in 1/16384
inline constexpr float kLkFltScale = 1.f / (1 << 20);

// ------------------------------------------------------------------------------------------------
// Pyramid. OpenCV's pyrDown of an 8-bit image: the 5 x 5 kernel (1 4 6 4 1)^2 / 256, rows and
// columns reflected at the source's own border (BORDER_REFLECT_101), (sum + 128) >> 8.

/// One row of horizontal pyrDown sums: out[x] for x in [0, dw) from a source row of width sw.
inline void pyr_down_hrow(const std::uint8_t* s, int sw, int dw, int* out) noexcept {
  const auto px = [&](int x) { return static_cast<int>(s[reflect101(x, sw)]); };
  int x = 0;
  for (; x < dw && 2 * x - 2 < 0; ++x)
    out[x] = px(2 * x) * 6 + (px(2 * x - 1) + px(2 * x + 1)) * 4 + px(2 * x - 2) + px(2 * x + 2);
  const int inner = std::min(dw, (sw - 3) / 2 + 1);  // 2x + 2 <= sw - 1
  for (; x < inner; ++x) {
    const std::uint8_t* p = s + 2 * x;
    out[x] = p[0] * 6 + (p[-1] + p[1]) * 4 + p[-2] + p[2];
  }
  for (; x < dw; ++x) out[x] = px(2 * x) * 6 + (px(2 * x - 1) + px(2 * x + 1)) * 4 + px(2 * x - 2) + px(2 * x + 2);
}

/// The vertical pass of one destination row from five rows of horizontal sums.
inline void pyr_down_vrow(const int* r0, const int* r1, const int* r2, const int* r3, const int* r4, int dw,
                          std::uint8_t* d) noexcept {
  for (int x = 0; x < dw; ++x) {
    const int v = r2[x] * 6 + (r1[x] + r3[x]) * 4 + r0[x] + r4[x];
    d[x] = static_cast<std::uint8_t>(std::clamp((v + 128) >> 8, 0, 255));
  }
}

// ------------------------------------------------------------------------------------------------
// Scharr derivatives (OpenCV's calcScharrDeriv): vertical pass t0 = 3 (up + down) + 10 mid,
// t1 = down - up (rows reflected); horizontal pass dx = t0[x+1] - t0[x-1],
// dy = 3 (t1[x-1] + t1[x+1]) + 10 t1[x] (columns reflected); int16, interleaved dx, dy.

inline void scharr_row(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* dn, int w, std::int16_t* t0,
                       std::int16_t* t1, std::int16_t* out) noexcept {
  // t0, t1 have one element before index 0 and one after index w - 1.
  for (int x = 0; x < w; ++x) {
    t0[x] = static_cast<std::int16_t>((up[x] + dn[x]) * 3 + mid[x] * 10);
    t1[x] = static_cast<std::int16_t>(dn[x] - up[x]);
  }
  const int x0 = w > 1 ? 1 : 0, x1 = w > 1 ? w - 2 : 0;
  t0[-1] = t0[x0], t0[w] = t0[x1];
  t1[-1] = t1[x0], t1[w] = t1[x1];
  for (int x = 0; x < w; ++x) {
    out[2 * x] = static_cast<std::int16_t>(t0[x + 1] - t0[x - 1]);
    out[2 * x + 1] = static_cast<std::int16_t>((t1[x + 1] + t1[x - 1]) * 3 + t1[x] * 10);
  }
}

// ------------------------------------------------------------------------------------------------
// The window loops of one point. `Win` describes the window and the fixed-point weights.

/// A point's window in the previous (I, dI) or next (J) level image: top-left pixel pointers,
/// row strides (elements), the window's size and the four bilinear weights (sum 1 << 14).
struct LkWindow {
  int width = 0, height = 0;
  int iw00 = 0, iw01 = 0, iw10 = 0, iw11 = 0;
};

/// Sums of the window's gradient matrix (before FLT_SCALE), as OpenCV 4.6 adds them.
struct LkGradSums {
  float a11 = 0, a12 = 0, a22 = 0;
};

[[nodiscard]] inline int lk_descale(int v, int n) noexcept { return (v + (1 << (n - 1))) >> n; }

/// The interpolated window of I (into iwin, int16 in 1/32 grey levels) and of dI (into dwin,
/// interleaved dx, dy) and the gradient matrix's sums. OpenCV's SSE2 loop takes 8 columns at a
/// time and adds columns x + l and x + 4 + l into lane l (products exact in float, the sums
/// rounded in that order); the last width % 8 columns go into one scalar sum over all rows;
/// the result is scalar + ((l0 + l2) + (l1 + l3)).
inline LkGradSums lk_grad_portable(const std::uint8_t* src, int step_i, const std::int16_t* dsrc, int dstep,
                                   const LkWindow& w, std::int16_t* iwin, std::int16_t* dwin) noexcept {
  float q11[4] = {0, 0, 0, 0}, q12[4] = {0, 0, 0, 0}, q22[4] = {0, 0, 0, 0};
  float s11 = 0, s12 = 0, s22 = 0;
  const int ww = w.width;
  for (int y = 0; y < w.height; ++y) {
    const std::uint8_t* s = src + static_cast<std::ptrdiff_t>(y) * step_i;
    const std::int16_t* d = dsrc + static_cast<std::ptrdiff_t>(y) * dstep;
    std::int16_t* ip = iwin + static_cast<std::ptrdiff_t>(y) * ww;
    std::int16_t* dp = dwin + static_cast<std::ptrdiff_t>(y) * ww * 2;
    int x = 0;
    for (; x < ww; ++x) {
      const int ival = lk_descale(
          s[x] * w.iw00 + s[x + 1] * w.iw01 + s[x + step_i] * w.iw10 + s[x + step_i + 1] * w.iw11, kLkWBits - 5);
      const std::int16_t* e = d + 2 * x;
      const int ix = lk_descale(e[0] * w.iw00 + e[2] * w.iw01 + e[dstep] * w.iw10 + e[dstep + 2] * w.iw11, kLkWBits);
      const int iy =
          lk_descale(e[1] * w.iw00 + e[3] * w.iw01 + e[dstep + 1] * w.iw10 + e[dstep + 3] * w.iw11, kLkWBits);
      ip[x] = static_cast<std::int16_t>(ival);
      dp[2 * x] = static_cast<std::int16_t>(ix);
      dp[2 * x + 1] = static_cast<std::int16_t>(iy);
    }
    const int nv = ww >= 8 ? ((ww - 8) / 8 + 1) * 8 : 0;  // columns of the vector loop
    for (x = 0; x < nv; ++x) {
      const auto fx = static_cast<float>(dp[2 * x]), fy = static_cast<float>(dp[2 * x + 1]);
      const int l = x & 3;
      q22[l] = no_contract(fy * fy) + q22[l];
      q12[l] = no_contract(fx * fy) + q12[l];
      q11[l] = no_contract(fx * fx) + q11[l];
    }
    for (; x < ww; ++x) {
      const int ix = dp[2 * x], iy = dp[2 * x + 1];
      s11 += static_cast<float>(ix * ix);
      s12 += static_cast<float>(ix * iy);
      s22 += static_cast<float>(iy * iy);
    }
  }
  return {s11 + ((q11[0] + q11[2]) + (q11[1] + q11[3])), s12 + ((q12[0] + q12[2]) + (q12[1] + q12[3])),
          s22 + ((q22[0] + q22[2]) + (q22[1] + q22[3]))};
}

/// The mismatch vector's sums (b1, b2 before FLT_SCALE) of the window of J at the weights `w`.
/// OpenCV's SSE2 loop: per 8 columns, lane pairs (c, c + 4) of It dx and It dy as exact int32
/// dot products, converted to float and added into two 4-lane sums (qb0: columns 0/4 and 1/5,
/// qb1: 2/6 and 3/7, lanes alternating x and y); the end is scalar + (s0 + s2), scalar + (s1 + s3)
/// of s = qb0 + qb1.
inline void lk_mismatch_portable(const std::uint8_t* jsrc, int step_j, const std::int16_t* iwin,
                                 const std::int16_t* dwin, const LkWindow& w, float& b1, float& b2) noexcept {
  float qb0[4] = {0, 0, 0, 0}, qb1[4] = {0, 0, 0, 0};
  float s1 = 0, s2 = 0;
  const int ww = w.width;
  const int nv = ww >= 8 ? ((ww - 8) / 8 + 1) * 8 : 0;
  int it[8];
  for (int y = 0; y < w.height; ++y) {
    const std::uint8_t* jp = jsrc + static_cast<std::ptrdiff_t>(y) * step_j;
    const std::int16_t* ip = iwin + static_cast<std::ptrdiff_t>(y) * ww;
    const std::int16_t* dp = dwin + static_cast<std::ptrdiff_t>(y) * ww * 2;
    const auto diff = [&](int x) {
      return lk_descale(jp[x] * w.iw00 + jp[x + 1] * w.iw01 + jp[x + step_j] * w.iw10 + jp[x + step_j + 1] * w.iw11,
                        kLkWBits - 5) -
             ip[x];
    };
    int x = 0;
    for (; x < nv; x += 8) {
      for (int k = 0; k < 8; ++k) it[k] = static_cast<std::int16_t>(diff(x + k));  // int16 as v_pack - Iptr
      const std::int16_t* d = dp + 2 * x;
      for (int c = 0; c < 2; ++c) {
        float* q = c == 0 ? qb0 : qb1;
        for (int h = 0; h < 2; ++h) {
          const int p = 2 * c + h;  // columns p and p + 4
          q[2 * h] += static_cast<float>(it[p] * d[2 * p] + it[p + 4] * d[2 * (p + 4)]);
          q[2 * h + 1] += static_cast<float>(it[p] * d[2 * p + 1] + it[p + 4] * d[2 * (p + 4) + 1]);
        }
      }
    }
    for (; x < ww; ++x) {
      const int df = diff(x);
      s1 += static_cast<float>(df * dp[2 * x]);
      s2 += static_cast<float>(df * dp[2 * x + 1]);
    }
  }
  const float t0 = qb0[0] + qb1[0], t1 = qb0[1] + qb1[1], t2 = qb0[2] + qb1[2], t3 = qb0[3] + qb1[3];
  b1 = s1 + (t0 + t2);
  b2 = s2 + (t1 + t3);
}

/// The error of the final position: the sum of absolute differences over the window, added in
/// float row by row as OpenCV does (before its division by 32 x the window's area).
[[nodiscard]] inline float lk_abs_error(const std::uint8_t* jsrc, int step_j, const std::int16_t* iwin,
                                        const LkWindow& w) noexcept {
  float sum = 0;
  for (int y = 0; y < w.height; ++y) {
    const std::uint8_t* jp = jsrc + static_cast<std::ptrdiff_t>(y) * step_j;
    const std::int16_t* ip = iwin + static_cast<std::ptrdiff_t>(y) * w.width;
    for (int x = 0; x < w.width; ++x) {
      const int diff =
          lk_descale(jp[x] * w.iw00 + jp[x + 1] * w.iw01 + jp[x + step_j] * w.iw10 + jp[x + step_j + 1] * w.iw11,
                     kLkWBits - 5) -
          ip[x];
      sum += static_cast<float>(diff < 0 ? -diff : diff);
    }
  }
  return sum;
}

#if GEOTRACK_X86
// ------------------------------------------------------------------------------------------------
// AVX2. The fixed-point interpolation of 16 columns at a time (the same integer sums as OpenCV's,
// in-lane unpack + madd + pack keeps the column order), then the float sums in OpenCV's lane
// order: the 4-lane sums of columns x + l and x + 4 + l as two dependent 128-bit adds, the tail
// columns one by one. Reads up to 32 columns (64 int16 of derivatives) past a window row's start:
// the level buffers have slack after their last row.

/// Interpolates 16 pixels of an 8-bit image: (p00 w00 + p01 w01 + p10 w10 + p11 w11 + 2^8) >> 9.
__attribute__((target("avx2"))) inline __m256i lk_interp16_u8(const std::uint8_t* p, int step, __m256i w0,
                                                              __m256i w1) noexcept {
  const __m256i a = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
  const __m256i b = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 1)));
  const __m256i c = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + step)));
  const __m256i d = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + step + 1)));
  const __m256i delta = _mm256_set1_epi32(1 << (kLkWBits - 5 - 1));
  __m256i lo = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi16(a, b), w0),
                                _mm256_madd_epi16(_mm256_unpacklo_epi16(c, d), w1));
  __m256i hi = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi16(a, b), w0),
                                _mm256_madd_epi16(_mm256_unpackhi_epi16(c, d), w1));
  lo = _mm256_srai_epi32(_mm256_add_epi32(lo, delta), kLkWBits - 5);
  hi = _mm256_srai_epi32(_mm256_add_epi32(hi, delta), kLkWBits - 5);
  return _mm256_packs_epi32(lo, hi);
}

/// The same for 8 pixels (a window row's last columns), in 128-bit registers.
__attribute__((target("avx2"))) inline __m128i lk_interp8_u8(const std::uint8_t* p, int step, __m256i w0,
                                                             __m256i w1) noexcept {
  const __m128i a = _mm_cvtepu8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
  const __m128i b = _mm_cvtepu8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + 1)));
  const __m128i c = _mm_cvtepu8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + step)));
  const __m128i d = _mm_cvtepu8_epi16(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + step + 1)));
  const __m128i v0 = _mm256_castsi256_si128(w0), v1 = _mm256_castsi256_si128(w1);
  const __m128i delta = _mm_set1_epi32(1 << (kLkWBits - 5 - 1));
  __m128i lo =
      _mm_add_epi32(_mm_madd_epi16(_mm_unpacklo_epi16(a, b), v0), _mm_madd_epi16(_mm_unpacklo_epi16(c, d), v1));
  __m128i hi =
      _mm_add_epi32(_mm_madd_epi16(_mm_unpackhi_epi16(a, b), v0), _mm_madd_epi16(_mm_unpackhi_epi16(c, d), v1));
  lo = _mm_srai_epi32(_mm_add_epi32(lo, delta), kLkWBits - 5);
  hi = _mm_srai_epi32(_mm_add_epi32(hi, delta), kLkWBits - 5);
  return _mm_packs_epi32(lo, hi);
}

/// Interpolates 8 pixels of interleaved (dx, dy) derivatives: 16 int16, >> 14.
__attribute__((target("avx2"))) inline __m256i lk_interp8_deriv(const std::int16_t* e, int dstep, __m256i w0,
                                                                __m256i w1) noexcept {
  const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(e));
  const __m256i b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(e + 2));
  const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(e + dstep));
  const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(e + dstep + 2));
  const __m256i delta = _mm256_set1_epi32(1 << (kLkWBits - 1));
  __m256i lo = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi16(a, b), w0),
                                _mm256_madd_epi16(_mm256_unpacklo_epi16(c, d), w1));
  __m256i hi = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi16(a, b), w0),
                                _mm256_madd_epi16(_mm256_unpackhi_epi16(c, d), w1));
  lo = _mm256_srai_epi32(_mm256_add_epi32(lo, delta), kLkWBits);
  hi = _mm256_srai_epi32(_mm256_add_epi32(hi, delta), kLkWBits);
  return _mm256_packs_epi32(lo, hi);
}

__attribute__((target("avx2"))) inline __m256i lk_pair(int a, int b) noexcept {
  return _mm256_set1_epi32(
      static_cast<int>((static_cast<std::uint32_t>(b) << 16) | (static_cast<std::uint32_t>(a) & 0xffffu)));
}

/// OpenCV's 4-lane reduction ((l0 + l2) + (l1 + l3)).
__attribute__((target("avx2"))) inline float lk_reduce4(__m128 v) noexcept {
  v = _mm_add_ps(v, _mm_movehl_ps(v, v));
  v = _mm_add_ss(v, _mm_shuffle_ps(v, v, 1));
  return _mm_cvtss_f32(v);
}

/// A window's last columns (fewer than 8, past OpenCV's vector loop) go into one float sum,
/// column by column, row by row: a chain of dependent adds. Where the absolute values of the
/// (integer) terms add up to less than 2^24, every partial sum is an exact integer and the chain
/// equals the integer sum, found with vector adds; otherwise the chain is run on the stored terms.
/// Lanes hold the tail's columns (at most 8; the rest masked to 0); rows <= kLkTailRows.
inline constexpr int kLkTailRows = 60;  ///< 60 x 8160 x 4080 < 2^31: lane sums cannot overflow

struct LkTail {
  __m256i sum, abs;
};

__attribute__((target("avx2"))) inline void lk_tail_add(LkTail& t, __m256i p, std::int32_t* store) noexcept {
  t.sum = _mm256_add_epi32(t.sum, p);
  t.abs = _mm256_add_epi32(t.abs, _mm256_abs_epi32(p));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(store), p);
}

__attribute__((target("avx2"))) inline long long lk_hsum_epi32(__m256i v) noexcept {
  alignas(32) std::int32_t l[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(l), v);
  long long s = 0;
  for (const std::int32_t x : l) s += x;
  return s;
}

/// The tail's float sum: `terms` holds `rows` rows of 8 int32 (stride `stride` int32), the
/// first `n` of each used.
__attribute__((target("avx2"))) inline float lk_tail_value(const LkTail& t, const std::int32_t* terms, int stride,
                                                           int rows, int n) noexcept {
  if (lk_hsum_epi32(t.abs) < (1 << 24)) return static_cast<float>(lk_hsum_epi32(t.sum));
  float s = 0;
  for (int y = 0; y < rows; ++y)
    for (int k = 0; k < n; ++k) s += static_cast<float>(terms[static_cast<std::ptrdiff_t>(y) * stride + k]);
  return s;
}

__attribute__((target("avx2"))) inline LkGradSums lk_grad_avx2(const std::uint8_t* src, int step_i,
                                                               const std::int16_t* dsrc, int dstep, const LkWindow& w,
                                                               std::int16_t* iwin, std::int16_t* dwin,
                                                               std::int32_t* tail) noexcept {
  const __m256i w0 = lk_pair(w.iw00, w.iw01), w1 = lk_pair(w.iw10, w.iw11);
  const __m256i sel_x = _mm256_set1_epi32(1), sel_y = _mm256_set1_epi32(1 << 16);
  const int nv0 = w.width >= 8 ? ((w.width - 8) / 8 + 1) * 8 : 0;
  const bool vtail = w.width > nv0 && w.height <= kLkTailRows;
  const __m256i mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(w.width - nv0), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  LkTail t11{_mm256_setzero_si256(), _mm256_setzero_si256()}, t12 = t11, t22 = t11;
  __m128 q11 = _mm_setzero_ps(), q12 = _mm_setzero_ps(), q22 = _mm_setzero_ps();
  float s11 = 0, s12 = 0, s22 = 0;
  const int ww = w.width;
  const int nv = ww >= 8 ? ((ww - 8) / 8 + 1) * 8 : 0;
  for (int y = 0; y < w.height; ++y) {
    const std::uint8_t* s = src + static_cast<std::ptrdiff_t>(y) * step_i;
    const std::int16_t* d = dsrc + static_cast<std::ptrdiff_t>(y) * dstep;
    std::int16_t* ip = iwin + static_cast<std::ptrdiff_t>(y) * ww;
    std::int16_t* dp = dwin + static_cast<std::ptrdiff_t>(y) * ww * 2;
    for (int x = 0; x < ww; x += 16) {
      if (ww - x > 8)
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(ip + x), lk_interp16_u8(s + x, step_i, w0, w1));
      else
        _mm_storeu_si128(reinterpret_cast<__m128i*>(ip + x), lk_interp8_u8(s + x, step_i, w0, w1));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dp + 2 * x), lk_interp8_deriv(d + 2 * x, dstep, w0, w1));
      if (x + 8 < ww)
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dp + 2 * x + 16),
                            lk_interp8_deriv(d + 2 * x + 16, dstep, w0, w1));
    }
    int x = 0;
    for (; x < nv; x += 8) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(dp + 2 * x));
      const __m256 fx = _mm256_cvtepi32_ps(_mm256_madd_epi16(v, sel_x));
      const __m256 fy = _mm256_cvtepi32_ps(_mm256_madd_epi16(v, sel_y));
      const __m256 p22 = _mm256_mul_ps(fy, fy), p12 = _mm256_mul_ps(fx, fy), p11 = _mm256_mul_ps(fx, fx);
      q22 = _mm_add_ps(_mm_add_ps(q22, _mm256_castps256_ps128(p22)), _mm256_extractf128_ps(p22, 1));
      q12 = _mm_add_ps(_mm_add_ps(q12, _mm256_castps256_ps128(p12)), _mm256_extractf128_ps(p12, 1));
      q11 = _mm_add_ps(_mm_add_ps(q11, _mm256_castps256_ps128(p11)), _mm256_extractf128_ps(p11, 1));
    }
    if (vtail) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(dp + 2 * nv));
      const __m256i ix = _mm256_and_si256(_mm256_madd_epi16(v, sel_x), mask), iy = _mm256_madd_epi16(v, sel_y);
      std::int32_t* st = tail + static_cast<std::ptrdiff_t>(y) * 24;
      lk_tail_add(t11, _mm256_mullo_epi32(ix, ix), st);
      lk_tail_add(t12, _mm256_mullo_epi32(ix, iy), st + 8);
      lk_tail_add(t22, _mm256_mullo_epi32(_mm256_and_si256(iy, mask), iy), st + 16);
      continue;
    }
    for (; x < ww; ++x) {
      const int ix = dp[2 * x], iy = dp[2 * x + 1];
      s11 += static_cast<float>(ix * ix);
      s12 += static_cast<float>(ix * iy);
      s22 += static_cast<float>(iy * iy);
    }
  }
  if (vtail) {
    s11 = lk_tail_value(t11, tail, 24, w.height, ww - nv);
    s12 = lk_tail_value(t12, tail + 8, 24, w.height, ww - nv);
    s22 = lk_tail_value(t22, tail + 16, 24, w.height, ww - nv);
  }
  return {s11 + lk_reduce4(q11), s12 + lk_reduce4(q12), s22 + lk_reduce4(q22)};
}

/// `it` is scratch of at least the window's width rounded up to 16, + 16 int16.
__attribute__((target("avx2"))) inline void lk_mismatch_avx2(const std::uint8_t* jsrc, int step_j,
                                                             const std::int16_t* iwin, const std::int16_t* dwin,
                                                             const LkWindow& w, std::int16_t* it, std::int32_t* tail,
                                                             float& b1, float& b2) noexcept {
  const __m256i w0 = lk_pair(w.iw00, w.iw01), w1 = lk_pair(w.iw10, w.iw11);
  const __m256i sel_x = _mm256_set1_epi32(1), sel_y = _mm256_set1_epi32(1 << 16);
  const int nv0 = w.width >= 8 ? ((w.width - 8) / 8 + 1) * 8 : 0;
  const bool vtail = w.width > nv0 && w.height <= kLkTailRows;
  const __m256i mask = _mm256_cmpgt_epi32(_mm256_set1_epi32(w.width - nv0), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  LkTail t1{_mm256_setzero_si256(), _mm256_setzero_si256()}, t2 = t1;
  const __m256i dup_lo = _mm256_setr_epi32(0, 0, 1, 1, 2, 2, 3, 3), dup_hi = _mm256_setr_epi32(4, 4, 5, 5, 6, 6, 7, 7);
  __m256 qb = _mm256_setzero_ps();  // OpenCV's qb0 (low half) and qb1 (high half)
  float s1 = 0, s2 = 0;
  const int ww = w.width;
  const int nv = ww >= 8 ? ((ww - 8) / 8 + 1) * 8 : 0;
  for (int y = 0; y < w.height; ++y) {
    const std::uint8_t* jp = jsrc + static_cast<std::ptrdiff_t>(y) * step_j;
    const std::int16_t* ip = iwin + static_cast<std::ptrdiff_t>(y) * ww;
    const std::int16_t* dp = dwin + static_cast<std::ptrdiff_t>(y) * ww * 2;
    for (int x = 0; x < ww; x += 16) {
      if (ww - x > 8)
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(it + x),
                            _mm256_sub_epi16(lk_interp16_u8(jp + x, step_j, w0, w1),
                                             _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ip + x))));
      else
        _mm_storeu_si128(reinterpret_cast<__m128i*>(it + x),
                         _mm_sub_epi16(lk_interp8_u8(jp + x, step_j, w0, w1),
                                       _mm_loadu_si128(reinterpret_cast<const __m128i*>(ip + x))));
    }
    int x = 0;
    for (; x < nv; x += 8) {
      const __m256i t = _mm256_cvtepi16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(it + x)));
      const __m256i g = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(dp + 2 * x));
      const __m256i g_lo = _mm256_cvtepi16_epi32(_mm256_castsi256_si128(g));       // Ix0 Iy0 .. Ix3 Iy3
      const __m256i g_hi = _mm256_cvtepi16_epi32(_mm256_extracti128_si256(g, 1));  // Ix4 Iy4 .. Ix7 Iy7
      const __m256i p_lo = _mm256_mullo_epi32(_mm256_permutevar8x32_epi32(t, dup_lo), g_lo);
      const __m256i p_hi = _mm256_mullo_epi32(_mm256_permutevar8x32_epi32(t, dup_hi), g_hi);
      qb = _mm256_add_ps(qb, _mm256_cvtepi32_ps(_mm256_add_epi32(p_lo, p_hi)));
    }
    if (vtail) {
      const __m256i t =
          _mm256_and_si256(_mm256_cvtepi16_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(it + nv))), mask);
      const __m256i g = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(dp + 2 * nv));
      std::int32_t* st = tail + static_cast<std::ptrdiff_t>(y) * 16;
      lk_tail_add(t1, _mm256_mullo_epi32(t, _mm256_madd_epi16(g, sel_x)), st);
      lk_tail_add(t2, _mm256_mullo_epi32(t, _mm256_madd_epi16(g, sel_y)), st + 8);
      continue;
    }
    for (; x < ww; ++x) {
      const int df = it[x];
      s1 += static_cast<float>(df * dp[2 * x]);
      s2 += static_cast<float>(df * dp[2 * x + 1]);
    }
  }
  if (vtail) {
    s1 = lk_tail_value(t1, tail, 16, w.height, ww - nv);
    s2 = lk_tail_value(t2, tail + 8, 16, w.height, ww - nv);
  }
  const __m128 t = _mm_add_ps(_mm256_castps256_ps128(qb), _mm256_extractf128_ps(qb, 1));
  alignas(16) float l[4];
  _mm_store_ps(l, t);
  b1 = s1 + (l[0] + l[2]);
  b2 = s2 + (l[1] + l[3]);
}
/// lk_abs_error's sum where it is exact in any order (window area x 8160 < 2^24: every partial
/// sum is an integer below 2^24), as an int.
__attribute__((target("avx2"))) inline int lk_abs_sum_avx2(const std::uint8_t* jsrc, int step_j,
                                                           const std::int16_t* iwin, const LkWindow& w,
                                                           std::int16_t* it) noexcept {
  const __m256i w0 = lk_pair(w.iw00, w.iw01), w1 = lk_pair(w.iw10, w.iw11);
  const int ww = w.width;
  __m256i acc = _mm256_setzero_si256();
  int sum = 0;
  const int nv = ww & ~15;
  for (int y = 0; y < w.height; ++y) {
    const std::uint8_t* jp = jsrc + static_cast<std::ptrdiff_t>(y) * step_j;
    const std::int16_t* ip = iwin + static_cast<std::ptrdiff_t>(y) * ww;
    for (int x = 0; x < ww; x += 16) {
      const __m256i d = _mm256_abs_epi16(_mm256_sub_epi16(
          lk_interp16_u8(jp + x, step_j, w0, w1), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ip + x))));
      if (x < nv) {
        acc = _mm256_add_epi32(acc, _mm256_madd_epi16(d, _mm256_set1_epi16(1)));
      } else {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(it), d);
        for (int k = 0; k < ww - x; ++k) sum += it[k];
      }
    }
  }
  const __m128i s4 = _mm_add_epi32(_mm256_castsi256_si128(acc), _mm256_extracti128_si256(acc, 1));
  const __m128i s2 = _mm_add_epi32(s4, _mm_shuffle_epi32(s4, 0x4e));
  const __m128i s1 = _mm_add_epi32(s2, _mm_shuffle_epi32(s2, 0xb1));
  return sum + _mm_cvtsi128_si32(s1);
}
#endif  // GEOTRACK_X86

}  // namespace geotrack::features::detail
