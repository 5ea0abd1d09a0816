// SPDX-License-Identifier: MIT
/// @file The row kernels of geotrack's Shi-Tomasi / Harris corner detector
/// (features/shi_tomasi.hpp), each in a portable, an AVX2 (+ FMA) and an AVX-512 version with
/// identical results: the scaled 3 x 3 Sobel derivatives of a row, the horizontal box sums of
/// the derivative products (in double), and the vertical running box sums (in double) followed
/// by the corner response of a row. Every floating-point operation is the one OpenCV 4.6 performs
/// on an x86-64 CPU with AVX2 + FMA, in the same order: the Sobel filter of OpenCV's AVX2 build
/// fuses its multiply-adds (std::fma here), the response does not (no_contract here).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "geotrack/core/fp_exact.hpp"
#include "geotrack/core/platform.hpp"

// GCC 12 reports the AVX-512 intrinsics' own placeholder (_mm512_undefined) operands as
// uninitialised once they are inlined into these kernels (false positives).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace geotrack::features::detail {

using geotrack::detail::no_contract;  // core/fp_exact.hpp

/// OpenCV's borderInterpolate for BORDER_REFLECT_101 (`gfedcb|abcdefgh|gfedcba`); 0 when n is 1.
[[nodiscard]] inline int reflect101(int p, int n) noexcept {
  if (static_cast<unsigned>(p) < static_cast<unsigned>(n)) return p;
  if (n == 1) return 0;
  do {
    p = p < 0 ? -p : 2 * n - 2 - p;
  } while (static_cast<unsigned>(p) >= static_cast<unsigned>(n));
  return p;
}

/// The Sobel kernels' scale (s for the smoothing taps (1, 2, 1) x s, s2 = 2 s) and the row's
/// border: the columns read left of x = 0 and right of x = w - 1 (reflected inside the image, or
/// the parent image's pixels beyond a sub-matrix, as OpenCV reads them).
struct SobelParams {
  float s = 0, s2 = 0;
  int left = 1, right = -1;
};

// ------------------------------------------------------------------------------------------------
// Derivatives. OpenCV's Sobel(CV_32F, ksize 3, scale) is separable: dx = column (s, 2s, s) of the
// row differences p[x+1] - p[x-1] (exact); dy = column difference of the rows smoothed by
// (s, 2s, s). Its AVX2 filters evaluate the smoothing with fused multiply-adds:
//   dx = fma(d[y-1] + d[y+1], s, d[y] * 2s),   row smoothing = fma(p[x+1], s, fma(p[x], 2s, p[x-1] s)).

/// Derivatives at one pixel: up / mid / down rows, xm / xp the (reflected) left and right columns.
inline void sobel_px(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* dn, int xm, int x, int xp,
                     SobelParams k, float& dx, float& dy) noexcept {
  const float du = static_cast<float>(up[xp] - up[xm]);
  const float dm = static_cast<float>(mid[xp] - mid[xm]);
  const float dd = static_cast<float>(dn[xp] - dn[xm]);
  dx = std::fma(du + dd, k.s, dm * k.s2);
  const float su = std::fma(static_cast<float>(up[xp]), k.s,
                            std::fma(static_cast<float>(up[x]), k.s2, static_cast<float>(up[xm]) * k.s));
  const float sd = std::fma(static_cast<float>(dn[xp]), k.s,
                            std::fma(static_cast<float>(dn[x]), k.s2, static_cast<float>(dn[xm]) * k.s));
  dy = sd - su;
}

/// Where a row's derivative products go: dx dx, dx dy, dy dy.
struct Products {
  float *xx = nullptr, *xy = nullptr, *yy = nullptr;
};

/// The derivative products of columns [x0, x1) (0 <= x0, x1 <= w) of a row of width w.
inline void sobel_range_portable(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* dn, int w, int x0,
                                 int x1, SobelParams k, const Products& out) noexcept {
  for (int x = x0; x < x1; ++x) {
    float dx = 0, dy = 0;
    sobel_px(up, mid, dn, x == 0 ? k.left : x - 1, x, x == w - 1 ? k.right : x + 1, k, dx, dy);
    out.xx[x] = dx * dx, out.xy[x] = dx * dy, out.yy[x] = dy * dy;
  }
}

