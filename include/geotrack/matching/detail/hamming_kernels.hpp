// SPDX-License-Identifier: MIT
/// @file Exact k = 2 Hamming search kernels (portable, AVX2, AVX-512 VPOPCNTDQ) over a train set
/// packed in blocks of 8 descriptors, word-interleaved; used by matching::BinaryKnnMatcher.
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>

#include "geotrack/core/platform.hpp"

namespace geotrack::matching::detail {

/// Descriptors per packed train block (the SIMD lane count for 64-bit words in 512 bits).
inline constexpr std::size_t kLanes = 8;
/// Key of "no neighbour": larger than every real key.
inline constexpr std::uint64_t kNoKey = ~std::uint64_t{0};

/// A candidate neighbour is the 64-bit key (distance << 32) | train index, so that the
/// lexicographic order (distance, index) - OpenCV's tie rule - is the plain integer order and the
/// two smallest keys are the best and second-best neighbours.
[[nodiscard]] constexpr std::uint64_t make_key(std::uint64_t distance, std::uint64_t index) noexcept {
  return (distance << 32) | index;
}

/// Running best two keys of one query.
struct Top2 {
  std::uint64_t first = kNoKey, second = kNoKey;
  constexpr void push(std::uint64_t k) noexcept {
    second = std::min(second, std::max(first, k));
    first = std::min(first, k);
  }
};

/// The train set, packed: block b holds train descriptors 8b..8b+7; word w of lane l is at
/// `data[(b * words + w) * 8 + l]`. Descriptors are zero-padded to whole 64-bit words; the lanes
/// past the last descriptor are zero and excluded by the kernels.
struct PackedTrain {
  const std::uint64_t* data = nullptr;
  std::size_t count = 0;  ///< number of train descriptors
  std::size_t words = 0;  ///< 64-bit words per descriptor
  [[nodiscard]] std::size_t blocks() const noexcept { return (count + kLanes - 1) / kLanes; }
};

/// One kernel call: queries [q_begin, q_end) (row-major, `words` 64-bit words each) against
/// train blocks [b_begin, b_end); results are merged into `top[q - q_begin]`.
struct KernelArgs {
  const std::uint64_t* queries = nullptr;
  std::size_t q_begin = 0, q_end = 0;
  PackedTrain train;
  std::size_t b_begin = 0, b_end = 0;
  Top2* top = nullptr;
};

// ------------------------------------------------------------------------------------------------
// Portable kernel (std::popcount).
inline void knn2_portable(const KernelArgs& a) {
  const std::size_t W = a.train.words;
  for (std::size_t q = a.q_begin; q < a.q_end; ++q) {
    const std::uint64_t* qd = a.queries + q * W;
    Top2 t = a.top[q - a.q_begin];
    for (std::size_t b = a.b_begin; b < a.b_end; ++b) {
      const std::uint64_t* blk = a.train.data + b * W * kLanes;
      std::uint64_t d[kLanes] = {};
      for (std::size_t w = 0; w < W; ++w)
        for (std::size_t l = 0; l < kLanes; ++l)
          d[l] += static_cast<std::uint64_t>(std::popcount(qd[w] ^ blk[w * kLanes + l]));
      const std::size_t base = b * kLanes;
      const std::size_t n = std::min(kLanes, a.train.count - base);
      for (std::size_t l = 0; l < n; ++l) t.push(make_key(d[l], base + l));
    }
    a.top[q - a.q_begin] = t;
  }
}

#if GEOTRACK_X86
// ------------------------------------------------------------------------------------------------
// (maskz_ forms with a full mask avoid GCC 12's false -Wmaybe-uninitialized on the plain ones.)
// AVX-512 VPOPCNTDQ kernel: each zmm holds one 64-bit word of 8 train descriptors; a block of
// kQ queries is register-blocked against each train block; per lane the best two keys are kept
// with unsigned 64-bit min/max and reduced across lanes at the end of the tile.

template <std::size_t kW>
__attribute__((target("avx512f,avx512vpopcntdq"))) inline __m512i avx512_dist(const std::uint64_t* q,
                                                                              const std::uint64_t* blk, std::size_t W) {
  const std::size_t n = kW ? kW : W;
  __m512i acc =
      _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_set1_epi64(static_cast<long long>(q[0])), _mm512_loadu_si512(blk)));
  for (std::size_t w = 1; w < n; ++w)
    acc = _mm512_add_epi64(acc, _mm512_popcnt_epi64(_mm512_xor_si512(_mm512_set1_epi64(static_cast<long long>(q[w])),
                                                                     _mm512_loadu_si512(blk + w * kLanes))));
  return acc;
}

