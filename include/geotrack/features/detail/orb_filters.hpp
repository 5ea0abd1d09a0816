// SPDX-License-Identifier: MIT
/// @file The two image filters of geotrack's ORB, with the same bytes as the OpenCV calls that
/// cv::ORB makes (tested against them): the pyramid's bilinear downscale, equal to
/// `cv::resize(..., INTER_LINEAR_EXACT)`, and the 7 x 7 Gaussian smoothing (sigma 2) before the
/// binary tests, equal to `cv::GaussianBlur` on a sub-matrix (OpenCV's separable float filter).
/// Portable, AVX2 and AVX-512 versions.
///
/// Bilinear, as integers: per axis, output i samples the source at s = (i + 0.5) / r - 0.5
/// (double), o = floor(s), weights w1 = round_half_even((s - o) * 256), w0 = 256 - w1;
/// outputs whose o falls before the first or on/after the last source sample take the edge
/// sample. The value is (sum_y wy sum_x wx I + 2^15) >> 16: exact integer arithmetic, so the
/// vertical and horizontal passes may run in either order.
///
/// Gaussian: R(x) = the float fused multiply-add chain k0 I(x-3) ... k6 I(x+3) along the row;
/// G = k3 R(y) then fused k_{3+i} (R(y-i) + R(y+i)) for i = 1..3; round half to even, saturate.
/// k = cv::getGaussianKernel(7, 2, CV_32F). That is OpenCV's AVX2 filter (its dispatch on a CPU
/// with AVX2 and FMA); on a CPU without FMA OpenCV multiplies and adds separately, and so do we.
#pragma once

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geotrack/features/detail/orb_kernels.hpp"

// GCC 12 reports the AVX-512 intrinsics' own placeholder (_mm512_undefined) operands as
// uninitialised once they are inlined into these kernels (false positives).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace geotrack::features::detail {

// ------------------------------------------------------------------------------------------------
// Bilinear downscale (INTER_LINEAR_EXACT).

/// One axis of the bilinear map: for output i the source index o[i] and weight w1[i] (of o + 1);
/// outputs in [0, lo) take source 0, outputs in [hi, n) the last source sample (w1 = 0 there
/// and o = the edge, so that every output can be computed the same way).
struct LinearAxis {
  std::vector<int> o, w1;
  int lo = 0, hi = 0;
};

[[nodiscard]] inline LinearAxis linear_axis(int src, int dst) {
  LinearAxis a;
  a.o.assign(static_cast<std::size_t>(dst), 0);
  a.w1.assign(static_cast<std::size_t>(dst), 0);
  a.lo = 0;
  a.hi = dst;
  const double inv = static_cast<double>(dst) / static_cast<double>(src);
  const double scale = 1.0 / inv;
  for (int i = 0; i < dst; ++i) {
    const double s = scale * (static_cast<double>(i) + 0.5) - 0.5;
    const int o = static_cast<int>(std::floor(s));
    if (o >= 0 && src > 1) {
      if (o < src - 1) {
        a.o[static_cast<std::size_t>(i)] = o;
        a.w1[static_cast<std::size_t>(i)] = static_cast<int>(std::nearbyint((s - o) * 256.0));
      } else {
        a.hi = std::min(a.hi, i);
      }
    } else {
      a.lo = std::max(a.lo, i + 1);
    }
  }
  for (int i = 0; i < a.lo; ++i) a.o[static_cast<std::size_t>(i)] = 0, a.w1[static_cast<std::size_t>(i)] = 0;
  for (int i = a.hi; i < dst; ++i) a.o[static_cast<std::size_t>(i)] = src - 1, a.w1[static_cast<std::size_t>(i)] = 0;
  return a;
}