inline void sobel_row_portable(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* dn, int w,
                               SobelParams k, const Products& out) noexcept {
  sobel_range_portable(up, mid, dn, w, 0, w, k, out);
}

// ------------------------------------------------------------------------------------------------
// Horizontal box sums of one channel (OpenCV's RowSum<float, double>): `p` is the row padded by
// the block's reflected border (p[0] is column -anchor); block 3 and 5 sum their taps left to
// right, other blocks keep a running sum s += (p[x + b] - p[x]).

inline void box_row_portable(const float* p, int w, int block, double* out) noexcept {
  if (block == 3) {
    for (int x = 0; x < w; ++x)
      out[x] = static_cast<double>(p[x]) + static_cast<double>(p[x + 1]) + static_cast<double>(p[x + 2]);
  } else if (block == 5) {
    for (int x = 0; x < w; ++x)
      out[x] = static_cast<double>(p[x]) + static_cast<double>(p[x + 1]) + static_cast<double>(p[x + 2]) +
               static_cast<double>(p[x + 3]) + static_cast<double>(p[x + 4]);
  } else {
    double s = 0;
    for (int i = 0; i < block; ++i) s += static_cast<double>(p[i]);
    out[0] = s;
    for (int x = 1; x < w; ++x) {
      s += static_cast<double>(p[x - 1 + block]) - static_cast<double>(p[x - 1]);
      out[x] = s;
    }
  }
}

// ------------------------------------------------------------------------------------------------
// Responses. With (a, b, c) the block sums of (dx dx, dx dy, dy dy) as float:
// minimum eigenvalue (a/2 + c/2) - sqrt((a/2 - c/2)^2 + b^2), the same on every OpenCV path;
// Harris det - k tr^2 in three evaluation orders (OpenCV's AVX, SSE and scalar loops over the
// flattened image, in that order: see HarrisSplit).

enum class ResponseKind : std::uint8_t { min_eigen, harris_avx, harris_sse, harris_scalar };

[[nodiscard]] inline float min_eigen(float a, float b, float c) noexcept {
  a = no_contract(a * 0.5f);
  c = no_contract(c * 0.5f);
  const float t = a - c;
  const float u = no_contract(t * t) + no_contract(b * b);
  return (a + c) - std::sqrt(u);
}

[[nodiscard]] inline float harris(float a, float b, float c, ResponseKind kind, float kf, double k) noexcept {
  const float ac_bb = no_contract(a * c) - no_contract(b * b);
  const float ac = a + c;
  switch (kind) {
    case ResponseKind::harris_avx:
      return ac_bb - no_contract(kf * no_contract(ac * ac));
    case ResponseKind::harris_sse:
      return ac_bb - no_contract(no_contract(kf * ac) * ac);
    default: {
      const double t = no_contract(no_contract(k * static_cast<double>(ac)) * static_cast<double>(ac));
      return static_cast<float>(static_cast<double>(ac_bb) - t);
    }
  }
}

/// Where OpenCV's response loops change over the flattened image of n pixels: its AVX loop
/// covers [0, avx_end) in blocks of 8 (when the CPU has AVX), its SSE loop [avx_end, sse_end) in
/// blocks of 4, the scalar loop the rest. Only Harris differs between them.
struct HarrisSplit {
  long long avx_end = 0, sse_end = 0;
  static HarrisSplit of(long long n, bool have_avx) noexcept {
    HarrisSplit s;
    s.avx_end = have_avx ? n / 8 * 8 : 0;
    s.sse_end = s.avx_end + (n - s.avx_end) / 4 * 4;
    return s;
  }
  [[nodiscard]] ResponseKind at(long long j) const noexcept {
    return j < avx_end   ? ResponseKind::harris_avx
           : j < sse_end ? ResponseKind::harris_sse
                         : ResponseKind::harris_scalar;
  }
};