__attribute__((target("avx512f"))) inline void avx512_reduce(__m512i f, __m512i s, Top2& t) {
  alignas(64) std::uint64_t a[kLanes], b[kLanes];
  _mm512_store_si512(a, f);
  _mm512_store_si512(b, s);
  for (std::size_t l = 0; l < kLanes; ++l) {
    t.push(a[l]);
    t.push(b[l]);
  }
}

template <std::size_t kW, std::size_t kQ>
__attribute__((target("avx512f,avx512vpopcntdq"))) inline void avx512_block(const KernelArgs& a, std::size_t q0) {
  const std::size_t W = kW ? kW : a.train.words;
  const __m512i ones = _mm512_set1_epi64(-1);
  __m512i f[kQ], s[kQ];
  for (std::size_t i = 0; i < kQ; ++i) f[i] = s[i] = ones;
  const __m512i step = _mm512_set1_epi64(static_cast<long long>(kLanes));
  __m512i idx = _mm512_add_epi64(_mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0),
                                 _mm512_set1_epi64(static_cast<long long>(a.b_begin * kLanes)));
  const std::size_t full_end = std::min(a.b_end, a.train.count / kLanes);
  std::size_t b = a.b_begin;
  for (; b < full_end; ++b) {
    const std::uint64_t* blk = a.train.data + b * W * kLanes;
    for (std::size_t i = 0; i < kQ; ++i) {
      const __m512i d = avx512_dist<kW>(a.queries + (q0 + i) * W, blk, W);
      const __m512i key = _mm512_or_si512(_mm512_maskz_slli_epi64(0xff, d, 32), idx);
      s[i] = _mm512_maskz_min_epu64(0xff, s[i], _mm512_maskz_max_epu64(0xff, f[i], key));
      f[i] = _mm512_maskz_min_epu64(0xff, f[i], key);
    }
    idx = _mm512_add_epi64(idx, step);
  }
  if (b < a.b_end) {  // the partial last block: invalid lanes get the "no neighbour" key
    const std::uint64_t* blk = a.train.data + b * W * kLanes;
    const auto valid = static_cast<__mmask8>((1u << (a.train.count - b * kLanes)) - 1u);
    for (std::size_t i = 0; i < kQ; ++i) {
      const __m512i d = avx512_dist<kW>(a.queries + (q0 + i) * W, blk, W);
      const __m512i key = _mm512_mask_or_epi64(ones, valid, _mm512_maskz_slli_epi64(0xff, d, 32), idx);
      s[i] = _mm512_maskz_min_epu64(0xff, s[i], _mm512_maskz_max_epu64(0xff, f[i], key));
      f[i] = _mm512_maskz_min_epu64(0xff, f[i], key);
    }
  }
  for (std::size_t i = 0; i < kQ; ++i) avx512_reduce(f[i], s[i], a.top[q0 + i - a.q_begin]);
}

template <std::size_t kW, std::size_t kQ>
__attribute__((target("avx512f,avx512vpopcntdq"))) inline void knn2_avx512_impl(const KernelArgs& a) {
  std::size_t q = a.q_begin;
  for (; q + kQ <= a.q_end; q += kQ) avx512_block<kW, kQ>(a, q);
  for (; q < a.q_end; ++q) avx512_block<kW, 1>(a, q);
}

inline void knn2_avx512(const KernelArgs& a) {
  switch (a.train.words) {
    case 4:
      knn2_avx512_impl<4, 4>(a);
      break;  // ORB, BRIEF-256
    case 8:
      knn2_avx512_impl<8, 2>(a);
      break;  // BRISK 512, AKAZE 486 padded
    default:
      knn2_avx512_impl<0, 2>(a);
      break;
  }
}

// ------------------------------------------------------------------------------------------------
// AVX2 kernel: each ymm holds one word of 4 train descriptors (half a block); popcount by the
// nibble lookup table (vpshufb) and vpsadbw; signed 64-bit compares for min/max (keys < 2^63).

__attribute__((target("avx2"))) inline __m256i avx2_min64(__m256i a, __m256i b) {
  return _mm256_blendv_epi8(a, b, _mm256_cmpgt_epi64(a, b));
}
__attribute__((target("avx2"))) inline __m256i avx2_max64(__m256i a, __m256i b) {
  return _mm256_blendv_epi8(b, a, _mm256_cmpgt_epi64(a, b));
}