/// A bilinear downscale from one size to another, with its tables (built once per size pair)
/// and its row buffer.
class LinearResizer {
 public:
  /// (Re)builds the tables when the sizes change.
  void prepare(cv::Size src, cv::Size dst) {
    if (src == src_ && dst == dst_) return;
    src_ = src, dst_ = dst;
    x_ = linear_axis(src.width, dst.width);
    y_ = linear_axis(src.height, dst.height);
    row_.assign(static_cast<std::size_t>(src.width) + 64, 0);
    // SIMD tables: 16 outputs per block, the block's sources within a window of 32 samples.
    const int blocks = (dst.width + 15) / 16;
    block_base_.assign(static_cast<std::size_t>(blocks), 0);
    idx_a_.assign(static_cast<std::size_t>(blocks) * 32, 0);
    idx_b_.assign(static_cast<std::size_t>(blocks) * 32, 0);
    w0_.assign(static_cast<std::size_t>(blocks) * 16, 0);
    w1_.assign(static_cast<std::size_t>(blocks) * 16, 0);
    windowed_ = src.width >= 32;
    for (int b = 0; b < blocks && windowed_; ++b) {
      const int first = b * 16;
      const int base = std::min(x_.o[static_cast<std::size_t>(first)], src.width - 32);
      block_base_[static_cast<std::size_t>(b)] = base;
      for (int j = 0; j < 16; ++j) {
        const int i = std::min(first + j, dst.width - 1);
        const int o = x_.o[static_cast<std::size_t>(i)], w = x_.w1[static_cast<std::size_t>(i)];
        const int o1 = w == 0 ? o : o + 1;
        if (o1 - base > 31 || o - base < 0) windowed_ = false;
        idx_a_[static_cast<std::size_t>(b) * 32 + static_cast<std::size_t>(j)] =
            static_cast<std::uint16_t>(std::max(0, o - base));
        idx_b_[static_cast<std::size_t>(b) * 32 + static_cast<std::size_t>(j)] =
            static_cast<std::uint16_t>(std::max(0, o1 - base));
        w0_[static_cast<std::size_t>(b) * 16 + static_cast<std::size_t>(j)] = 256 - w;
        w1_[static_cast<std::size_t>(b) * 16 + static_cast<std::size_t>(j)] = w;
      }
    }
  }

  /// dst (already of the prepared size) = bilinear(src). @pre prepare(src.size(), dst.size())
  void run(const cv::Mat& src, cv::Mat& dst, OrbPath path) {
    for (int y = 0; y < dst_.height; ++y) {
      const auto yi = static_cast<std::size_t>(y);
      const std::uint8_t* s0 = src.ptr<std::uint8_t>(y_.o[yi]);
      const int w1 = y_.w1[yi];
      const std::uint8_t* s1 = w1 == 0 ? s0 : src.ptr<std::uint8_t>(y_.o[yi] + 1);
      std::uint8_t* out = dst.ptr<std::uint8_t>(y);
      switch (path) {
#if GEOTRACK_X86
        case OrbPath::avx512:
          vertical_avx512(s0, s1, 256 - w1, w1);
          if (windowed_) {
            horizontal_avx512(out);
            break;
          }
          horizontal_portable(out);
          break;
        case OrbPath::avx2:
          vertical_avx2(s0, s1, 256 - w1, w1);
          horizontal_avx2(out);
          break;
#endif
        default:
          vertical_portable(s0, s1, 256 - w1, w1);
          horizontal_portable(out);
          break;
      }
    }
  }