/// What the response kernels need besides the sums.
struct ResponseParams {
  bool harris = false;
  float kf = 0;  ///< (float) k
  double k = 0;  ///< Harris k
  HarrisSplit split;
  long long row_start = 0;  ///< flattened index of the row's first pixel
};

/// One pixel's response from the block sums.
[[nodiscard]] inline float response_px(float a, float b, float c, const ResponseParams& rp, int x) noexcept {
  if (!rp.harris) return min_eigen(a, b, c);
  return harris(a, b, c, rp.split.at(rp.row_start + x), rp.kf, rp.k);
}

/// Vertical running box sums (OpenCV's ColumnSum<double, float>: s = sum + new; out = (float) s;
/// sum = s - old) of the three channels, then the response, for columns [x0, x1); returns the
/// largest response (or `mx` when none is larger).
inline float column_response_portable(double* const sum[3], const double* const add[3], const double* const sub[3],
                                      int x0, int x1, const ResponseParams& rp, float* out, float mx) noexcept {
  for (int x = x0; x < x1; ++x) {
    float f[3];
    for (int c = 0; c < 3; ++c) {
      const double s = sum[c][x] + add[c][x];
      f[c] = static_cast<float>(s);
      sum[c][x] = s - sub[c][x];
    }
    const float r = response_px(f[0], f[1], f[2], rp, x);
    out[x] = r;
    mx = std::max(mx, r);
  }
  return mx;
}

/// OpenCV's threshold(TOZERO): v when v > t, else 0.
[[nodiscard]] inline float to_zero(float v, float t) noexcept { return v > t ? v : 0.f; }

/// Local maxima of row y (rows up, mid, dn of the response): calls `emit(x)` in increasing x for
/// x in [x0, x1) where v = to_zero(mid[x]) is non-zero and equals the maximum of to_zero over
/// the 3 x 3 neighbourhood (OpenCV's dilate comparison). With t >= 0 that is: mid[x] > t and
/// mid[x] >= its 8 neighbours (a neighbour not above t is below mid[x] anyway).
template <class Emit>
inline void local_max_portable(const float* up, const float* mid, const float* dn, int x0, int x1, float t,
                               Emit&& emit) {
  if (t >= 0.f) {
    for (int x = x0; x < x1; ++x) {
      const float v = mid[x];
      if (!(v > t)) continue;
      if (v >= up[x - 1] && v >= up[x] && v >= up[x + 1] && v >= mid[x - 1] && v >= mid[x + 1] && v >= dn[x - 1] &&
          v >= dn[x] && v >= dn[x + 1])
        emit(x);
    }
    return;
  }
  for (int x = x0; x < x1; ++x) {
    const float v = to_zero(mid[x], t);
    if (v == 0.f) continue;
    float m = v;
    for (int d = -1; d <= 1; ++d) {
      m = std::max(m, to_zero(up[x + d], t));
      m = std::max(m, to_zero(dn[x + d], t));
    }
    m = std::max(m, to_zero(mid[x - 1], t));
    m = std::max(m, to_zero(mid[x + 1], t));
    if (v == m) emit(x);
  }
}

/// Horizontal 3-maximum of a response row: out[x] = max(r[x - 1], r[x], r[x + 1]), x in [1, w - 1).
inline void hmax_row_portable(const float* r, int x0, int x1, float* out) noexcept {
  for (int x = x0; x < x1; ++x) out[x] = std::max(std::max(r[x - 1], r[x]), r[x + 1]);
}

/// Local maxima of a row from its neighbours' horizontal maxima (hup, hdn: hmax_row of the rows
/// above and below): the x in [x0, x1) where mid[x] > t and mid[x] >= its 8 neighbours (t >= 0),
/// in increasing order into `hits` (room for x1 - x0 + 8 entries); returns their count.
inline int local_max_h_portable(const float* hup, const float* mid, const float* hdn, int x0, int x1, float t,
                                int* hits) noexcept {
  int n = 0;
  for (int x = x0; x < x1; ++x) {
    const float v = mid[x];
    if (v > t && v >= hup[x] && v >= hdn[x] && v >= mid[x - 1] && v >= mid[x + 1]) hits[n++] = x;
  }
  return n;
}

