// SPDX-License-Identifier: MIT
/// @file The campaign's colour stage in one pass per pixel: brightness table, BGR -> HSV, S table,
/// HSV -> BGR, optional output table, equal to OpenCV 4's `cvtColor` 8-bit conversions. BGR2HSV is
/// OpenCV's integer formula (12-bit division tables, one formula on every path); HSV2BGR is the
/// float formula of OpenCV's vector body (scaled to [0, 1], two fused multiply-adds, truncation),
/// which OpenCV applies to the leading `vector_end` pixels of a row (a multiple of its block, found
/// by `hsv2bgr_vector_end`); the other pixels of a row go through `cv::cvtColor` itself. Both
/// formulas are checked against `cv::cvtColor` on every input once per process
/// (`own_hsv_verified`) before they are used; tests/campaign/photometric_test.cpp does the same.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "geotrack/core/platform.hpp"

namespace geotrack::campaign::detail {

/// OpenCV's BGR2HSV division tables: s = diff * sdiv[v] and h = num * hdiv[diff], 12 fraction bits.
struct HsvDivTables {
  alignas(64) std::array<std::int32_t, 256> sdiv{}, hdiv{};
  HsvDivTables() {
    for (int i = 1; i < 256; ++i) {
      sdiv[static_cast<std::size_t>(i)] = cv::saturate_cast<int>((255 << 12) / (1. * i));
      hdiv[static_cast<std::size_t>(i)] = cv::saturate_cast<int>((180 << 12) / (6. * i));
    }
  }
};
[[nodiscard]] inline const HsvDivTables& hsv_div_tables() {
  static const HsvDivTables t;
  return t;
}

/// The per-pixel tables of one trial (any may be the identity).
struct ColourTables {
  const std::uint8_t* brightness;  ///< applied to B, G, R before the conversion
  const std::uint8_t* saturation;  ///< applied to S
  const std::uint8_t* out;         ///< applied to the result (nullptr: none)
};

/// BGR -> HSV (H in [0, 180)), OpenCV's 8-bit integer formula.
inline void bgr2hsv_pixel(int b, int g, int r, int& h, int& s, int& v) noexcept {
  const HsvDivTables& t = hsv_div_tables();
  v = std::max(b, std::max(g, r));
  const int vmin = std::min(b, std::min(g, r));
  const int diff = v - vmin;
  s = (diff * t.sdiv[static_cast<std::size_t>(v)] + (1 << 11)) >> 12;
  int num;
  if (v == r)
    num = g - b;
  else if (v == g)
    num = b - r + 2 * diff;
  else
    num = r - g + 4 * diff;
  h = (num * t.hdiv[static_cast<std::size_t>(diff)] + (1 << 11)) >> 12;
  if (h < 0) h += 180;
}

/// HSV -> BGR with the float formula of OpenCV's vector body (truncating).
inline void hsv2bgr_vector_pixel(int h8, int s8, int v8, std::uint8_t* bgr) noexcept {
  const float hscale = 6.f / 180;
  const float h = static_cast<float>(h8) * hscale;
  const float s = static_cast<float>(s8) * (1.f / 255.f), v = static_cast<float>(v8) * (1.f / 255.f);
  const float pre = std::trunc(h);
  const float f = h - pre;
  const float tab0 = v, tab1 = v * (1.f - s), tab2 = v * std::fma(-s, f, 1.f), tab3 = v * std::fma(-s, 1.f - f, 1.f);
  float b, g, r;
  switch (static_cast<int>(pre)) {
    case 0:
      b = tab1;
      g = tab3;
      r = tab0;
      break;
    case 1:
      b = tab1;
      g = tab0;
      r = tab2;
      break;
    case 2:
      b = tab3;
      g = tab0;
      r = tab1;
      break;
    case 3:
      b = tab0;
      g = tab2;
      r = tab1;
      break;
    case 4:
      b = tab0;
      g = tab1;
      r = tab3;
      break;
    default:
      b = tab2;
      g = tab1;
      r = tab0;
      break;
  }
  auto q = [](float x) { return static_cast<std::uint8_t>(std::clamp(static_cast<int>(x * 255.f), 0, 255)); };
  bgr[0] = q(b);
  bgr[1] = q(g);
  bgr[2] = q(r);
}

/// The colour stage of `n` pixels with the portable code (all with the vector-body formula).
inline void colour_portable(const std::uint8_t* src, std::uint8_t* dst, int n, const ColourTables& t) noexcept {
  for (int x = 0; x < n; ++x, src += 3, dst += 3) {
    int h, s, v;
    bgr2hsv_pixel(t.brightness[src[0]], t.brightness[src[1]], t.brightness[src[2]], h, s, v);
    hsv2bgr_vector_pixel(h, t.saturation[s], v, dst);
    if (t.out)
      for (int c = 0; c < 3; ++c) dst[c] = t.out[dst[c]];
  }
}

#if GEOTRACK_X86
#define GEOTRACK_HSV_AVX512 __attribute__((target("avx512f,avx512bw,avx512vbmi")))
// GCC 12 reports the intrinsics' own `_mm512_undefined_*` pass-through operands (all lanes are
// written) as maybe-uninitialized once they are inlined here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

GEOTRACK_HSV_AVX512 inline __m512i hsv_lut64(__m512i x, const __m512i* t) {
  const __m512i lo = _mm512_permutex2var_epi8(t[0], x, t[1]);
  const __m512i hi = _mm512_permutex2var_epi8(t[2], x, t[3]);
  return _mm512_mask_blend_epi8(_mm512_movepi8_mask(x), lo, hi);
}

/// Float -> integer with truncation, after the scale by 255. No clamp: the values are in [0, 255]
/// for every HSV input (verify_own_hsv checks all of them, so a value out of range would be found).
GEOTRACK_HSV_AVX512 inline __m512i hsv_quant(__m512 c) {
  constexpr int kRn = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  return _mm512_cvtt_roundps_epi32(_mm512_mul_round_ps(c, _mm512_set1_ps(255.f), kRn), _MM_FROUND_NO_EXC);
}

/// HSV -> BGR of 16 pixels (H, S, V in 32-bit lanes), OpenCV's vector formula; returns
/// B | G << 8 | R << 16 per lane. Embedded-rounding operations, so that the compiler cannot
/// contract them into other fused multiply-adds than the two of the formula.
GEOTRACK_HSV_AVX512 inline __m512i hsv2bgr16(__m512i h, __m512i s, __m512i v) {
  constexpr int kRn = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  const __m512 one = _mm512_set1_ps(1.f), inv255 = _mm512_set1_ps(1.f / 255.f);
  const __m512 hf = _mm512_mul_round_ps(_mm512_cvtepi32_ps(h), _mm512_set1_ps(6.f / 180), kRn);
  const __m512 sf = _mm512_mul_round_ps(_mm512_cvtepi32_ps(s), inv255, kRn);
  const __m512 vf = _mm512_mul_round_ps(_mm512_cvtepi32_ps(v), inv255, kRn);
  const __m512 pre = _mm512_roundscale_ps(hf, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC);
  const __m512 f = _mm512_sub_round_ps(hf, pre, kRn);
  const __m512 tab0 = vf;
  const __m512 tab1 = _mm512_mul_round_ps(vf, _mm512_sub_round_ps(one, sf, kRn), kRn);
  const __m512 tab2 = _mm512_mul_round_ps(vf, _mm512_fnmadd_round_ps(sf, f, one, kRn), kRn);
  const __m512 tab3 =
      _mm512_mul_round_ps(vf, _mm512_fnmadd_round_ps(sf, _mm512_sub_round_ps(one, f, kRn), one, kRn), kRn);
  const __m512i sec = _mm512_cvttps_epi32(pre);
  const __mmask16 s0 = _mm512_cmpeq_epi32_mask(sec, _mm512_set1_epi32(0)),
                  s1 = _mm512_cmpeq_epi32_mask(sec, _mm512_set1_epi32(1)),
                  s2 = _mm512_cmpeq_epi32_mask(sec, _mm512_set1_epi32(2)),
                  s3 = _mm512_cmpeq_epi32_mask(sec, _mm512_set1_epi32(3)),
                  s4 = _mm512_cmpeq_epi32_mask(sec, _mm512_set1_epi32(4));
  __m512 bf = tab2, gf = tab1, rf = tab0;  // sector 5
  bf = _mm512_mask_mov_ps(bf, s0 | s1, tab1);
  bf = _mm512_mask_mov_ps(bf, s2, tab3);
  bf = _mm512_mask_mov_ps(bf, s3 | s4, tab0);
  gf = _mm512_mask_mov_ps(gf, s0, tab3);
  gf = _mm512_mask_mov_ps(gf, s1 | s2, tab0);
  gf = _mm512_mask_mov_ps(gf, s3, tab2);
  rf = _mm512_mask_mov_ps(rf, s1, tab2);
  rf = _mm512_mask_mov_ps(rf, s2 | s3, tab1);
  rf = _mm512_mask_mov_ps(rf, s4, tab3);
  return _mm512_or_si512(hsv_quant(bf),
                         _mm512_or_si512(_mm512_slli_epi32(hsv_quant(gf), 8), _mm512_slli_epi32(hsv_quant(rf), 16)));
}

/// Byte permutations between 16 packed 3-byte pixels and 16 32-bit lanes.
struct HsvShuffles {
  alignas(64) std::uint8_t c0[64], c1[64], c2[64], pack[64];
  HsvShuffles() {
    for (int j = 0; j < 64; ++j) {
      c0[j] = static_cast<std::uint8_t>(3 * (j / 4));
      c1[j] = static_cast<std::uint8_t>(3 * (j / 4) + 1);
      c2[j] = static_cast<std::uint8_t>(3 * (j / 4) + 2);
      pack[j] = static_cast<std::uint8_t>(4 * (j / 3) + j % 3);  // bytes 48..63 unused
    }
  }
};
[[nodiscard]] inline const HsvShuffles& hsv_shuffles() {
  static const HsvShuffles s;
  return s;
}

/// HSV -> BGR of `n` pixels with the vector formula, 16 at a time (for the proof on all inputs).
GEOTRACK_HSV_AVX512 inline void hsv2bgr_avx512(const std::uint8_t* src, std::uint8_t* dst, int n) {
  const HsvShuffles& sh = hsv_shuffles();
  const __m512i i0 = _mm512_load_si512(sh.c0), i1 = _mm512_load_si512(sh.c1), i2 = _mm512_load_si512(sh.c2),
                ip = _mm512_load_si512(sh.pack);
  const __mmask64 low = 0x1111111111111111ULL, m48 = (__mmask64{1} << 48) - 1;
  int x = 0;
  for (; x + 16 <= n; x += 16, src += 48, dst += 48) {
    const __m512i raw = _mm512_maskz_loadu_epi8(m48, src);
    const __m512i packed =
        hsv2bgr16(_mm512_maskz_permutexvar_epi8(low, i0, raw), _mm512_maskz_permutexvar_epi8(low, i1, raw),
                  _mm512_maskz_permutexvar_epi8(low, i2, raw));
    _mm512_mask_storeu_epi8(dst, m48, _mm512_permutexvar_epi8(ip, packed));
  }
  for (; x < n; ++x, src += 3, dst += 3) hsv2bgr_vector_pixel(src[0], src[1], src[2], dst);
}

/// The colour stage of `n` pixels, 16 at a time.
GEOTRACK_HSV_AVX512 inline void colour_avx512(const std::uint8_t* src, std::uint8_t* dst, int n,
                                              const ColourTables& t) {
  __m512i tb[4], ts[4], to[4];
  for (int i = 0; i < 4; ++i) {
    tb[i] = _mm512_loadu_si512(t.brightness + 64 * i);
    ts[i] = _mm512_loadu_si512(t.saturation + 64 * i);
    to[i] = _mm512_loadu_si512((t.out ? t.out : t.saturation) + 64 * i);
  }
  const HsvShuffles& sh = hsv_shuffles();
  const __m512i idx_b = _mm512_load_si512(sh.c0), idx_g = _mm512_load_si512(sh.c1), idx_r = _mm512_load_si512(sh.c2),
                idx_p = _mm512_load_si512(sh.pack);
  const __mmask64 low = 0x1111111111111111ULL, m48 = (__mmask64{1} << 48) - 1;
  const __m512 k255x4096 = _mm512_set1_ps(255.f * 4096.f), k30x4096 = _mm512_set1_ps(30.f * 4096.f);
  const __m512i round12 = _mm512_set1_epi32(1 << 11), h180 = _mm512_set1_epi32(180), zero = _mm512_setzero_si512();
  int x = 0;
  for (; x + 16 <= n; x += 16, src += 48, dst += 48) {
    // a full 64-byte load while 6 more pixels follow (masked loads at a 48-byte stride are slow)
    _mm_prefetch(reinterpret_cast<const char*>(src) + 1024, _MM_HINT_T0);
    const __m512i in = x + 22 <= n ? _mm512_loadu_si512(src) : _mm512_maskz_loadu_epi8(m48, src);
    const __m512i raw = hsv_lut64(in, tb);
    const __m512i b = _mm512_maskz_permutexvar_epi8(low, idx_b, raw);
    const __m512i g = _mm512_maskz_permutexvar_epi8(low, idx_g, raw);
    const __m512i r = _mm512_maskz_permutexvar_epi8(low, idx_r, raw);
    const __m512i v = _mm512_max_epi32(b, _mm512_max_epi32(g, r));
    const __m512i diff = _mm512_sub_epi32(v, _mm512_min_epi32(b, _mm512_min_epi32(g, r)));
    // the division tables recomputed in float (round to nearest; equal to OpenCV's tables for
    // every index, which verify_own_hsv proves) instead of gathers, slow on CPUs with the GDS fix
    const __mmask16 vz = _mm512_cmpneq_epi32_mask(v, zero), dz = _mm512_cmpneq_epi32_mask(diff, zero);
    const __m512i sdiv = _mm512_maskz_cvtps_epi32(vz, _mm512_maskz_div_ps(vz, k255x4096, _mm512_cvtepi32_ps(v)));
    const __m512i hdiv = _mm512_maskz_cvtps_epi32(dz, _mm512_maskz_div_ps(dz, k30x4096, _mm512_cvtepi32_ps(diff)));
    __m512i s = _mm512_srai_epi32(_mm512_add_epi32(_mm512_mullo_epi32(diff, sdiv), round12), 12);
    const __mmask16 vr = _mm512_cmpeq_epi32_mask(v, r), vg = _mm512_cmpeq_epi32_mask(v, g);
    const __m512i d2 = _mm512_slli_epi32(diff, 1);
    __m512i num = _mm512_add_epi32(_mm512_sub_epi32(r, g), _mm512_slli_epi32(d2, 1));  // r - g + 4 diff
    num = _mm512_mask_mov_epi32(num, vg, _mm512_add_epi32(_mm512_sub_epi32(b, r), d2));
    num = _mm512_mask_mov_epi32(num, vr, _mm512_sub_epi32(g, b));
    __m512i h = _mm512_srai_epi32(_mm512_add_epi32(_mm512_mullo_epi32(num, hdiv), round12), 12);
    h = _mm512_mask_add_epi32(h, _mm512_cmplt_epi32_mask(h, zero), h, h180);
    s = _mm512_and_si512(hsv_lut64(s, ts), _mm512_set1_epi32(0xFF));
    __m512i bytes = _mm512_permutexvar_epi8(idx_p, hsv2bgr16(h, s, v));
    if (t.out) bytes = hsv_lut64(bytes, to);
    _mm512_mask_storeu_epi8(dst, m48, bytes);
  }
  colour_portable(src, dst, n - x, t);
}
#pragma GCC diagnostic pop
#undef GEOTRACK_HSV_AVX512
#endif

/// The colour stage of `n` pixels on the chosen path.
inline void colour_pixels(const std::uint8_t* src, std::uint8_t* dst, int n, const ColourTables& t, bool avx512) {
#if GEOTRACK_X86
  if (avx512) return colour_avx512(src, dst, n, t);
#endif
  (void)avx512;
  colour_portable(src, dst, n, t);
}

/// The number of leading pixels of a `width`-pixel row that OpenCV's HSV2BGR runs through its
/// vector body (found with a probe row whose pixel (0, 128, 255) gives 126 there and 127 in the
/// scalar code); -1 when the row is not such a prefix followed by scalar pixels.
[[nodiscard]] inline int hsv2bgr_vector_end(int width) {
  const cv::Mat probe(1, width, CV_8UC3, cv::Scalar(0, 128, 255));
  cv::Mat out;
  cv::cvtColor(probe, out, cv::COLOR_HSV2BGR);
  int end = 0;
  while (end < width && out.at<cv::Vec3b>(0, end)[0] == 126) ++end;
  for (int x = end; x < width; ++x)
    if (out.at<cv::Vec3b>(0, x)[0] != 127) return -1;
  return end;
}

/// Whether the two formulas equal `cv::cvtColor` on every input: all 2^24 BGR values (BGR2HSV)
/// and all 180 x 256 x 256 HSV values (HSV2BGR, in rows that OpenCV runs through its vector body),
/// for the chosen path. Chunks of 65 536 pixels, so the check needs little memory.
[[nodiscard]] inline bool verify_own_hsv(bool avx512) {
  std::array<std::uint8_t, 256> id{};
  for (int i = 0; i < 256; ++i) id[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  if (hsv2bgr_vector_end(256) != 256) return false;
  cv::Mat in(256, 256, CV_8UC3), want, hsv(256, 256, CV_8UC3);
  // BGR2HSV: for each r, all (b, g); checked through the H, S, V it produces
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g)
      for (int b = 0; b < 256; ++b) {
        auto* p = in.ptr<std::uint8_t>(g) + 3 * b;
        p[0] = static_cast<std::uint8_t>(b);
        p[1] = static_cast<std::uint8_t>(g);
        p[2] = static_cast<std::uint8_t>(r);
      }
    cv::cvtColor(in, want, cv::COLOR_BGR2HSV);
    for (int y = 0; y < 256; ++y) {
      const auto* p = in.ptr<std::uint8_t>(y);
      const auto* w = want.ptr<std::uint8_t>(y);
      for (int x = 0; x < 256; ++x) {
        int h, s, v;
        bgr2hsv_pixel(p[3 * x], p[3 * x + 1], p[3 * x + 2], h, s, v);
        if (h != w[3 * x] || s != w[3 * x + 1] || v != w[3 * x + 2]) return false;
      }
    }
  }
  // HSV2BGR (the path's own code) on all triples
  cv::Mat mine(256, 256, CV_8UC3);
  for (int h = 0; h < 180; ++h) {
    for (int s = 0; s < 256; ++s)
      for (int v = 0; v < 256; ++v) {
        auto* p = in.ptr<std::uint8_t>(s) + 3 * v;
        p[0] = static_cast<std::uint8_t>(h);
        p[1] = static_cast<std::uint8_t>(s);
        p[2] = static_cast<std::uint8_t>(v);
      }
    cv::cvtColor(in, want, cv::COLOR_HSV2BGR);
    for (int y = 0; y < 256; ++y) {
      const auto* p = in.ptr<std::uint8_t>(y);
      auto* m = mine.ptr<std::uint8_t>(y);
#if GEOTRACK_X86
      if (avx512)
        hsv2bgr_avx512(p, m, 256);
      else
#endif
        for (int x = 0; x < 256; ++x) hsv2bgr_vector_pixel(p[3 * x], p[3 * x + 1], p[3 * x + 2], m + 3 * x);
      if (std::memcmp(m, want.ptr<std::uint8_t>(y), 768) != 0) return false;
    }
  }
  // the fused stage (its own BGR2HSV, tables and HSV2BGR) equals the two cvtColor calls chained
  const ColourTables t{id.data(), id.data(), nullptr};
  for (int r = 0; r < 256; ++r) {
    for (int g = 0; g < 256; ++g)
      for (int b = 0; b < 256; ++b) {
        auto* p = in.ptr<std::uint8_t>(g) + 3 * b;
        p[0] = static_cast<std::uint8_t>(b);
        p[1] = static_cast<std::uint8_t>(g);
        p[2] = static_cast<std::uint8_t>(r);
      }
    cv::cvtColor(in, hsv, cv::COLOR_BGR2HSV);
    cv::cvtColor(hsv, want, cv::COLOR_HSV2BGR);
    for (int y = 0; y < 256; ++y) {
      colour_pixels(in.ptr<std::uint8_t>(y), mine.ptr<std::uint8_t>(y), 256, t, avx512);
      if (std::memcmp(mine.ptr<std::uint8_t>(y), want.ptr<std::uint8_t>(y), 768) != 0) return false;
    }
  }
  return true;
}

/// `verify_own_hsv` for a path, computed once per process (thread-safe).
[[nodiscard]] inline bool own_hsv_verified(bool avx512) {
  if (avx512) {
    static const bool simd = verify_own_hsv(true);
    return simd;
  }
  static const bool portable = verify_own_hsv(false);
  return portable;
}

}  // namespace geotrack::campaign::detail
