// SPDX-License-Identifier: MIT
/// @file The campaign's photometric change (brightness, saturation, blur, fog) computed in strips
/// of rows that stay in the L2 cache, byte-identical to the plain OpenCV chain
/// (`detail::apply_photometric_reference`), with scratch buffers reused across trials.
///
/// Exactness, stage by stage: brightness (`convertScaleAbs`) and fog (`addWeighted` with white)
/// are per-value functions, so they are 256-entry tables built by calling OpenCV itself on probe
/// rows that send every value through both its vector body and its scalar tail (a draw whose
/// probes disagree falls back to the reference chain, status `reference_fallback`); BGR <-> HSV is
/// `cv::cvtColor` on each strip (a per-pixel conversion, row by row, as on the whole image); the
/// S factor is the reference's own table; the blur is OpenCV's bit-exact 8-bit Gaussian for
/// sigma 0 (separable binomial [1 2 1] / [1 4 6 4 1], BORDER_REFLECT_101, rounding half up) written
/// out here, fused with the fog table. tests/campaign/photometric_test.cpp proves the equality.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "geotrack/campaign/detail/photometric_hsv.hpp"
#include "geotrack/core/error.hpp"

#include "geotrack/core/platform.hpp"

namespace geotrack::campaign {

/// One trial's photometric parameters (the photometric half of a DistortionDraw).
struct PhotometricChange {
  double brightness = 1.0;  ///< `convertScaleAbs` alpha (gain, >= 0)
  double saturation = 1.0;  ///< HSV S channel factor (S * f clipped to [0, 255], truncated)
  int blur_kernel = 1;      ///< Gaussian kernel size (px, odd; 1 = none; 3 and 5 run in strips)
  double fog = 0.0;         ///< weight of white in [0, 1]: `addWeighted(img, 1 - fog, 255, fog)`
};

/// Instruction-set path of the strip kernels (same bytes on every path).
enum class PhotometricPath : std::uint8_t {
  automatic,  ///< AVX-512 (F, BW, VBMI) when this CPU has it, else portable
  avx512,     ///< AVX-512 F + BW + VBMI (256-byte tables in four registers)
  portable,   ///< plain C++
};

/// Which code converts BGR <-> HSV.
enum class HsvMode : std::uint8_t {
  automatic,  ///< `own` on the AVX-512 path, `opencv` on the portable path
  own,        ///< geotrack's one-pass conversions (detail/photometric_hsv.hpp), used only once
              ///< proven equal to cv::cvtColor on every input (a check run once per process and
              ///< path: 0.2 s with AVX-512, 0.5 s portable); otherwise `opencv`
  opencv,     ///< cv::cvtColor on each strip
};

/// How a call produced its image.
enum class PhotometricStatus : std::uint8_t {
  strips,              ///< the strip-wise path
  reference_fallback,  ///< the plain OpenCV chain (a table probe disagreed, or kernel not 1/3/5)
};

/// Buffers and tables of one caller, reused across trials (one per thread: the functions are
/// re-entrant as long as no two threads share a scratch).
struct PhotometricScratch {
  struct Options {
    int strip_rows = 16;  ///< image rows per strip (>= 1); 16 rows of a 4K image: ~0.9 MB of buffers
    PhotometricPath path = PhotometricPath::automatic;  ///< kernels to use (all give the same bytes)
    /// The colour stage (brightness, BGR2HSV, S, HSV2BGR, and fog without blur): `automatic`
    /// runs geotrack's one-pass conversions on the AVX-512 path and cv::cvtColor on strips on the
    /// portable one (OpenCV's own SIMD beats scalar code there).
    HsvMode hsv = HsvMode::automatic;
  };
  Options options;
  std::size_t fallbacks = 0;  ///< calls that took the reference chain (statistics)
  // tables and buffers, owned here so that the steady state allocates nothing
  std::array<std::uint8_t, 256> brightness_lut{}, saturation_lut{}, fog_lut{};
  cv::Mat bgr, hsv;                 ///< strip_rows x W, CV_8UC3
  std::vector<std::uint16_t> ring;  ///< (strip_rows + k - 1) rows of horizontal blur sums
  std::vector<std::uint8_t> pad;    ///< one row with (k / 2) reflected pixels on each side
  cv::Mat probe, probe_white, probe_out;
  int hsv_width = -1, hsv_vector_end = -1;  ///< OpenCV's HSV2BGR vector prefix for rows of hsv_width px
  cv::Mat tail_hsv, tail_bgr;               ///< the row pixels after the vector prefix
};

/// @throws Error naming the field when strip_rows < 1.
inline void validate(const PhotometricScratch::Options& o) {
  if (o.strip_rows < 1) throw make_error({"", 0, "strip_rows"}, "must be >= 1", value_text(o.strip_rows));
}

/// Whether this CPU (and build) can run `p`; `automatic` and `portable` always can.
[[nodiscard]] inline bool is_supported(PhotometricPath p) noexcept {
  switch (p) {
    case PhotometricPath::automatic:
    case PhotometricPath::portable:
      return true;
#if GEOTRACK_X86
    case PhotometricPath::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vbmi");
#else
    default:
      return false;
#endif
  }
  return false;
}

namespace detail {

/// The plain OpenCV chain of the reference (whole-image passes): brightness `convertScaleAbs`,
/// BGR2HSV, S * f clipped and truncated, HSV2BGR, GaussianBlur(k, sigma 0), fog `addWeighted`.
[[nodiscard]] inline cv::Mat apply_photometric_reference(const cv::Mat& bgr, const PhotometricChange& p) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw make_error({"", 0, "image"}, "the campaign needs a non-empty 8-bit BGR image");
  cv::Mat img;
  cv::convertScaleAbs(bgr, img, p.brightness, 0.0);
  cv::Mat hsv;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  std::array<std::uint8_t, 256> lut{};
  for (int v = 0; v < 256; ++v)
    lut[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(  // truncation, as numpy's astype(uint8)
        std::clamp(static_cast<double>(v) * p.saturation, 0.0, 255.0));
  for (int y = 0; y < hsv.rows; ++y) {
    auto* row = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < hsv.cols; ++x) row[x][1] = lut[row[x][1]];
  }
  cv::cvtColor(hsv, img, cv::COLOR_HSV2BGR);
  // A 1 x 1 Gaussian kernel is the identity (OpenCV copies), so it is skipped.
  if (p.blur_kernel > 1) cv::GaussianBlur(img, img, cv::Size(p.blur_kernel, p.blur_kernel), 0);
  const cv::Mat fog(img.size(), img.type(), cv::Scalar::all(255));
  cv::Mat out;
  cv::addWeighted(img, 1.0 - p.fog, fog, p.fog, 0.0, out);
  return out;
}

/// Builds the 256-entry table of a per-value OpenCV function `f(const Mat& in, Mat& out)` on
/// 1-row CV_8UC1 probes of several lengths (short ones run OpenCV's scalar code, the long one its
/// vector body, the others both), each covering all 256 values. False when two results for the
/// same value differ (the function is then not one table).
template <class F>
[[nodiscard]] bool probe_table(F&& f, std::array<std::uint8_t, 256>& lut, PhotometricScratch& s) {
  std::array<int, 256> seen;
  seen.fill(-1);
  static constexpr int kLengths[] = {3, 5, 13, 29, 61, 67, 125, 131, 4099};
  for (const int len : kLengths) {
    for (int start = 0; start < 256; start += len) {
      s.probe.create(1, len, CV_8UC1);
      auto* in = s.probe.ptr<std::uint8_t>(0);
      for (int i = 0; i < len; ++i) in[i] = static_cast<std::uint8_t>((start + i) & 255);
      f(s.probe, s.probe_out);
      const auto* out = s.probe_out.ptr<std::uint8_t>(0);
      for (int i = 0; i < len; ++i) {
        int& v = seen[in[i]];
        if (v >= 0 && v != out[i]) return false;
        v = out[i];
      }
    }
  }
  for (std::size_t v = 0; v < 256; ++v) lut[v] = static_cast<std::uint8_t>(seen[v]);
  return true;
}

// ---- portable kernels ----

inline void lut_portable(const std::uint8_t* src, std::uint8_t* dst, std::size_t n, const std::uint8_t* t) {
  for (std::size_t i = 0; i < n; ++i) dst[i] = t[src[i]];
}
/// Applies `t` in place to the middle byte (S) of each of `pixels` 3-byte pixels.
inline void lut_s_portable(std::uint8_t* hsv, std::size_t pixels, const std::uint8_t* t) {
  for (std::size_t i = 0; i < pixels; ++i) hsv[3 * i + 1] = t[hsv[3 * i + 1]];
}
/// The blur loops are plain 16-bit arithmetic; GCC's -O2 cost model leaves them scalar.
#if defined(__GNUC__) && !defined(__clang__)
#define GEOTRACK_PHOTOMETRIC_VECTORIZE __attribute__((optimize("tree-loop-vectorize")))
#else
#define GEOTRACK_PHOTOMETRIC_VECTORIZE
#endif

/// Horizontal binomial sums of one padded row: n outputs, pixel stride 3 bytes.
template <int R>
GEOTRACK_PHOTOMETRIC_VECTORIZE inline void hpass_portable(const std::uint8_t* __restrict pad,
                                                          std::uint16_t* __restrict h, std::size_t begin,
                                                          std::size_t n) {
  for (std::size_t i = begin; i < n; ++i) {
    if constexpr (R == 1)
      h[i] = static_cast<std::uint16_t>(pad[i] + 2 * pad[i + 3] + pad[i + 6]);
    else
      h[i] = static_cast<std::uint16_t>(pad[i] + 4 * pad[i + 3] + 6 * pad[i + 6] + 4 * pad[i + 9] + pad[i + 12]);
  }
}
/// Vertical binomial sums of 2R + 1 rows of horizontal sums, rounded, then the fog table.
template <int R>
GEOTRACK_PHOTOMETRIC_VECTORIZE inline void vpass_portable(const std::uint16_t* const* r, std::uint8_t* __restrict dst,
                                                          std::size_t begin, std::size_t n, const std::uint8_t* fog) {
  // the sums in a small buffer first (vectorisable), then the table (a byte gather, scalar)
  constexpr std::size_t kChunk = 256;
  std::uint16_t sum[kChunk];
  const std::uint16_t* __restrict r0 = r[0];
  const std::uint16_t* __restrict r1 = r[1];
  const std::uint16_t* __restrict r2 = r[2];
  const std::uint16_t* __restrict r3 = r[R == 2 ? 3 : 2];
  const std::uint16_t* __restrict r4 = r[R == 2 ? 4 : 2];
  for (std::size_t i0 = begin; i0 < n; i0 += kChunk) {
    const std::size_t m = std::min(kChunk, n - i0);
    for (std::size_t i = 0; i < m; ++i) {
      const std::size_t j = i0 + i;
      if constexpr (R == 1)
        sum[i] = static_cast<std::uint16_t>((r0[j] + 2 * r1[j] + r2[j] + 8) >> 4);
      else
        sum[i] = static_cast<std::uint16_t>((r0[j] + 4 * r1[j] + 6 * r2[j] + 4 * r3[j] + r4[j] + 128) >> 8);
    }
    for (std::size_t i = 0; i < m; ++i) dst[i0 + i] = fog[sum[i]];
  }
}

// ---- AVX-512 kernels (F + BW + VBMI), run-time dispatched ----
#if GEOTRACK_X86
#define GEOTRACK_PHOTOMETRIC_AVX512 __attribute__((target("avx512f,avx512bw,avx512vbmi")))

GEOTRACK_PHOTOMETRIC_AVX512 inline __m512i lut64(__m512i x, __m512i t0, __m512i t1, __m512i t2, __m512i t3) {
  const __m512i lo = _mm512_permutex2var_epi8(t0, x, t1);
  const __m512i hi = _mm512_permutex2var_epi8(t2, x, t3);
  return _mm512_mask_blend_epi8(_mm512_movepi8_mask(x), lo, hi);
}

GEOTRACK_PHOTOMETRIC_AVX512 inline void lut_avx512(const std::uint8_t* src, std::uint8_t* dst, std::size_t n,
                                                   const std::uint8_t* t) {
  const __m512i t0 = _mm512_loadu_si512(t), t1 = _mm512_loadu_si512(t + 64), t2 = _mm512_loadu_si512(t + 128),
                t3 = _mm512_loadu_si512(t + 192);
  std::size_t i = 0;
  for (; i + 64 <= n; i += 64) _mm512_storeu_si512(dst + i, lut64(_mm512_loadu_si512(src + i), t0, t1, t2, t3));
  lut_portable(src + i, dst + i, n - i, t);
}

GEOTRACK_PHOTOMETRIC_AVX512 inline void lut_s_avx512(std::uint8_t* hsv, std::size_t pixels, const std::uint8_t* t) {
  const __m512i t0 = _mm512_loadu_si512(t), t1 = _mm512_loadu_si512(t + 64), t2 = _mm512_loadu_si512(t + 128),
                t3 = _mm512_loadu_si512(t + 192);
  // bytes j of a 64-byte block starting at byte offset o (o mod 3 = 0, 1, 2) with (o + j) % 3 == 1
  __mmask64 m[3] = {0, 0, 0};
  for (unsigned o = 0; o < 3; ++o)
    for (unsigned j = 0; j < 64; ++j)
      if ((o + j) % 3 == 1) m[o] |= __mmask64{1} << j;
  const std::size_t n = 3 * pixels;
  std::size_t i = 0;
  unsigned o = 0;
  for (; i + 64 <= n; i += 64, o = (o + 1) % 3)  // 64 = 1 (mod 3)
    _mm512_mask_storeu_epi8(hsv + i, m[o], lut64(_mm512_loadu_si512(hsv + i), t0, t1, t2, t3));
  for (; i < n; ++i)
    if (i % 3 == 1) hsv[i] = t[hsv[i]];
}

/// 32 bytes widened to 16 bits.
GEOTRACK_PHOTOMETRIC_AVX512 inline __m512i load_u8x32(const std::uint8_t* p) {
  return _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}

template <int R>
GEOTRACK_PHOTOMETRIC_AVX512 inline void hpass_avx512(const std::uint8_t* pad, std::uint16_t* h, std::size_t n) {
  std::size_t i = 0;
#define ld(at) load_u8x32(pad + (at))
  for (; i + 32 <= n; i += 32) {
    __m512i v;
    if constexpr (R == 1) {
      v = _mm512_add_epi16(_mm512_add_epi16(ld(i), ld(i + 6)), _mm512_slli_epi16(ld(i + 3), 1));
    } else {
      const __m512i c = ld(i + 6);
      v = _mm512_add_epi16(_mm512_add_epi16(ld(i), ld(i + 12)),
                           _mm512_add_epi16(_mm512_slli_epi16(_mm512_add_epi16(ld(i + 3), ld(i + 9)), 2),
                                            _mm512_add_epi16(_mm512_slli_epi16(c, 2), _mm512_slli_epi16(c, 1))));
    }
    _mm512_storeu_si512(h + i, v);
  }
#undef ld
  hpass_portable<R>(pad, h, i, n);
}

template <int R>
GEOTRACK_PHOTOMETRIC_AVX512 inline __m512i vsum32(const std::uint16_t* const* r, std::size_t i) {
#define ld(k) _mm512_loadu_si512(r[k] + i)
  if constexpr (R == 1) {
    const __m512i s = _mm512_add_epi16(_mm512_add_epi16(ld(0), ld(2)), _mm512_slli_epi16(ld(1), 1));
    return _mm512_srli_epi16(_mm512_add_epi16(s, _mm512_set1_epi16(8)), 4);
  } else {
    const __m512i c = ld(2);
    const __m512i s =
        _mm512_add_epi16(_mm512_add_epi16(ld(0), ld(4)),
                         _mm512_add_epi16(_mm512_slli_epi16(_mm512_add_epi16(ld(1), ld(3)), 2),
                                          _mm512_add_epi16(_mm512_slli_epi16(c, 2), _mm512_slli_epi16(c, 1))));
    return _mm512_srli_epi16(_mm512_add_epi16(s, _mm512_set1_epi16(128)), 8);  // <= 65408: no overflow
  }
#undef ld
}

template <int R>
GEOTRACK_PHOTOMETRIC_AVX512 inline void vpass_avx512(const std::uint16_t* const* r, std::uint8_t* dst, std::size_t n,
                                                     const std::uint8_t* fog) {
  const __m512i t0 = _mm512_loadu_si512(fog), t1 = _mm512_loadu_si512(fog + 64), t2 = _mm512_loadu_si512(fog + 128),
                t3 = _mm512_loadu_si512(fog + 192);
  const __m512i order = _mm512_setr_epi64(0, 2, 4, 6, 1, 3, 5, 7);
  std::size_t i = 0;
  for (; i + 64 <= n; i += 64) {
    // packus works per 128-bit lane (a0 b0 a1 b1 ...): the 64-bit permutation restores the order
    const __m512i v =
        _mm512_maskz_permutexvar_epi64(0xFF, order, _mm512_packus_epi16(vsum32<R>(r, i), vsum32<R>(r, i + 32)));
    _mm512_storeu_si512(dst + i, lut64(v, t0, t1, t2, t3));
  }
  vpass_portable<R>(r, dst, i, n, fog);
}
#undef GEOTRACK_PHOTOMETRIC_AVX512
#endif

/// The kernels of one path.
struct PhotometricKernels {
  bool avx512 = false;
  void lut(const std::uint8_t* s, std::uint8_t* d, std::size_t n, const std::uint8_t* t) const {
#if GEOTRACK_X86
    if (avx512) return lut_avx512(s, d, n, t);
#endif
    lut_portable(s, d, n, t);
  }
  void lut_s(std::uint8_t* hsv, std::size_t pixels, const std::uint8_t* t) const {
#if GEOTRACK_X86
    if (avx512) return lut_s_avx512(hsv, pixels, t);
#endif
    lut_s_portable(hsv, pixels, t);
  }
  template <int R>
  void hpass(const std::uint8_t* pad, std::uint16_t* h, std::size_t n) const {
#if GEOTRACK_X86
    if (avx512) return hpass_avx512<R>(pad, h, n);
#endif
    hpass_portable<R>(pad, h, 0, n);
  }
  template <int R>
  void vpass(const std::uint16_t* const* r, std::uint8_t* d, std::size_t n, const std::uint8_t* fog) const {
#if GEOTRACK_X86
    if (avx512) return vpass_avx512<R>(r, d, n, fog);
#endif
    vpass_portable<R>(r, d, 0, n, fog);
  }
};

/// The strip loop for a kernel radius R (0: no blur, 1: 3 x 3, 2: 5 x 5); `out` is allocated.
/// The colour stage of one row with geotrack's conversions: the vector prefix in one pass, the
/// pixels after it through cv::cvtColor's HSV2BGR (its scalar code, as in the whole image);
/// `with_fog`: the fog table on the result.
inline void own_colour_row(const std::uint8_t* src, std::uint8_t* dst, int W, bool with_fog, PhotometricScratch& s,
                           const PhotometricKernels& kern) {
  const int ve = s.hsv_vector_end;
  const ColourTables t{s.brightness_lut.data(), s.saturation_lut.data(), with_fog ? s.fog_lut.data() : nullptr};
  colour_pixels(src, dst, ve, t, kern.avx512);
  if (ve == W) return;
  const int n = W - ve;
  s.tail_hsv.create(1, n, CV_8UC3);
  auto* hsv = s.tail_hsv.ptr<std::uint8_t>(0);
  const std::uint8_t* p = src + 3 * ve;
  for (int x = 0; x < n; ++x) {
    int h, sat, v;
    bgr2hsv_pixel(t.brightness[p[3 * x]], t.brightness[p[3 * x + 1]], t.brightness[p[3 * x + 2]], h, sat, v);
    hsv[3 * x] = static_cast<std::uint8_t>(h);
    hsv[3 * x + 1] = t.saturation[sat];
    hsv[3 * x + 2] = static_cast<std::uint8_t>(v);
  }
  cv::cvtColor(s.tail_hsv, s.tail_bgr, cv::COLOR_HSV2BGR);
  const auto* b = s.tail_bgr.ptr<std::uint8_t>(0);
  std::uint8_t* d = dst + 3 * ve;
  for (int i = 0; i < 3 * n; ++i) d[i] = with_fog ? t.out[b[i]] : b[i];
}

template <int R>
inline void photometric_strips(const cv::Mat& bgr, cv::Mat& out, PhotometricScratch& s, const PhotometricKernels& kern,
                               bool own_hsv) {
  const int W = bgr.cols, H = bgr.rows, S = s.options.strip_rows;
  const auto row_bytes = static_cast<std::size_t>(W) * 3;
  s.bgr.create(S, W, CV_8UC3);
  s.hsv.create(S, W, CV_8UC3);
  const int cap = S + 2 * R;  // ring rows: an output row needs rows [y - R, y + R] of the pre-blur image
  if constexpr (R > 0) {
    s.ring.resize(static_cast<std::size_t>(cap) * row_bytes);
    s.pad.resize(row_bytes + 6 * R);
  }
  int next_out = 0;  // first output row not yet written (blur only)
  for (int y0 = 0; y0 < H; y0 += S) {
    const int n = std::min(S, H - y0);
    if (own_hsv) {
      for (int j = 0; j < n; ++j)
        own_colour_row(bgr.ptr<std::uint8_t>(y0 + j),
                       R == 0 ? out.ptr<std::uint8_t>(y0 + j) : s.bgr.ptr<std::uint8_t>(j), W, R == 0, s, kern);
    } else {
      for (int j = 0; j < n; ++j)
        kern.lut(bgr.ptr<std::uint8_t>(y0 + j), s.bgr.ptr<std::uint8_t>(j), row_bytes, s.brightness_lut.data());
      cv::Mat a = s.bgr.rowRange(0, n), h = s.hsv.rowRange(0, n);
      cv::cvtColor(a, h, cv::COLOR_BGR2HSV);
      for (int j = 0; j < n; ++j)
        kern.lut_s(h.ptr<std::uint8_t>(j), static_cast<std::size_t>(W), s.saturation_lut.data());
      cv::cvtColor(h, a, cv::COLOR_HSV2BGR);
      if constexpr (R == 0)
        for (int j = 0; j < n; ++j)
          kern.lut(s.bgr.ptr<std::uint8_t>(j), out.ptr<std::uint8_t>(y0 + j), row_bytes, s.fog_lut.data());
    }
    if constexpr (R > 0) {
      for (int j = 0; j < n; ++j) {
        const std::uint8_t* row = s.bgr.ptr<std::uint8_t>(j);
        std::uint8_t* pad = s.pad.data();
        std::copy(row, row + row_bytes, pad + 3 * R);
        for (int x = -R; x < 0; ++x)
          for (int c = 0; c < 3; ++c)
            pad[3 * (x + R) + c] = row[3 * cv::borderInterpolate(x, W, cv::BORDER_REFLECT_101) + c];
        for (int x = W; x < W + R; ++x)
          for (int c = 0; c < 3; ++c)
            pad[3 * (x + R) + c] = row[3 * cv::borderInterpolate(x, W, cv::BORDER_REFLECT_101) + c];
        kern.template hpass<R>(pad, s.ring.data() + static_cast<std::size_t>((y0 + j) % cap) * row_bytes, row_bytes);
      }
      const int last = (y0 + n == H) ? H - 1 : y0 + n - 1 - R;  // rows whose neighbourhood is computed
      for (; next_out <= last; ++next_out) {
        const std::uint16_t* rows[2 * R + 1];
        for (int k = -R; k <= R; ++k)
          rows[k + R] = s.ring.data() +
                        static_cast<std::size_t>(cv::borderInterpolate(next_out + k, H, cv::BORDER_REFLECT_101) % cap) *
                            row_bytes;
        kern.template vpass<R>(rows, out.ptr<std::uint8_t>(next_out), row_bytes, s.fog_lut.data());
      }
    }
  }
}

}  // namespace detail