#if GEOTRACK_X86
// ------------------------------------------------------------------------------------------------
// AVX2 + FMA.

__attribute__((target("avx2,fma"))) inline __m256 load8_u8_ps(const std::uint8_t* p) noexcept {
  return _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p))));
}

__attribute__((target("avx2,fma"))) inline void sobel_row_avx2(const std::uint8_t* up, const std::uint8_t* mid,
                                                               const std::uint8_t* dn, int w, SobelParams k,
                                                               const Products& out) noexcept {
  if (w < 10) {
    sobel_row_portable(up, mid, dn, w, k, out);
    return;
  }
  sobel_range_portable(up, mid, dn, w, 0, 1, k, out);
  const __m256 s = _mm256_set1_ps(k.s), s2 = _mm256_set1_ps(k.s2);
  int x = 1;
  for (; x + 8 <= w - 1; x += 8) {
    const __m256 ul = load8_u8_ps(up + x - 1), uc = load8_u8_ps(up + x), ur = load8_u8_ps(up + x + 1);
    const __m256 ml = load8_u8_ps(mid + x - 1), mr = load8_u8_ps(mid + x + 1);
    const __m256 dl = load8_u8_ps(dn + x - 1), dc = load8_u8_ps(dn + x), dr = load8_u8_ps(dn + x + 1);
    const __m256 du = _mm256_sub_ps(ur, ul), dm = _mm256_sub_ps(mr, ml), dd = _mm256_sub_ps(dr, dl);
    const __m256 gx = _mm256_fmadd_ps(_mm256_add_ps(du, dd), s, _mm256_mul_ps(dm, s2));
    const __m256 su = _mm256_fmadd_ps(ur, s, _mm256_fmadd_ps(uc, s2, _mm256_mul_ps(ul, s)));
    const __m256 sd = _mm256_fmadd_ps(dr, s, _mm256_fmadd_ps(dc, s2, _mm256_mul_ps(dl, s)));
    const __m256 gy = _mm256_sub_ps(sd, su);
    _mm256_storeu_ps(out.xx + x, _mm256_mul_ps(gx, gx));
    _mm256_storeu_ps(out.xy + x, _mm256_mul_ps(gx, gy));
    _mm256_storeu_ps(out.yy + x, _mm256_mul_ps(gy, gy));
  }
  sobel_range_portable(up, mid, dn, w, x, w, k, out);
}

__attribute__((target("avx2,fma"))) inline void box_row_avx2(const float* p, int w, int block, double* out) noexcept {
  if (block != 3 && block != 5) {
    box_row_portable(p, w, block, out);
    return;
  }
  int x = 0;
  for (; x + 4 <= w; x += 4) {
    __m256d s = _mm256_add_pd(_mm256_cvtps_pd(_mm_loadu_ps(p + x)), _mm256_cvtps_pd(_mm_loadu_ps(p + x + 1)));
    s = _mm256_add_pd(s, _mm256_cvtps_pd(_mm_loadu_ps(p + x + 2)));
    if (block == 5) {
      s = _mm256_add_pd(s, _mm256_cvtps_pd(_mm_loadu_ps(p + x + 3)));
      s = _mm256_add_pd(s, _mm256_cvtps_pd(_mm_loadu_ps(p + x + 4)));
    }
    _mm256_storeu_pd(out + x, s);
  }
  if (x < w) box_row_portable(p + x, w - x, block, out + x);
}

