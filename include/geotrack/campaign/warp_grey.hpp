// SPDX-License-Identifier: MIT
/// @file The campaign trial's warp and grey conversion in one pass:
/// `cvtColor(warpPerspective(src, H, src.size()), COLOR_BGR2GRAY)` of OpenCV 4.6, byte for byte,
/// without the warped colour image (a 4K trial: 25 MB written and read back), vectorised with
/// AVX-512. A registration converts every frame to grey first, so the campaign's registrars get
/// this grey image instead of the warped colour one and estimate exactly the same homographies
/// (tests/campaign/warp_grey_test.cpp, tests/campaign/runner_test.cpp).
///
/// What is reproduced (OpenCV's documented defaults: bilinear, BORDER_CONSTANT 0): the inverse
/// map M = H^-1 (cv::invert); per destination row, blocks of 64 columns whose origin terms
/// X0 = M0 x + M1 y + M2 (and Y0, W0) are computed once per block and advanced by M0 x1 inside it;
/// W = 32 / (W0 + M6 x1); the source position in 1/32 pixel, rounded to nearest even and split
/// into the integer pixel (saturated to 16 bits) and a 5 + 5-bit fraction; bilinear weights
/// (32 - fx)(32 - fy), fx (32 - fy), (32 - fx) fy, fx fy (in 1/1024) with rounding, neighbours
/// outside the image read as 0, a pixel whose 2 x 2 neighbourhood lies wholly outside is 0; then
/// grey = (3735 B + 19235 G + 9798 R + 2^14) >> 15 (OpenCV 4.6's 8-bit
/// BGR2GRAY, checked on all 2^24 colours by the test). Each multiply and add of the map rounds on its
/// own (no FMA), as in OpenCV's build.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/fp_exact.hpp"
#include "geotrack/core/platform.hpp"
#include "geotrack/core/homography.hpp"