 private:
  void vertical_portable(const std::uint8_t* s0, const std::uint8_t* s1, int w0, int w1) {
    for (int x = 0; x < src_.width; ++x)
      row_[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(s0[x] * w0 + s1[x] * w1);
  }
  void horizontal_portable(std::uint8_t* out) const {
    for (int i = 0; i < dst_.width; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const int o = x_.o[ii], w = x_.w1[ii];
      const std::uint32_t a = row_[static_cast<std::size_t>(o)];
      const std::uint32_t b = w == 0 ? 0u : row_[static_cast<std::size_t>(o) + 1];
      out[i] = static_cast<std::uint8_t>(
          (a * static_cast<std::uint32_t>(256 - w) + b * static_cast<std::uint32_t>(w) + (1u << 15)) >> 16);
    }
  }
#if GEOTRACK_X86
  __attribute__((target("avx512f,avx512bw,avx512vl"))) void vertical_avx512(const std::uint8_t* s0,
                                                                            const std::uint8_t* s1, int w0, int w1) {
    const __m512i a = _mm512_set1_epi16(static_cast<short>(w0)), b = _mm512_set1_epi16(static_cast<short>(w1));
    int x = 0;
    for (; x + 32 <= src_.width; x += 32) {
      const __m512i p = _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(s0 + x)));
      const __m512i q = _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(s1 + x)));
      _mm512_storeu_si512(row_.data() + x, _mm512_add_epi16(_mm512_mullo_epi16(p, a), _mm512_mullo_epi16(q, b)));
    }
    for (; x < src_.width; ++x) row_[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(s0[x] * w0 + s1[x] * w1);
  }
  __attribute__((target("avx512f,avx512bw,avx512vl"))) void horizontal_avx512(std::uint8_t* out) const {
    const __m512i half = _mm512_set1_epi32(1 << 15);
    const int blocks = (dst_.width + 15) / 16;
    for (int b = 0; b < blocks; ++b) {
      const auto bi = static_cast<std::size_t>(b);
      const __m512i win = _mm512_loadu_si512(row_.data() + block_base_[bi]);
      const __m512i ia = _mm512_loadu_si512(idx_a_.data() + bi * 32), ib = _mm512_loadu_si512(idx_b_.data() + bi * 32);
      const __m512i a = _mm512_maskz_cvtepu16_epi32(0xffff, _mm512_castsi512_si256(_mm512_permutexvar_epi16(ia, win)));
      const __m512i c = _mm512_maskz_cvtepu16_epi32(0xffff, _mm512_castsi512_si256(_mm512_permutexvar_epi16(ib, win)));
      const __m512i v =
          _mm512_add_epi32(_mm512_add_epi32(_mm512_mullo_epi32(a, _mm512_loadu_si512(w0_.data() + bi * 16)),
                                            _mm512_mullo_epi32(c, _mm512_loadu_si512(w1_.data() + bi * 16))),
                           half);
      const __m128i bytes = _mm512_maskz_cvtepi32_epi8(0xffff, _mm512_maskz_srli_epi32(0xffff, v, 16));
      const int n = std::min(16, dst_.width - b * 16);
      _mm_mask_storeu_epi8(out + b * 16, static_cast<__mmask16>((1u << n) - 1u), bytes);
    }
  }
  __attribute__((target("avx2"))) void vertical_avx2(const std::uint8_t* s0, const std::uint8_t* s1, int w0, int w1) {
    const __m256i a = _mm256_set1_epi16(static_cast<short>(w0)), b = _mm256_set1_epi16(static_cast<short>(w1));
    int x = 0;
    for (; x + 16 <= src_.width; x += 16) {
      const __m256i p = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s0 + x)));
      const __m256i q = _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s1 + x)));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(row_.data() + x),
                          _mm256_add_epi16(_mm256_mullo_epi16(p, a), _mm256_mullo_epi16(q, b)));
    }
    for (; x < src_.width; ++x) row_[static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(s0[x] * w0 + s1[x] * w1);
  }
  __attribute__((target("avx2"))) void horizontal_avx2(std::uint8_t* out) const {
    // Gathers of 32 bits at sample o read (V[o], V[o + 1]); the row buffer has slack at the end.
    const __m256i half = _mm256_set1_epi32(1 << 15), low = _mm256_set1_epi32(0xffff);
    const auto* base = reinterpret_cast<const int*>(row_.data());
    int i = 0;
    for (; i + 8 <= dst_.width; i += 8) {
      const auto ii = static_cast<std::size_t>(i);
      const __m256i o = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x_.o.data() + ii));
      const __m256i w = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x_.w1.data() + ii));
      const __m256i g = _mm256_i32gather_epi32(base, _mm256_slli_epi32(o, 1), 1);
      const __m256i a = _mm256_and_si256(g, low), c = _mm256_srli_epi32(g, 16);
      const __m256i w0 = _mm256_sub_epi32(_mm256_set1_epi32(256), w);
      const __m256i v = _mm256_srli_epi32(
          _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(a, w0), _mm256_mullo_epi32(c, w)), half), 16);
      const __m128i p16 = _mm_packus_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm_packus_epi16(p16, p16));
    }
    for (; i < dst_.width; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const int o = x_.o[ii], w = x_.w1[ii];
      const std::uint32_t a = row_[static_cast<std::size_t>(o)];
      const std::uint32_t b = w == 0 ? 0u : row_[static_cast<std::size_t>(o) + 1];
      out[i] = static_cast<std::uint8_t>(
          (a * static_cast<std::uint32_t>(256 - w) + b * static_cast<std::uint32_t>(w) + (1u << 15)) >> 16);
    }
  }