/// The minimum eigenvalue of 8 pixels (OpenCV's formula, no fused multiply-add).
__attribute__((target("avx2,fma"))) inline __m256 min_eigen_avx2(__m256 a, __m256 b, __m256 c) noexcept {
  using geotrack::detail::no_contract_v;
  const __m256 half = _mm256_set1_ps(0.5f);
  a = no_contract_v(_mm256_mul_ps(a, half));
  c = no_contract_v(_mm256_mul_ps(c, half));
  const __m256 t = _mm256_sub_ps(a, c);
  const __m256 u = _mm256_add_ps(no_contract_v(_mm256_mul_ps(t, t)), no_contract_v(_mm256_mul_ps(b, b)));
  return _mm256_sub_ps(_mm256_add_ps(a, c), _mm256_sqrt_ps(u));
}

/// Harris of 8 pixels in OpenCV's AVX order: (a c - b b) - k ((a + c) (a + c)).
__attribute__((target("avx2,fma"))) inline __m256 harris_avx_avx2(__m256 a, __m256 b, __m256 c, __m256 k) noexcept {
  using geotrack::detail::no_contract_v;
  const __m256 ac_bb = _mm256_sub_ps(no_contract_v(_mm256_mul_ps(a, c)), no_contract_v(_mm256_mul_ps(b, b)));
  const __m256 ac = _mm256_add_ps(a, c);
  return _mm256_sub_ps(ac_bb, no_contract_v(_mm256_mul_ps(k, no_contract_v(_mm256_mul_ps(ac, ac)))));
}

/// The end of the columns of a row that OpenCV's AVX response loop covers (all of them for the
/// minimum eigenvalue).
[[nodiscard]] inline int vector_response_end(const ResponseParams& rp, int w) noexcept {
  if (!rp.harris) return w;
  const long long e = rp.split.avx_end - rp.row_start;
  return static_cast<int>(std::clamp<long long>(e, 0, w));
}

/// One column-sum step of 4 doubles: s = sum + new; sum = s - old; returns (float) s.
__attribute__((target("avx2,fma"))) inline __m128 column_step_avx2(double* sp, const double* ap,
                                                                   const double* bp) noexcept {
  const __m256d v = _mm256_add_pd(_mm256_loadu_pd(sp), _mm256_loadu_pd(ap));
  _mm256_storeu_pd(sp, _mm256_sub_pd(v, _mm256_loadu_pd(bp)));
  return _mm256_cvtpd_ps(v);
}

__attribute__((target("avx2,fma"))) inline float column_response_avx2(double* const sum[3], const double* const add[3],
                                                                      const double* const sub[3], int w,
                                                                      const ResponseParams& rp, float* out,
                                                                      float mx) noexcept {
  const int xv = vector_response_end(rp, w);
  const bool harris = rp.harris;
  const __m256 kf = _mm256_set1_ps(rp.kf);
  __m256 vmax = _mm256_set1_ps(mx);
  double *const s0 = sum[0], *const s1 = sum[1], *const s2 = sum[2];
  const double *const a0 = add[0], *const a1 = add[1], *const a2 = add[2];
  const double *const b0 = sub[0], *const b1 = sub[1], *const b2 = sub[2];
  int x = 0;
  for (; x + 8 <= xv; x += 8) {
    const __m256 fa =
        _mm256_set_m128(column_step_avx2(s0 + x + 4, a0 + x + 4, b0 + x + 4), column_step_avx2(s0 + x, a0 + x, b0 + x));
    const __m256 fb =
        _mm256_set_m128(column_step_avx2(s1 + x + 4, a1 + x + 4, b1 + x + 4), column_step_avx2(s1 + x, a1 + x, b1 + x));
    const __m256 fc =
        _mm256_set_m128(column_step_avx2(s2 + x + 4, a2 + x + 4, b2 + x + 4), column_step_avx2(s2 + x, a2 + x, b2 + x));
    const __m256 r = harris ? harris_avx_avx2(fa, fb, fc, kf) : min_eigen_avx2(fa, fb, fc);
    _mm256_storeu_ps(out + x, r);
    vmax = _mm256_max_ps(vmax, r);
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, vmax);
  for (const float v : lanes) mx = std::max(mx, v);
  return column_response_portable(sum, add, sub, x, w, rp, out, mx);
}