namespace geotrack::campaign {

/// Instruction-set path of `warp_perspective_grey` (same bytes on every path).
enum class WarpGreyPath : std::uint8_t {
  automatic,  ///< AVX-512 where the CPU has it, else opencv
  avx512,     ///< AVX-512 F + BW + VL (4K: 2.5x cheaper than opencv)
  portable,   ///< plain C++ (4K: 2.2x dearer than opencv; the reference of the tests)
  opencv,     ///< cv::warpPerspective, then cv::cvtColor (two passes)
};

[[nodiscard]] constexpr std::string_view to_string(WarpGreyPath p) noexcept {
  switch (p) {
    case WarpGreyPath::automatic:
      return "automatic";
    case WarpGreyPath::avx512:
      return "avx512";
    case WarpGreyPath::portable:
      return "portable";
    case WarpGreyPath::opencv:
      return "opencv";
  }
  return "unknown";
}

/// Whether this CPU (and build) can run `p`.
[[nodiscard]] inline bool is_supported(WarpGreyPath p) noexcept {
  return p != WarpGreyPath::avx512 || geotrack::detail::cpu_has_avx512_bw_vl();
}

/// Scratch of `warp_perspective_grey` (one per thread, reused across calls): the map of one
/// destination block of 64 columns, integer source pixel and 10-bit fraction (fy * 32 + fx).
struct WarpGreyScratch {
  std::vector<int> sx, sy, frac;
};

namespace detail {

inline constexpr int kWarpBlock = 64;  ///< OpenCV's block width for warpPerspective (32 * 32 / 16)

inline int saturate_short(int v) noexcept { return std::clamp(v, -32768, 32767); }

/// The map of the block of row `y` that starts at column `xb` (bw <= kWarpBlock columns, into
/// map[0, bw)): portable arithmetic, OpenCV's order of operations.
inline void warp_block_map_portable(const double m[9], int y, int xb, int bw, WarpGreyScratch& map) {
  using geotrack::detail::no_contract;
  const double X0 = no_contract(no_contract(m[0] * xb) + no_contract(m[1] * y)) + m[2];
  const double Y0 = no_contract(no_contract(m[3] * xb) + no_contract(m[4] * y)) + m[5];
  const double W0 = no_contract(no_contract(m[6] * xb) + no_contract(m[7] * y)) + m[8];
  for (int x1 = 0; x1 < bw; ++x1) {
    double W = W0 + no_contract(m[6] * x1);
    W = W != 0.0 ? 32.0 / W : 0.0;
    const double fX = std::max(static_cast<double>(INT_MIN),
                               std::min(static_cast<double>(INT_MAX), no_contract(X0 + no_contract(m[0] * x1)) * W));
    const double fY = std::max(static_cast<double>(INT_MIN),
                               std::min(static_cast<double>(INT_MAX), no_contract(Y0 + no_contract(m[3] * x1)) * W));
    const int X = cvRound(fX), Y = cvRound(fY);
    const auto i = static_cast<std::size_t>(x1);
    map.sx[i] = saturate_short(X >> 5);
    map.sy[i] = saturate_short(Y >> 5);
    map.frac[i] = ((Y & 31) << 5) | (X & 31);
  }
}

/// Reads one byte of every source line that the destination tile rows [y0, y1) x columns
/// [xb, xb + bw) can use (their bounding box in the source, through the map in double), so that
/// the tile's own loads hit the L1 cache: a rotated warp walks the source diagonally, which the
/// hardware prefetchers do not follow, and on the machines measured software prefetches did not
/// help while these independent loads did (the 4K warp at 15 degrees: 48 -> 27 ms). Changes no
/// result.
inline void touch_source_tile(const double m[9], int y0, int y1, int xb, int bw, const cv::Mat& src) noexcept {
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  for (const int y : {y0, y1 - 1})
    for (const int x : {xb, xb + bw - 1}) {
      const double w = m[6] * x + m[7] * y + m[8];
      if (!(std::abs(w) > 1e-12)) return;
      const double u = (m[0] * x + m[1] * y + m[2]) / w, v = (m[3] * x + m[4] * y + m[5]) / w;
      x_lo = std::min(x_lo, u), x_hi = std::max(x_hi, u), y_lo = std::min(y_lo, v), y_hi = std::max(y_hi, v);
    }
  if (!(x_hi >= 0 && y_hi >= 0 && x_lo < src.cols && y_lo < src.rows)) return;  // off the image (or NaN)
  const int c0 = std::max(0, static_cast<int>(x_lo)), c1 = std::min(src.cols - 1, static_cast<int>(x_hi) + 2);
  const int r0 = std::max(0, static_cast<int>(y_lo)), r1 = std::min(src.rows - 1, static_cast<int>(y_hi) + 2);
  if (static_cast<double>(r1 - r0 + 1) * (c1 - c0 + 1) > 16.0 * bw * (y1 - y0)) return;  // a strongly projective map
  unsigned acc = 0;
  for (int r = r0; r <= r1; ++r) {
    const auto* row = src.ptr<std::uint8_t>(r);
    for (int b = 3 * c0; b < 3 * c1 + 3; b += 64) acc += row[b];
    acc += row[3 * c1 + 2];
  }
#if defined(__GNUC__)
  __asm__ volatile("" : : "r"(acc));  // the loads are the point: keep them
#else
  static thread_local volatile unsigned sink;
  sink = acc;
#endif
}

/// One destination pixel from the map (any position, the border rules included).
inline std::uint8_t warp_grey_pixel(const cv::Mat& src, int sx, int sy, int frac) noexcept {
  const int W = src.cols, H = src.rows;
  if (sx >= W || sx + 1 < 0 || sy >= H || sy + 1 < 0) return 0;
  const int fx = frac & 31, fy = frac >> 5;
  const int w[4] = {(32 - fx) * (32 - fy), fx * (32 - fy), (32 - fx) * fy, fx * fy};
  const int px[4] = {sx, sx + 1, sx, sx + 1}, py[4] = {sy, sy, sy + 1, sy + 1};
  int acc[3] = {0, 0, 0};
  for (int k = 0; k < 4; ++k) {
    if (px[k] < 0 || px[k] >= W || py[k] < 0 || py[k] >= H) continue;
    const std::uint8_t* p = src.ptr<std::uint8_t>(py[k]) + 3 * px[k];
    for (int c = 0; c < 3; ++c) acc[c] += p[c] * w[k];
  }
  const int b = (acc[0] + 512) >> 10, g = (acc[1] + 512) >> 10, r = (acc[2] + 512) >> 10;
  return static_cast<std::uint8_t>((3735 * b + 19235 * g + 9798 * r + 16384) >> 15);
}

inline void warp_grey_row_portable(const cv::Mat& src, const WarpGreyScratch& map, std::uint8_t* out, int width) {
  for (int x = 0; x < width; ++x) {
    const auto i = static_cast<std::size_t>(x);
    out[x] = warp_grey_pixel(src, map.sx[i], map.sy[i], map.frac[i]);
  }
}

#if GEOTRACK_X86 && defined(__GNUC__)
// GCC 12 reports the AVX-512 intrinsics' own placeholder (_mm512_undefined) operands as
// uninitialised once they are inlined (false positives).
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
/// One block (row `y`, columns [xb, xb + bw)): the map 8 columns at a time (the portable map's
/// operations in the same order) and, where all 8 pixels have their 2 x 2 neighbourhood inside
/// the image, the bilinear sums and grey in vectors. The two 8-byte source runs of a pixel (B G R
/// of the pixel and of its right neighbour) are loaded into their lane by masked broadcasts
/// (gathers are slow on CPUs with the gather-data-sampling mitigation, and lane inserts all queue
/// on one execution port); the bottom run is read 2 bytes early and shifted, so nothing past the
/// image is read. Groups wholly outside the image are 0; other pixels go through warp_grey_pixel.
__attribute__((target("avx512f,avx512bw,avx512vl"))) inline void warp_grey_block_avx512(
    const double m[9], int y, int xb, int bw, const cv::Mat& src, std::uint8_t* out, WarpGreyScratch& map) {
  using geotrack::detail::no_contract;
  using geotrack::detail::no_contract_v;
  const __m512d lane = _mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7);
  const __m512d m0 = _mm512_set1_pd(m[0]), m3 = _mm512_set1_pd(m[3]), m6 = _mm512_set1_pd(m[6]);
  const __m512d tab = _mm512_set1_pd(32.0), zero = _mm512_setzero_pd();
  const __m512d lo = _mm512_set1_pd(static_cast<double>(INT_MIN)), hi = _mm512_set1_pd(static_cast<double>(INT_MAX));
  const __m256i i31 = _mm256_set1_epi32(31), smin = _mm256_set1_epi32(-32768), smax = _mm256_set1_epi32(32767);
  const auto* base = src.ptr<std::uint8_t>(0);
  const auto step = static_cast<std::ptrdiff_t>(src.step[0]);
  const __m256i w1 = _mm256_set1_epi32(src.cols - 1), h1 = _mm256_set1_epi32(src.rows - 1);
  const __m256i vstep = _mm256_set1_epi32(static_cast<int>(step));
  const __m256i one = _mm256_set1_epi32(1), wlim = _mm256_set1_epi32(src.cols), hlim = _mm256_set1_epi32(src.rows);
  const __m512i c31 = _mm512_set1_epi64(31), c32 = _mm512_set1_epi64(32), lo32 = _mm512_set1_epi64(0xffffffff);
  // Words of a run: [B0 B1 G0 G1] and [R0 R1 0 0] (byte 0x80: zero), for both qwords of a lane.
  const __m512i bg = _mm512_set4_epi32(static_cast<int>(0x800C8009u), static_cast<int>(0x800B8008u),
                                       static_cast<int>(0x80048001u), static_cast<int>(0x80038000u));
  const __m512i rr = _mm512_set4_epi32(static_cast<int>(0x80808080u), static_cast<int>(0x800D800Au),
                                       static_cast<int>(0x80808080u), static_cast<int>(0x80058002u));
  const __m512i r512 = _mm512_set1_epi32(512), r16384 = _mm512_set1_epi64(16384);
  const __m512i kbg = _mm512_set1_epi64(static_cast<long long>((19235ull << 32) | 3735ull));
  const __m512i kr = _mm512_set1_epi64(9798);