#endif

  cv::Size src_{-1, -1}, dst_{-1, -1};
  LinearAxis x_, y_;
  std::vector<std::uint16_t> row_;  ///< the vertically interpolated source row (8 fraction bits)
  bool windowed_ = false;           ///< every 16-output block's sources lie in a 32-sample window
  std::vector<int> block_base_;
  std::vector<std::uint16_t> idx_a_, idx_b_;
  std::vector<int> w0_, w1_;
};

// ------------------------------------------------------------------------------------------------
// 7 x 7 Gaussian, sigma 2 (the smoothing before the binary tests).

/// The kernel (cv::getGaussianKernel(7, 2, CV_32F)) and whether OpenCV's filter fuses (FMA).
struct GaussianKernel7 {
  std::array<float, 7> k{};
  bool fused = false;
};

[[nodiscard]] inline GaussianKernel7 gaussian_kernel7() {
  GaussianKernel7 g;
  const cv::Mat k = cv::getGaussianKernel(7, 2.0, CV_32F);
  for (int i = 0; i < 7; ++i) g.k[static_cast<std::size_t>(i)] = k.at<float>(i);
#if GEOTRACK_X86
  g.fused = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#endif
  return g;
}

/// Smooths the rectangle [x0, x1) x [y0, y1) of `src` into the same pixels of `dst` (same size);
/// @pre the rectangle lies at least 3 px inside the image (no border rule is needed).
/// `rows` is scratch (7 float rows of the rectangle's width, reused).
class Gaussian7 {
 public:
  Gaussian7() : g_(gaussian_kernel7()) {}

  void run(const ImageView& src, std::uint8_t* dst, std::ptrdiff_t dst_step, int x0, int x1, int y0, int y1,
           OrbPath path) {
    if (x1 <= x0 || y1 <= y0) return;
    width_ = x1 - x0;
    stride_ = static_cast<std::size_t>(width_ + 16);
    rows_.resize(7 * stride_);
    const auto ring = [&](int y) { return rows_.data() + static_cast<std::size_t>((y % 7 + 7) % 7) * stride_; };
    for (int y = y0 - 3; y < y0 + 3; ++y) row(src.row(y) + x0, ring(y), path);
    for (int y = y0; y < y1; ++y) {
      row(src.row(y + 3) + x0, ring(y + 3), path);
      const float* r[7];
      for (int i = 0; i < 7; ++i) r[i] = ring(y - 3 + i);
      column(r, dst + y * dst_step + x0, path);
    }
  }