template <class Emit>
__attribute__((target("avx2,fma"))) inline void local_max_avx2(const float* up, const float* mid, const float* dn,
                                                               int x0, int x1, float t, Emit&& emit) {
  if (!(t >= 0.f)) {  // the general comparison (rare: every response negative)
    local_max_portable(up, mid, dn, x0, x1, t, emit);
    return;
  }
  const __m256 vt = _mm256_set1_ps(t);
  int x = x0;
  for (; x + 8 <= x1; x += 8) {
    const __m256 v = _mm256_loadu_ps(mid + x);
    const int above = _mm256_movemask_ps(_mm256_cmp_ps(v, vt, _CMP_GT_OQ));
    if (above == 0) continue;
    __m256 m = _mm256_max_ps(_mm256_loadu_ps(mid + x - 1), _mm256_loadu_ps(mid + x + 1));
    for (int d = -1; d <= 1; ++d)
      m = _mm256_max_ps(m, _mm256_max_ps(_mm256_loadu_ps(up + x + d), _mm256_loadu_ps(dn + x + d)));
    unsigned hit = static_cast<unsigned>(above & _mm256_movemask_ps(_mm256_cmp_ps(v, m, _CMP_GE_OQ)));
    while (hit) {
      emit(x + __builtin_ctz(hit));
      hit &= hit - 1;
    }
  }
  local_max_portable(up, mid, dn, x, x1, t, emit);
}

__attribute__((target("avx2,fma"))) inline void hmax_row_avx2(const float* r, int x0, int x1, float* out) noexcept {
  int x = x0;
  for (; x + 8 <= x1; x += 8)
    _mm256_storeu_ps(out + x, _mm256_max_ps(_mm256_max_ps(_mm256_loadu_ps(r + x - 1), _mm256_loadu_ps(r + x)),
                                            _mm256_loadu_ps(r + x + 1)));
  hmax_row_portable(r, x, x1, out);
}

__attribute__((target("avx2,fma"))) inline int local_max_h_avx2(const float* hup, const float* mid, const float* hdn,
                                                                int x0, int x1, float t, int* hits) noexcept {
  const __m256 vt = _mm256_set1_ps(t);
  int n = 0, x = x0;
  for (; x + 8 <= x1; x += 8) {
    const __m256 v = _mm256_loadu_ps(mid + x);
    const int above = _mm256_movemask_ps(_mm256_cmp_ps(v, vt, _CMP_GT_OQ));
    if (above == 0) continue;
    const __m256 m = _mm256_max_ps(_mm256_max_ps(_mm256_loadu_ps(hup + x), _mm256_loadu_ps(hdn + x)),
                                   _mm256_max_ps(_mm256_loadu_ps(mid + x - 1), _mm256_loadu_ps(mid + x + 1)));
    const auto hit = static_cast<unsigned>(above & _mm256_movemask_ps(_mm256_cmp_ps(v, m, _CMP_GE_OQ)));
    if (hit == 0) continue;
    for (int l = 0; l < 8; ++l) {  // branch-free compaction (writes up to 8 past the count)
      hits[n] = x + l;
      n += static_cast<int>((hit >> l) & 1u);
    }
  }
  return n + local_max_h_portable(hup, mid, hdn, x, x1, t, hits + n);
}

// ------------------------------------------------------------------------------------------------
// AVX-512 (F): 16 floats / 8 doubles per vector; the responses reuse the AVX2 formulas.

__attribute__((target("avx512f,avx2,fma"))) inline __m512 load16_u8_ps(const std::uint8_t* p) noexcept {
  return _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p))));
}

