// SPDX-License-Identifier: MIT
/// @file Exact brute-force k = 2 L2 matcher for float descriptors (SIFT, RootSIFT, KAZE: any
/// width), with AVX-512 / AVX2 kernels chosen at run time and optional threads over queries; a
/// drop-in for `knnMatch(k = 2)` of OpenCV 4.6's `cv::BFMatcher(NORM_L2)`: the same neighbours and the
/// same float distances (tests/matching/float_knn_test.cpp).
///
/// Exactness: a squared distance is summed in the order OpenCV's vectorised `normL2Sqr_` uses
/// (measured against `cv::batchDistance(NORM_L2SQR)`, it is the order of 4 accumulators of 4 lanes
/// over blocks of 16 elements: element j + 4 k + l goes to accumulator k, lane l; then lane-wise
/// ((a0 + a1) + a2) + a3, lanes reduced as (v0 + v2) + (v1 + v3), then the remaining elements one
/// by one), products and sums rounded separately (no fused multiply-add), then `std::sqrt`. The
/// k = 2 selection keeps the earlier train index on equal distances, as OpenCV does. The AVX2 and
/// AVX-512 kernels hold the same 16 partial sums in one or two registers, so every path gives the
/// same bits.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#include <immintrin.h>
#endif

#include "geotrack/core/error.hpp"
#include "geotrack/core/fp_exact.hpp"
#include "geotrack/features/types.hpp"
#include "geotrack/matching/binary_knn.hpp"  // SimdPath, is_supported, best_path
#include "geotrack/matching/types.hpp"