  const double X0 = no_contract(no_contract(m[0] * xb) + no_contract(m[1] * y)) + m[2];
  const double Y0 = no_contract(no_contract(m[3] * xb) + no_contract(m[4] * y)) + m[5];
  const double W0 = no_contract(no_contract(m[6] * xb) + no_contract(m[7] * y)) + m[8];
  const __m512d vx0 = _mm512_set1_pd(X0), vy0 = _mm512_set1_pd(Y0), vw0 = _mm512_set1_pd(W0);
  int x1 = 0;
  for (; x1 + 8 <= bw; x1 += 8) {
    const __m512d vx1 = _mm512_add_pd(_mm512_set1_pd(x1), lane);
    __m512d W = _mm512_add_pd(vw0, no_contract_v(_mm512_mul_pd(m6, vx1)));
    W = _mm512_maskz_div_pd(_mm512_cmp_pd_mask(W, zero, _CMP_NEQ_UQ), tab, W);
    __m512d fX = _mm512_mul_pd(no_contract_v(_mm512_add_pd(vx0, no_contract_v(_mm512_mul_pd(m0, vx1)))), W);
    __m512d fY = _mm512_mul_pd(no_contract_v(_mm512_add_pd(vy0, no_contract_v(_mm512_mul_pd(m3, vx1)))), W);
    // std::max(INT_MIN, std::min(INT_MAX, v)); min/max return the second operand on NaN.
    fX = _mm512_max_pd(lo, _mm512_min_pd(hi, fX));
    fY = _mm512_max_pd(lo, _mm512_min_pd(hi, fY));
    const __m256i X = _mm512_cvtpd_epi32(fX), Y = _mm512_cvtpd_epi32(fY);
    const __m256i sx = _mm256_min_epi32(smax, _mm256_max_epi32(smin, _mm256_srai_epi32(X, 5)));
    const __m256i sy = _mm256_min_epi32(smax, _mm256_max_epi32(smin, _mm256_srai_epi32(Y, 5)));
    const __m256i frac = _mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(Y, i31), 5), _mm256_and_si256(X, i31));
    const __mmask8 inside = _mm256_cmplt_epu32_mask(sx, w1) & _mm256_cmplt_epu32_mask(sy, h1);
    if (inside != 0xFF) {
      // sx >= W || sx + 1 < 0 || sy >= H || sy + 1 < 0 (unsigned: sx + 1 > W, likewise y): 0
      const __mmask8 outside = _mm256_cmpgt_epu32_mask(_mm256_add_epi32(sx, one), wlim) |
                               _mm256_cmpgt_epu32_mask(_mm256_add_epi32(sy, one), hlim);
      if (outside == 0xFF) {
        std::memset(out + x1, 0, 8);
        continue;
      }
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(map.sx.data()), sx);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(map.sy.data()), sy);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(map.frac.data()), frac);
      for (int k = 0; k < 8; ++k) out[x1 + k] = warp_grey_pixel(src, map.sx[k], map.sy[k], map.frac[k]);
      continue;
    }
    alignas(32) int off[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(off),
                       _mm256_add_epi32(_mm256_mullo_epi32(sy, vstep), _mm256_add_epi32(sx, _mm256_add_epi32(sx, sx))));
    __m512i T = _mm512_setzero_si512(), B = _mm512_setzero_si512();
    for (int k = 0; k < 8; ++k) {
      std::uint64_t t, b;
      std::memcpy(&t, base + off[k], 8);
      std::memcpy(&b, base + off[k] + step - 2, 8);
      T = _mm512_mask_set1_epi64(T, static_cast<__mmask8>(1u << k), static_cast<long long>(t));
      B = _mm512_mask_set1_epi64(B, static_cast<__mmask8>(1u << k), static_cast<long long>(b));
    }
    B = _mm512_srli_epi64(B, 16);
    const __m512i f64 = _mm512_cvtepu32_epi64(frac);
    const __m512i fx = _mm512_and_si512(f64, c31), fy = _mm512_srli_epi64(f64, 5);
    const __m512i gx = _mm512_sub_epi64(c32, fx), gy = _mm512_sub_epi64(c32, fy);
    // (gx + fx 2^16) * gy = the words [w00 w01] (each <= 1024, no carry), likewise [w10 w11].
    const __m512i pair = _mm512_or_si512(gx, _mm512_slli_epi64(fx, 16));
    const __m512i wt = _mm512_mul_epu32(pair, gy), wb = _mm512_mul_epu32(pair, fy);
    const __m512i wt2 = _mm512_or_si512(wt, _mm512_slli_epi64(wt, 32)),
                  wb2 = _mm512_or_si512(wb, _mm512_slli_epi64(wb, 32));
    // [B G] and [R 0] sums in 1/1024, rounded: the warped channels as dwords.
    const __m512i sbg = _mm512_add_epi32(_mm512_madd_epi16(_mm512_shuffle_epi8(T, bg), wt2),
                                         _mm512_madd_epi16(_mm512_shuffle_epi8(B, bg), wb2));
    const __m512i sr = _mm512_add_epi32(_mm512_madd_epi16(_mm512_shuffle_epi8(T, rr), wt),
                                        _mm512_madd_epi16(_mm512_shuffle_epi8(B, rr), wb));
    const __m512i vbg = _mm512_srli_epi32(_mm512_add_epi32(sbg, r512), 10);
    const __m512i vr = _mm512_and_si512(_mm512_srli_epi32(_mm512_add_epi32(sr, r512), 10), lo32);
    // 3735 B + 19235 G + 9798 R + 2^14 >> 15 (dword products in the qword's halves, then summed).
    const __m512i pbg = _mm512_madd_epi16(vbg, kbg);
    const __m512i sum = _mm512_add_epi64(_mm512_add_epi64(_mm512_and_si512(pbg, lo32), _mm512_srli_epi64(pbg, 32)),
                                         _mm512_add_epi64(_mm512_madd_epi16(vr, kr), r16384));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + x1), _mm512_cvtepi64_epi8(_mm512_srli_epi64(sum, 15)));
  }
  if (x1 < bw) {  // the last columns of a frame whose width is not a multiple of 8
    warp_block_map_portable(m, y, xb, bw, map);
    for (; x1 < bw; ++x1) {
      const auto i = static_cast<std::size_t>(x1);
      out[x1] = warp_grey_pixel(src, map.sx[i], map.sy[i], map.frac[i]);
    }
  }
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

}  // namespace detail