__attribute__((target("avx512f,avx2,fma"))) inline void sobel_row_avx512(const std::uint8_t* up,
                                                                         const std::uint8_t* mid,
                                                                         const std::uint8_t* dn, int w, SobelParams k,
                                                                         const Products& out) noexcept {
  if (w < 18) {
    sobel_row_avx2(up, mid, dn, w, k, out);
    return;
  }
  sobel_range_portable(up, mid, dn, w, 0, 1, k, out);
  const __m512 s = _mm512_set1_ps(k.s), s2 = _mm512_set1_ps(k.s2);
  int x = 1;
  for (; x + 16 <= w - 1; x += 16) {
    const __m512 ul = load16_u8_ps(up + x - 1), uc = load16_u8_ps(up + x), ur = load16_u8_ps(up + x + 1);
    const __m512 ml = load16_u8_ps(mid + x - 1), mr = load16_u8_ps(mid + x + 1);
    const __m512 dl = load16_u8_ps(dn + x - 1), dc = load16_u8_ps(dn + x), dr = load16_u8_ps(dn + x + 1);
    const __m512 du = _mm512_sub_ps(ur, ul), dm = _mm512_sub_ps(mr, ml), dd = _mm512_sub_ps(dr, dl);
    const __m512 gx = _mm512_fmadd_ps(_mm512_add_ps(du, dd), s, _mm512_mul_ps(dm, s2));
    const __m512 su = _mm512_fmadd_ps(ur, s, _mm512_fmadd_ps(uc, s2, _mm512_mul_ps(ul, s)));
    const __m512 sd = _mm512_fmadd_ps(dr, s, _mm512_fmadd_ps(dc, s2, _mm512_mul_ps(dl, s)));
    const __m512 gy = _mm512_sub_ps(sd, su);
    _mm512_storeu_ps(out.xx + x, _mm512_mul_ps(gx, gx));
    _mm512_storeu_ps(out.xy + x, _mm512_mul_ps(gx, gy));
    _mm512_storeu_ps(out.yy + x, _mm512_mul_ps(gy, gy));
  }
  sobel_range_portable(up, mid, dn, w, x, w, k, out);
}

__attribute__((target("avx512f,avx2,fma"))) inline void box_row_avx512(const float* p, int w, int block,
                                                                       double* out) noexcept {
  if (block != 3 && block != 5) {
    box_row_portable(p, w, block, out);
    return;
  }
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    __m512d s = _mm512_add_pd(_mm512_cvtps_pd(_mm256_loadu_ps(p + x)), _mm512_cvtps_pd(_mm256_loadu_ps(p + x + 1)));
    s = _mm512_add_pd(s, _mm512_cvtps_pd(_mm256_loadu_ps(p + x + 2)));
    if (block == 5) {
      s = _mm512_add_pd(s, _mm512_cvtps_pd(_mm256_loadu_ps(p + x + 3)));
      s = _mm512_add_pd(s, _mm512_cvtps_pd(_mm256_loadu_ps(p + x + 4)));
    }
    _mm512_storeu_pd(out + x, s);
  }
  if (x < w) box_row_avx2(p + x, w - x, block, out + x);
}

/// One column-sum step of 8 doubles: s = sum + new; sum = s - old; returns (float) s.
__attribute__((target("avx512f,avx2,fma"))) inline __m256 column_step_avx512(double* sp, const double* ap,
                                                                             const double* bp) noexcept {
  const __m512d v = _mm512_add_pd(_mm512_loadu_pd(sp), _mm512_loadu_pd(ap));
  _mm512_storeu_pd(sp, _mm512_sub_pd(v, _mm512_loadu_pd(bp)));
  return _mm512_cvtpd_ps(v);
}

__attribute__((target("avx512f,avx2,fma"))) inline float column_response_avx512(double* const sum[3],
                                                                                const double* const add[3],
                                                                                const double* const sub[3], int w,
                                                                                const ResponseParams& rp, float* out,
                                                                                float mx) noexcept {
  const int xv = vector_response_end(rp, w);
  const bool harris = rp.harris;
  const __m256 kf = _mm256_set1_ps(rp.kf);
  __m256 vmax = _mm256_set1_ps(mx);
  double *const s0 = sum[0], *const s1 = sum[1], *const s2 = sum[2];
  const double *const a0 = add[0], *const a1 = add[1], *const a2 = add[2];
  const double *const b0 = sub[0], *const b1 = sub[1], *const b2 = sub[2];
  int x = 0;
  for (; x + 8 <= xv; x += 8) {
    const __m256 fa = column_step_avx512(s0 + x, a0 + x, b0 + x);
    const __m256 fb = column_step_avx512(s1 + x, a1 + x, b1 + x);
    const __m256 fc = column_step_avx512(s2 + x, a2 + x, b2 + x);
    const __m256 r = harris ? harris_avx_avx2(fa, fb, fc, kf) : min_eigen_avx2(fa, fb, fc);
    _mm256_storeu_ps(out + x, r);
    vmax = _mm256_max_ps(vmax, r);
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, vmax);
  for (const float v : lanes) mx = std::max(mx, v);
  return column_response_portable(sum, add, sub, x, w, rp, out, mx);
}