namespace geotrack::matching {

namespace detail {

using geotrack::detail::no_contract;  // core/fp_exact.hpp: keeps the compiler from fusing into FMAs

/// The final reduction shared by every path: lane-wise ((a0 + a1) + a2) + a3, then
/// (v0 + v2) + (v1 + v3), then the tail [j, n) element by element.
inline float l2_finish(const float acc[16], const float* a, const float* b, int j, int n) noexcept {
  float v[4];
  for (int l = 0; l < 4; ++l) v[l] = ((acc[l] + acc[4 + l]) + acc[8 + l]) + acc[12 + l];
  float d = (v[0] + v[2]) + (v[1] + v[3]);
  for (; j < n; ++j) {
    const float t = a[j] - b[j];
    d = no_contract(t * t) + d;
  }
  return d;
}

/// Squared L2 distance in OpenCV's order (plain C++).
inline float l2sqr_portable(const float* a, const float* b, int n) noexcept {
  float acc[16] = {};
  int j = 0;
  for (; j <= n - 16; j += 16)
    for (int i = 0; i < 16; ++i) {
      const float t = a[j + i] - b[j + i];
      acc[i] = no_contract(t * t) + acc[i];
    }
  return l2_finish(acc, a, b, j, n);
}

#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
using geotrack::detail::no_contract_v;

/// Four train rows against one query (AVX2: accumulators 0-1 and 2-3 in two registers).
__attribute__((target("avx2"))) inline void l2sqr4_avx2(const float* q, const float* const t[4], int n,
                                                        float out[4]) noexcept {
  // Named accumulators (not arrays) so that they stay in registers.
  __m256 lo0 = _mm256_setzero_ps(), lo1 = lo0, lo2 = lo0, lo3 = lo0, hi0 = lo0, hi1 = lo0, hi2 = lo0, hi3 = lo0;
  const float *t0 = t[0], *t1 = t[1], *t2 = t[2], *t3 = t[3];
  int j = 0;
#define GEOTRACK_L2_STEP(k)                                             \
  {                                                                     \
    const __m256 d0 = _mm256_sub_ps(q0, _mm256_loadu_ps(t##k + j));     \
    const __m256 d1 = _mm256_sub_ps(q1, _mm256_loadu_ps(t##k + j + 8)); \
    lo##k = _mm256_add_ps(no_contract_v(_mm256_mul_ps(d0, d0)), lo##k); \
    hi##k = _mm256_add_ps(no_contract_v(_mm256_mul_ps(d1, d1)), hi##k); \
  }
  for (; j <= n - 16; j += 16) {
    const __m256 q0 = _mm256_loadu_ps(q + j), q1 = _mm256_loadu_ps(q + j + 8);
    GEOTRACK_L2_STEP(0)
    GEOTRACK_L2_STEP(1)
    GEOTRACK_L2_STEP(2)
    GEOTRACK_L2_STEP(3)
  }
#undef GEOTRACK_L2_STEP
  const __m256 lo[4] = {lo0, lo1, lo2, lo3}, hi[4] = {hi0, hi1, hi2, hi3};
  if (j == n) {  // no tail: the reduction of the four rows at once, in the same order
    __m128 x[4];
    for (int r = 0; r < 4; ++r) {
      const __m128 a01 = _mm_add_ps(_mm256_castps256_ps128(lo[r]), _mm256_extractf128_ps(lo[r], 1));
      x[r] = _mm_add_ps(_mm_add_ps(a01, _mm256_castps256_ps128(hi[r])), _mm256_extractf128_ps(hi[r], 1));
    }
    _MM_TRANSPOSE4_PS(x[0], x[1], x[2], x[3]);  // x[l] = lane l of the four rows
    _mm_storeu_ps(out, _mm_add_ps(_mm_add_ps(x[0], x[2]), _mm_add_ps(x[1], x[3])));
    return;
  }
  for (int r = 0; r < 4; ++r) {
    alignas(32) float acc[16];
    _mm256_store_ps(acc, lo[r]);
    _mm256_store_ps(acc + 8, hi[r]);
    out[r] = l2_finish(acc, q, t[r], j, n);
  }
}

/// Four train rows against one query (AVX-512: the 16 partial sums in one register).
__attribute__((target("avx512f"))) inline void l2sqr4_avx512(const float* q, const float* const t[4], int n,
                                                             float out[4]) noexcept {
  // Four named accumulators (not an array) so that they stay in registers.
  __m512 acc0 = _mm512_setzero_ps(), acc1 = acc0, acc2 = acc0, acc3 = acc0;
  const float *t0 = t[0], *t1 = t[1], *t2 = t[2], *t3 = t[3];
  int j = 0;
  for (; j <= n - 16; j += 16) {
    const __m512 qv = _mm512_loadu_ps(q + j);
    const __m512 d0 = _mm512_sub_ps(qv, _mm512_loadu_ps(t0 + j));
    const __m512 d1 = _mm512_sub_ps(qv, _mm512_loadu_ps(t1 + j));
    const __m512 d2 = _mm512_sub_ps(qv, _mm512_loadu_ps(t2 + j));
    const __m512 d3 = _mm512_sub_ps(qv, _mm512_loadu_ps(t3 + j));
    acc0 = _mm512_add_ps(no_contract_v(_mm512_mul_ps(d0, d0)), acc0);
    acc1 = _mm512_add_ps(no_contract_v(_mm512_mul_ps(d1, d1)), acc1);
    acc2 = _mm512_add_ps(no_contract_v(_mm512_mul_ps(d2, d2)), acc2);
    acc3 = _mm512_add_ps(no_contract_v(_mm512_mul_ps(d3, d3)), acc3);
  }
  const __m512 acc[4] = {acc0, acc1, acc2, acc3};
  if (j == n) {  // no tail: the reduction of the four rows at once, in the same order
    __m128 x[4];
    for (int r = 0; r < 4; ++r) {
      alignas(64) float a[16];
      _mm512_store_ps(a, acc[r]);
      const __m128 a01 = _mm_add_ps(_mm_load_ps(a), _mm_load_ps(a + 4));
      x[r] = _mm_add_ps(_mm_add_ps(a01, _mm_load_ps(a + 8)), _mm_load_ps(a + 12));
    }
    _MM_TRANSPOSE4_PS(x[0], x[1], x[2], x[3]);  // x[l] = lane l of the four rows
    _mm_storeu_ps(out, _mm_add_ps(_mm_add_ps(x[0], x[2]), _mm_add_ps(x[1], x[3])));
    return;
  }
  for (int r = 0; r < 4; ++r) {
    alignas(64) float a[16];
    _mm512_store_ps(a, acc[r]);
    out[r] = l2_finish(a, q, t[r], j, n);
  }
}
#endif

/// Best two of one query in train order; strict `<` keeps the earlier index on ties (OpenCV).
struct L2Top2 {
  float d0 = std::numeric_limits<float>::max(), d1 = std::numeric_limits<float>::max();
  int i0 = -1, i1 = -1;
  void push(float d, int i) noexcept {
    if (d < d1) {
      if (d < d0) {
        d1 = d0, i1 = i0;
        d0 = d, i0 = i;
      } else {
        d1 = d, i1 = i;
      }
    }
  }
};

}  // namespace detail

/// Exact k = 2 L2 neighbours of float descriptors (`cv::BFMatcher(NORM_L2).knnMatch(q, t, 2)`).
/// Complexity O(|query| |train| width). With `threads > 1` the queries are split into contiguous
/// ranges, so the result does not depend on the thread count. Thread safety: no shared state
/// besides the options; one object may serve one call at a time.
class FloatKnnMatcher {
 public:
  struct Options {
    SimdPath path = SimdPath::automatic;  ///< kernel path; a forced path must be supported; default automatic
    int threads = 1;                      ///< threads over queries, >= 1 (1 = the calling thread); default 1
  };

  /// @throws geotrack::Error naming the option and value.
  static void validate(const Options& o) {
    if (o.threads < 1) throw make_error({"", 0, "threads"}, "must be >= 1", value_text(o.threads));
    if (!is_supported(o.path))
      throw make_error({"", 0, "path"}, "SIMD path not supported by this CPU", std::string(to_string(o.path)));
  }

  FloatKnnMatcher() : FloatKnnMatcher(Options{}) {}
  explicit FloatKnnMatcher(const Options& o) : options_(o) {
    validate(o);
    path_ = o.path == SimdPath::automatic ? best_path() : o.path;
  }

  /// The kernel path actually used (never `automatic`).
  [[nodiscard]] SimdPath path() const noexcept { return path_; }

  /// DescriptorMatcher: one Knn2 per query descriptor, in query order.
  /// @pre float descriptors of the same width.
  [[nodiscard]] KnnMatches knn2(const features::Features& query, const features::Features& train) const {
    return knn2(query.descriptors, train.descriptors);
  }

  /// k = 2 neighbours of each row of `query` among the rows of `train` (CV_32F, same width).
  [[nodiscard]] KnnMatches knn2(const cv::Mat& query, const cv::Mat& train) const {
    const int nq = query.rows;
    KnnMatches out(static_cast<std::size_t>(std::max(nq, 0)));
    for (int i = 0; i < nq; ++i) out[static_cast<std::size_t>(i)].query = i;
    if (nq == 0 || train.rows == 0) return out;
    GEOTRACK_ASSERT(query.type() == CV_32F && train.type() == CV_32F, "the L2 matcher needs CV_32F descriptors");
    GEOTRACK_ASSERT(query.cols == train.cols, "query and train descriptors must have the same width");
    const int threads = std::min(options_.threads, nq);
    if (threads <= 1) {
      run(query, train, 0, nq, out);
      return out;
    }
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));
    const int per = (nq + threads - 1) / threads;
    for (int k = 1; k < threads; ++k) {
      const int q0 = k * per, q1 = std::min(nq, q0 + per);
      if (q0 < q1) pool.emplace_back([&, q0, q1] { run(query, train, q0, q1, out); });
    }
    run(query, train, 0, std::min(nq, per), out);
    for (auto& t : pool) t.join();
    return out;
  }

 private:
  void run(const cv::Mat& query, const cv::Mat& train, int q0, int q1, KnnMatches& out) const {
    const int n = query.cols, nt = train.rows;
    for (int i = q0; i < q1; ++i) {
      const float* q = query.ptr<float>(i);
      detail::L2Top2 top;
      int j = 0;
#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
      if (path_ != SimdPath::portable) {
        for (; j + 4 <= nt; j += 4) {
          const float* t[4] = {train.ptr<float>(j), train.ptr<float>(j + 1), train.ptr<float>(j + 2),
                               train.ptr<float>(j + 3)};
          float d[4];
          if (path_ == SimdPath::avx512)
            detail::l2sqr4_avx512(q, t, n, d);
          else
            detail::l2sqr4_avx2(q, t, n, d);
          for (int r = 0; r < 4; ++r) top.push(std::sqrt(d[r]), j + r);
        }
      }
#endif
      for (; j < nt; ++j) top.push(std::sqrt(detail::l2sqr_portable(q, train.ptr<float>(j), n)), j);
      Knn2& k = out[static_cast<std::size_t>(i)];
      k.best = top.i0;
      k.second = top.i1;
      if (top.i0 >= 0) k.best_distance = top.d0;
      if (top.i1 >= 0) k.second_distance = top.d1;
    }
  }

  Options options_;
  SimdPath path_ = SimdPath::portable;
};

}  // namespace geotrack::matching