 private:
  void row(const std::uint8_t* s, float* out, OrbPath path) const {
#if GEOTRACK_X86
    if (g_.fused && path == OrbPath::avx512) return row_avx512(s, out);
    if (g_.fused && path == OrbPath::avx2) return row_avx2(s, out);
    if (g_.fused) return row_fused(s, out);
#endif
    (void)path;
    row_portable(s, out);
  }
  void column(const float* const* r, std::uint8_t* out, OrbPath path) const {
#if GEOTRACK_X86
    if (g_.fused && path == OrbPath::avx512) return column_avx512(r, out);
    if (g_.fused && path == OrbPath::avx2) return column_avx2(r, out);
    if (g_.fused) return column_fused(r, out);
#endif
    (void)path;
    column_portable(r, out);
  }
#if GEOTRACK_X86
  // The portable code, compiled with hardware fused multiply-add (std::fma is otherwise a call).
  __attribute__((target("fma"))) void row_fused(const std::uint8_t* s, float* out) const { row_portable(s, out); }
  __attribute__((target("fma"))) void column_fused(const float* const* r, std::uint8_t* out) const {
    column_portable(r, out);
  }
#endif
  __attribute__((always_inline)) void row_portable(const std::uint8_t* s, float* out) const {
    const auto& k = g_.k;
    for (int x = 0; x < width_; ++x) {
      float acc = no_contract(k[0] * static_cast<float>(s[x - 3]));
      for (int j = 1; j < 7; ++j) {
        const float v = static_cast<float>(s[x - 3 + j]);
        acc = g_.fused ? std::fma(k[static_cast<std::size_t>(j)], v, acc)
                       : no_contract(k[static_cast<std::size_t>(j)] * v) + acc;
      }
      out[x] = acc;
    }
  }
  __attribute__((always_inline)) void column_portable(const float* const* r, std::uint8_t* out) const {
    const auto& k = g_.k;
    for (int x = 0; x < width_; ++x) {
      float acc = no_contract(k[3] * r[3][x]);
      for (int i = 1; i <= 3; ++i) {
        const float pair = r[3 - i][x] + r[3 + i][x];
        acc = g_.fused ? std::fma(k[static_cast<std::size_t>(3 + i)], pair, acc)
                       : no_contract(k[static_cast<std::size_t>(3 + i)] * pair) + acc;
      }
      out[x] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(std::nearbyint(acc)), 0, 255));
    }
  }
#if GEOTRACK_X86
  __attribute__((target("avx512f,avx512bw,avx512vl,fma"))) void row_avx512(const std::uint8_t* s, float* out) const {
    __m512 k[7];
    for (int j = 0; j < 7; ++j) k[j] = _mm512_set1_ps(g_.k[static_cast<std::size_t>(j)]);
    int x = 0;
    for (; x + 16 <= width_; x += 16) {  // whole steps read s[x - 3, x + 18], inside the 3 px margin
      const std::uint8_t* p = s + x - 3;
      __m512 acc = _mm512_mul_ps(
          k[0], _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)))));
#pragma GCC unroll 6
      for (int j = 1; j < 7; ++j)
        acc = _mm512_fmadd_ps(
            k[j], _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + j)))),
            acc);
      _mm512_storeu_ps(out + x, acc);
    }
    row_tail(s, out, x);
  }
  __attribute__((target("avx512f,avx512bw,avx512vl,fma"))) void column_avx512(const float* const* r,
                                                                              std::uint8_t* out) const {
    const __m512 k0 = _mm512_set1_ps(g_.k[3]), k1 = _mm512_set1_ps(g_.k[4]), k2 = _mm512_set1_ps(g_.k[5]),
                 k3 = _mm512_set1_ps(g_.k[6]);
    int x = 0;
    for (; x < width_; x += 16) {
      __m512 acc = _mm512_mul_ps(k0, _mm512_loadu_ps(r[3] + x));
      acc = _mm512_fmadd_ps(k1, _mm512_add_ps(_mm512_loadu_ps(r[2] + x), _mm512_loadu_ps(r[4] + x)), acc);
      acc = _mm512_fmadd_ps(k2, _mm512_add_ps(_mm512_loadu_ps(r[1] + x), _mm512_loadu_ps(r[5] + x)), acc);
      acc = _mm512_fmadd_ps(k3, _mm512_add_ps(_mm512_loadu_ps(r[0] + x), _mm512_loadu_ps(r[6] + x)), acc);
      const __m512i v = _mm512_max_epi32(_mm512_maskz_cvtps_epi32(0xffff, acc), _mm512_setzero_si512());
      const int n = std::min(16, width_ - x);
      _mm_mask_storeu_epi8(out + x, static_cast<__mmask16>((1u << n) - 1u), _mm512_maskz_cvtusepi32_epi8(0xffff, v));
    }
  }
  __attribute__((target("avx2,fma"))) void row_avx2(const std::uint8_t* s, float* out) const {
    __m256 k[7];
    for (int j = 0; j < 7; ++j) k[j] = _mm256_set1_ps(g_.k[static_cast<std::size_t>(j)]);
    int x = 0;
    for (; x + 8 <= width_; x += 8) {  // whole steps read s[x - 3, x + 10], inside the 3 px margin
      const std::uint8_t* p = s + x - 3;
      __m256 acc = _mm256_mul_ps(
          k[0], _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)))));