template <class Emit>
__attribute__((target("avx512f,avx2,fma"))) inline void local_max_avx512(const float* up, const float* mid,
                                                                         const float* dn, int x0, int x1, float t,
                                                                         Emit&& emit) {
  if (!(t >= 0.f)) {
    local_max_portable(up, mid, dn, x0, x1, t, emit);
    return;
  }
  const __m512 vt = _mm512_set1_ps(t);
  int x = x0;
  for (; x + 16 <= x1; x += 16) {
    const __m512 v = _mm512_loadu_ps(mid + x);
    const __mmask16 above = _mm512_cmp_ps_mask(v, vt, _CMP_GT_OQ);
    if (above == 0) continue;
    __m512 m = _mm512_max_ps(_mm512_loadu_ps(mid + x - 1), _mm512_loadu_ps(mid + x + 1));
    for (int d = -1; d <= 1; ++d)
      m = _mm512_max_ps(m, _mm512_max_ps(_mm512_loadu_ps(up + x + d), _mm512_loadu_ps(dn + x + d)));
    unsigned hit = static_cast<unsigned>(_mm512_mask_cmp_ps_mask(above, v, m, _CMP_GE_OQ));
    while (hit) {
      emit(x + __builtin_ctz(hit));
      hit &= hit - 1;
    }
  }
  local_max_avx2(up, mid, dn, x, x1, t, emit);
}

__attribute__((target("avx512f,avx2,fma"))) inline void hmax_row_avx512(const float* r, int x0, int x1,
                                                                        float* out) noexcept {
  int x = x0;
  for (; x + 16 <= x1; x += 16)
    _mm512_storeu_ps(out + x, _mm512_max_ps(_mm512_max_ps(_mm512_loadu_ps(r + x - 1), _mm512_loadu_ps(r + x)),
                                            _mm512_loadu_ps(r + x + 1)));
  hmax_row_avx2(r, x, x1, out);
}

__attribute__((target("avx512f,avx2,fma"))) inline int local_max_h_avx512(const float* hup, const float* mid,
                                                                          const float* hdn, int x0, int x1, float t,
                                                                          int* hits) noexcept {
  const __m512 vt = _mm512_set1_ps(t);
  const __m512i lanes = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  int n = 0, x = x0;
  for (; x + 16 <= x1; x += 16) {
    const __m512 v = _mm512_loadu_ps(mid + x);
    const __mmask16 above = _mm512_cmp_ps_mask(v, vt, _CMP_GT_OQ);
    if (above == 0) continue;
    const __m512 m = _mm512_max_ps(_mm512_max_ps(_mm512_loadu_ps(hup + x), _mm512_loadu_ps(hdn + x)),
                                   _mm512_max_ps(_mm512_loadu_ps(mid + x - 1), _mm512_loadu_ps(mid + x + 1)));
    const __mmask16 hit = _mm512_mask_cmp_ps_mask(above, v, m, _CMP_GE_OQ);
    _mm512_mask_compressstoreu_epi32(hits + n, hit, _mm512_add_epi32(lanes, _mm512_set1_epi32(x)));
    n += __builtin_popcount(static_cast<unsigned>(hit));
  }
  return n + local_max_h_avx2(hup, mid, hdn, x, x1, t, hits + n);
}
#endif  // GEOTRACK_X86

}  // namespace geotrack::features::detail

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