template <std::size_t kW>
__attribute__((target("avx2"))) inline __m256i avx2_dist(const std::uint64_t* q, const std::uint64_t* half,
                                                         std::size_t W) {
  const std::size_t n = kW ? kW : W;
  const __m256i lut =
      _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m256i low = _mm256_set1_epi8(0x0f);
  __m256i total = _mm256_setzero_si256();
  for (std::size_t w0 = 0; w0 < n; w0 += 16) {  // byte counts stay <= 8 * 16 = 128 < 256
    __m256i bytes = _mm256_setzero_si256();
    const std::size_t w1 = std::min(n, w0 + 16);
    for (std::size_t w = w0; w < w1; ++w) {
      const __m256i x = _mm256_xor_si256(_mm256_set1_epi64x(static_cast<long long>(q[w])),
                                         _mm256_loadu_si256(reinterpret_cast<const __m256i*>(half + w * kLanes)));
      const __m256i lo = _mm256_shuffle_epi8(lut, _mm256_and_si256(x, low));
      const __m256i hi = _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(x, 4), low));
      bytes = _mm256_add_epi8(bytes, _mm256_add_epi8(lo, hi));
    }
    total = _mm256_add_epi64(total, _mm256_sad_epu8(bytes, _mm256_setzero_si256()));
  }
  return total;
}

template <std::size_t kW, std::size_t kQ>
__attribute__((target("avx2"))) inline void avx2_block(const KernelArgs& a, std::size_t q0) {
  const std::size_t W = kW ? kW : a.train.words;
  const __m256i none = _mm256_set1_epi64x(static_cast<long long>(kNoKey >> 1));  // max signed key
  __m256i f[kQ][2], s[kQ][2];
  for (std::size_t i = 0; i < kQ; ++i) f[i][0] = f[i][1] = s[i][0] = s[i][1] = none;
  const __m256i step = _mm256_set1_epi64x(static_cast<long long>(kLanes));
  const auto base0 = static_cast<long long>(a.b_begin * kLanes);
  __m256i idx[2] = {_mm256_setr_epi64x(base0, base0 + 1, base0 + 2, base0 + 3),
                    _mm256_setr_epi64x(base0 + 4, base0 + 5, base0 + 6, base0 + 7)};
  const __m256i count = _mm256_set1_epi64x(static_cast<long long>(a.train.count));
  for (std::size_t b = a.b_begin; b < a.b_end; ++b) {
    const std::uint64_t* blk = a.train.data + b * W * kLanes;
    const bool partial = (b + 1) * kLanes > a.train.count;
    for (std::size_t i = 0; i < kQ; ++i) {
      for (std::size_t h = 0; h < 2; ++h) {
        const __m256i d = avx2_dist<kW>(a.queries + (q0 + i) * W, blk + 4 * h, W);
        __m256i key = _mm256_or_si256(_mm256_slli_epi64(d, 32), idx[h]);
        if (partial) key = _mm256_blendv_epi8(none, key, _mm256_cmpgt_epi64(count, idx[h]));
        s[i][h] = avx2_min64(s[i][h], avx2_max64(f[i][h], key));
        f[i][h] = avx2_min64(f[i][h], key);
      }
    }
    idx[0] = _mm256_add_epi64(idx[0], step);
    idx[1] = _mm256_add_epi64(idx[1], step);
  }
  for (std::size_t i = 0; i < kQ; ++i) {
    alignas(32) std::uint64_t v[4];
    Top2& t = a.top[q0 + i - a.q_begin];
    for (std::size_t h = 0; h < 2; ++h) {
      for (int r = 0; r < 2; ++r) {
        _mm256_store_si256(reinterpret_cast<__m256i*>(v), r == 0 ? f[i][h] : s[i][h]);
        for (const std::uint64_t k : v)
          if (k != (kNoKey >> 1)) t.push(k);
      }
    }
  }
}

template <std::size_t kW, std::size_t kQ>
__attribute__((target("avx2"))) inline void knn2_avx2_impl(const KernelArgs& a) {
  std::size_t q = a.q_begin;
  for (; q + kQ <= a.q_end; q += kQ) avx2_block<kW, kQ>(a, q);
  for (; q < a.q_end; ++q) avx2_block<kW, 1>(a, q);
}

inline void knn2_avx2(const KernelArgs& a) {
  switch (a.train.words) {
    case 4:
      knn2_avx2_impl<4, 2>(a);
      break;
    case 8:
      knn2_avx2_impl<8, 1>(a);
      break;
    default:
      knn2_avx2_impl<0, 1>(a);
      break;
  }
}
#endif  // GEOTRACK_X86

}  // namespace geotrack::matching::detail