/// `cvtColor(warpPerspective(src, distorted_from_original, src.size()), COLOR_BGR2GRAY)` of
/// OpenCV 4.6, byte for byte (see the file comment), into `grey` (reallocated only when its size
/// changes). Single-threaded; re-entrant (the scratch is the caller's `map`).
/// @throws Error when `src` is not a non-empty 8-bit 3-channel image, or `path` is not supported
/// by this CPU.
inline void warp_perspective_grey(const cv::Mat& src, const Homography& distorted_from_original, cv::Mat& grey,
                                  WarpGreyScratch& map, WarpGreyPath path = WarpGreyPath::automatic) {
  if (src.empty() || src.type() != CV_8UC3)
    throw make_error({"", 0, "image"}, "the trial warp needs a non-empty 8-bit BGR image");
  if (!is_supported(path))
    throw make_error({"", 0, "path"}, "this CPU does not support the warp path", std::string(to_string(path)));
  if (path == WarpGreyPath::automatic)
    path = is_supported(WarpGreyPath::avx512) ? WarpGreyPath::avx512 : WarpGreyPath::opencv;
  // warpPerspective maps destination pixels through the inverse (cv::invert, DECOMP_LU).
  cv::Matx33d h;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h(i, j) = distorted_from_original(i, j);
  if (path == WarpGreyPath::opencv) {
    cv::Mat warped;
    cv::warpPerspective(src, warped, cv::Mat(h), src.size());
    cv::cvtColor(warped, grey, cv::COLOR_BGR2GRAY);
    return;
  }
  cv::Matx33d inv;
  cv::invert(h, inv);
  double m[9];
  for (int k = 0; k < 9; ++k) m[k] = inv.val[k];
  grey.create(src.rows, src.cols, CV_8UC1);
  for (auto* v : {&map.sx, &map.sy, &map.frac}) v->resize(detail::kWarpBlock);
  // Tiles of 16 rows x 64 columns (OpenCV's blocks), so that the source pixels of a tile stay in
  // the L1 cache across its rows, each tile's source lines read ahead; the bytes do not depend
  // on the order.
  constexpr int kTileRows = 16;
  for (int y0 = 0; y0 < src.rows; y0 += kTileRows)
    for (int xb = 0; xb < src.cols; xb += detail::kWarpBlock) {
      const int bw = std::min(detail::kWarpBlock, src.cols - xb);
      detail::touch_source_tile(m, y0, std::min(y0 + kTileRows, src.rows), xb, bw, src);
      for (int y = y0; y < std::min(y0 + kTileRows, src.rows); ++y) {
        auto* out = grey.ptr<std::uint8_t>(y) + xb;
#if GEOTRACK_X86 && defined(__GNUC__)
        if (path == WarpGreyPath::avx512) {
          detail::warp_grey_block_avx512(m, y, xb, bw, src, out, map);
          continue;
        }
#endif
        detail::warp_block_map_portable(m, y, xb, bw, map);
        detail::warp_grey_row_portable(src, map, out, bw);
      }
    }
}

}  // namespace geotrack::campaign