/// The photometric change of one trial into `out` (reused when it already has the size and
/// type), byte-identical to `detail::apply_photometric_reference`. `out` may be `bgr` itself.
/// Starts no threads of its own (cv::cvtColor on a strip may use OpenCV's pool as the reference does).
/// @throws Error when the image is not 8-bit 3-channel or the scratch options are invalid.
[[nodiscard]] inline PhotometricStatus apply_photometric_into(const cv::Mat& bgr, const PhotometricChange& p,
                                                              cv::Mat& out, PhotometricScratch& s) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw make_error({"", 0, "image"}, "the campaign needs a non-empty 8-bit BGR image");
  validate(s.options);
  const int k = p.blur_kernel;
  auto fallback = [&] {
    ++s.fallbacks;
    out = detail::apply_photometric_reference(bgr, p);
    return PhotometricStatus::reference_fallback;
  };
  if (k != 1 && k != 3 && k != 5) return fallback();
  const bool ok_b = detail::probe_table(
      [&](const cv::Mat& in, cv::Mat& o) { cv::convertScaleAbs(in, o, p.brightness, 0.0); }, s.brightness_lut, s);
  const bool ok_f = ok_b && detail::probe_table(
                                [&](const cv::Mat& in, cv::Mat& o) {
                                  s.probe_white.create(in.size(), in.type());
                                  s.probe_white.setTo(cv::Scalar::all(255));
                                  cv::addWeighted(in, 1.0 - p.fog, s.probe_white, p.fog, 0.0, o);
                                },
                                s.fog_lut, s);
  if (!ok_f) return fallback();
  for (int v = 0; v < 256; ++v)
    s.saturation_lut[static_cast<std::size_t>(v)] =
        static_cast<std::uint8_t>(std::clamp(static_cast<double>(v) * p.saturation, 0.0, 255.0));
  const PhotometricPath path =
      s.options.path == PhotometricPath::automatic
          ? (is_supported(PhotometricPath::avx512) ? PhotometricPath::avx512 : PhotometricPath::portable)
          : s.options.path;
  const detail::PhotometricKernels kern{.avx512 =
                                            path == PhotometricPath::avx512 && is_supported(PhotometricPath::avx512)};
  // Rows are written only after every source row they could overwrite has been read, so `out`
  // may alias `bgr`; a non-continuous source (a view) is fine too, rows are read one by one.
  if (out.data != bgr.data || out.size() != bgr.size() || out.type() != CV_8UC3) out.create(bgr.size(), CV_8UC3);
  bool own = s.options.hsv == HsvMode::own || (s.options.hsv == HsvMode::automatic && kern.avx512);
  if (own) {
    if (s.hsv_width != bgr.cols) {
      s.hsv_width = bgr.cols;
      s.hsv_vector_end = detail::hsv2bgr_vector_end(bgr.cols);
      // the pixels after the prefix go through cvtColor on their own: it must run them as scalar too
      if (s.hsv_vector_end >= 0 && s.hsv_vector_end < bgr.cols &&
          detail::hsv2bgr_vector_end(bgr.cols - s.hsv_vector_end) != 0)
        s.hsv_vector_end = -1;
    }
    own = s.hsv_vector_end >= 0 && detail::own_hsv_verified(kern.avx512);
  }
  switch (k) {
    case 1:
      detail::photometric_strips<0>(bgr, out, s, kern, own);
      break;
    case 3:
      detail::photometric_strips<1>(bgr, out, s, kern, own);
      break;
    default:
      detail::photometric_strips<2>(bgr, out, s, kern, own);
      break;
  }
  return PhotometricStatus::strips;
}

}  // namespace geotrack::campaign