#pragma GCC unroll 6
      for (int j = 1; j < 7; ++j)
        acc = _mm256_fmadd_ps(
            k[j], _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p + j)))),
            acc);
      _mm256_storeu_ps(out + x, acc);
    }
    row_tail(s, out, x);
  }
  /// The last partial step of the vector rows, in their order of operations (k0 * v0, then one
  /// fused multiply-add per tap), so every path gives the same floats without reading past the
  /// rectangle's 3 px margin.
  __attribute__((always_inline)) void row_tail(const std::uint8_t* s, float* out, int x) const {
    for (; x < width_; ++x) {
      float acc = no_contract(g_.k[0] * static_cast<float>(s[x - 3]));
      for (int j = 1; j < 7; ++j)
        acc = std::fma(g_.k[static_cast<std::size_t>(j)], static_cast<float>(s[x - 3 + j]), acc);
      out[x] = acc;
    }
  }
  __attribute__((target("avx2,fma"))) void column_avx2(const float* const* r, std::uint8_t* out) const {
    const __m256 k0 = _mm256_set1_ps(g_.k[3]), k1 = _mm256_set1_ps(g_.k[4]), k2 = _mm256_set1_ps(g_.k[5]),
                 k3 = _mm256_set1_ps(g_.k[6]);
    int x = 0;
    for (; x + 8 <= width_; x += 8) {
      __m256 acc = _mm256_mul_ps(k0, _mm256_loadu_ps(r[3] + x));
      acc = _mm256_fmadd_ps(k1, _mm256_add_ps(_mm256_loadu_ps(r[2] + x), _mm256_loadu_ps(r[4] + x)), acc);
      acc = _mm256_fmadd_ps(k2, _mm256_add_ps(_mm256_loadu_ps(r[1] + x), _mm256_loadu_ps(r[5] + x)), acc);
      acc = _mm256_fmadd_ps(k3, _mm256_add_ps(_mm256_loadu_ps(r[0] + x), _mm256_loadu_ps(r[6] + x)), acc);
      const __m256i v = _mm256_cvtps_epi32(acc);
      const __m128i p16 = _mm_packus_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + x), _mm_packus_epi16(p16, p16));
    }
    for (; x < width_; ++x) {
      float acc = g_.k[3] * r[3][x];
      acc = std::fma(g_.k[4], r[2][x] + r[4][x], acc);
      acc = std::fma(g_.k[5], r[1][x] + r[5][x], acc);
      acc = std::fma(g_.k[6], r[0][x] + r[6][x], acc);
      out[x] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(std::nearbyint(acc)), 0, 255));
    }
  }
#endif

  GaussianKernel7 g_;
  int width_ = 0;
  std::size_t stride_ = 0;
  std::vector<float> rows_;
};

}  // namespace geotrack::features::detail

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
