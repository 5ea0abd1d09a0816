// SPDX-License-Identifier: MIT
/// @file geotrack's own Shi-Tomasi ("good features to track") corner detector: the same corners,
/// in the same order, as `cv::goodFeaturesToTrack` of OpenCV 4.6 (the minimum-eigenvalue
/// response, or Harris), with AVX-512 / AVX2 kernels chosen at run time.
///
/// Thread safety: one object per thread (it keeps its buffers between calls).
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/platform.hpp"
#include "geotrack/features/detail/shi_tomasi_kernels.hpp"

namespace geotrack::features {

/// Instruction-set path of the Shi-Tomasi kernels (same corners on every path).
enum class ShiTomasiPath : std::uint8_t {
  automatic,  ///< the fastest path this CPU supports (chosen at run time)
  avx512,     ///< AVX-512 F (with AVX2 + FMA)
  avx2,       ///< AVX2 + FMA
  portable,   ///< plain C++
};

[[nodiscard]] constexpr std::string_view to_string(ShiTomasiPath p) noexcept {
  switch (p) {
    case ShiTomasiPath::automatic:
      return "automatic";
    case ShiTomasiPath::avx512:
      return "avx512";
    case ShiTomasiPath::avx2:
      return "avx2";
    case ShiTomasiPath::portable:
      return "portable";
  }
  return "unknown";
}

/// Whether this CPU (and build) can run `p`; `automatic` and `portable` always can.
[[nodiscard]] inline bool is_supported(ShiTomasiPath p) noexcept {
  switch (p) {
    case ShiTomasiPath::automatic:
    case ShiTomasiPath::portable:
      return true;
#if GEOTRACK_X86 && defined(__GNUC__)
    case ShiTomasiPath::avx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case ShiTomasiPath::avx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    default:
      return false;
#endif
  }
  return false;
}

/// The path `automatic` resolves to on this CPU.
[[nodiscard]] inline ShiTomasiPath best_shi_tomasi_path() noexcept {
  if (is_supported(ShiTomasiPath::avx512)) return ShiTomasiPath::avx512;
  if (is_supported(ShiTomasiPath::avx2)) return ShiTomasiPath::avx2;
  return ShiTomasiPath::portable;
}

/// Options of ShiTomasi, named after goodFeaturesToTrack's parameters; defaults are those of
/// the camera-motion compensation (tracking/sparse_gmc.hpp).
struct ShiTomasiOptions {
  int max_corners = 1000;                         ///< most corners returned (>= 0; 0: no limit)
  double quality_level = 0.01;                    ///< response threshold as a fraction of the largest response (> 0)
  double min_distance = 1;                        ///< least Euclidean distance between returned corners (px, >= 0)
  int block_size = 3;                             ///< side of the averaging block (px), 1..255
  bool use_harris = false;                        ///< Harris response instead of the minimum eigenvalue
  double harris_k = 0.04;                         ///< Harris k
  ShiTomasiPath path = ShiTomasiPath::automatic;  ///< kernel path; a forced path must be supported
};

/// Corners equal to `cv::goodFeaturesToTrack(img, corners, max_corners, quality_level,
/// min_distance, noArray(), block_size, use_harris, harris_k)` of OpenCV 4.6 on an x86-64 CPU
/// with AVX2 + FMA (the same float coordinates, in the same order; tests/features/
/// shi_tomasi_test.cpp, on every path).
///
/// What it does (each step in OpenCV's floating-point order):
/// 1. 3 x 3 Sobel derivatives dx, dy in float, scaled by 1 / (4 block_size 255), borders
///    reflected (BORDER_REFLECT_101); the smoothing taps are fused multiply-adds as in OpenCV's
///    AVX2 filters.
/// 2. Block sums (block_size x block_size, not normalised, reflected borders) of dx dx, dx dy,
///    dy dy, horizontally then vertically with OpenCV's running double sums, rounded to float.
/// 3. The response: the minimum eigenvalue of the 2 x 2 matrix, or Harris det - k trace^2 (whose
///    evaluation order OpenCV changes over the last pixels of the image; reproduced).
/// 4. Responses not above quality_level x the largest one are set to 0; a pixel not on the
///    image's border is a candidate when its response is non-zero and the largest of its 3 x 3
///    neighbourhood. Candidates are ranked by response, ties by position (later first).
/// 5. With min_distance >= 1 a candidate closer than min_distance to an accepted one (OpenCV's
///    grid of cells of round(min_distance) px, the 3 x 3 cells around it) is dropped; the first
///    max_corners are returned.
///
/// A sub-matrix gives OpenCV's corners of it too: the derivatives at its border read the parent
/// image's pixels beyond it, as OpenCV's Sobel filter does.
class ShiTomasi {
 public:
  using Options = ShiTomasiOptions;

  /// @throws geotrack::Error naming the option and value.
  static void validate(const Options& o) {
    if (o.max_corners < 0) throw make_error({"", 0, "max_corners"}, "must be >= 0", value_text(o.max_corners));
    if (!(o.quality_level > 0) || !std::isfinite(o.quality_level))
      throw make_error({"", 0, "quality_level"}, "must be > 0", value_text(o.quality_level));
    if (!(o.min_distance >= 0) || !std::isfinite(o.min_distance))
      throw make_error({"", 0, "min_distance"}, "must be >= 0", value_text(o.min_distance));
    if (o.block_size < 1 || o.block_size > 255)
      throw make_error({"", 0, "block_size"}, "must be in 1..255", value_text(o.block_size));
    if (!std::isfinite(o.harris_k)) throw make_error({"", 0, "harris_k"}, "must be finite", value_text(o.harris_k));
    if (!is_supported(o.path))
      throw make_error({"", 0, "path"}, "SIMD path not supported by this CPU", std::string(to_string(o.path)));
  }

  ShiTomasi() : ShiTomasi(Options{}) {}
  explicit ShiTomasi(const Options& o) : options_(o) {
    validate(o);
    path_ = o.path == ShiTomasiPath::automatic ? best_shi_tomasi_path() : o.path;
#if GEOTRACK_X86 && defined(__GNUC__)
    have_avx_ = __builtin_cpu_supports("avx");
#endif
  }

  [[nodiscard]] const Options& options() const noexcept { return options_; }
  /// The kernel path actually used (never `automatic`).
  [[nodiscard]] ShiTomasiPath path() const noexcept { return path_; }
  /// The last `detect`'s response image (CV_32FC1, before the threshold): equal to
  /// cv::cornerMinEigenVal, or cv::cornerHarris, of that image. A view of the detector's buffer,
  /// valid until the next call; empty before the first call and after an empty image.
  [[nodiscard]] cv::Mat response() const {
    if (w_ == 0 || h_ == 0) return {};
    return {h_, w_, CV_32FC1, const_cast<float*>(resp_.data())};
  }

  /// The corners of an 8-bit grey image (CV_8UC1), best first; none for an empty image.
  /// @throws geotrack::Error for another image type.
  void detect(const cv::Mat& grey8, std::vector<cv::Point2f>& out) {
    out.clear();
    if (grey8.empty()) {
      w_ = h_ = 0;
      return;
    }
    if (grey8.type() != CV_8UC1 || grey8.dims != 2)
      throw make_error({"", 0, "image"}, "must be 8-bit, one channel (CV_8UC1)", value_text(grey8.type()));
    w_ = grey8.cols, h_ = grey8.rows;
    const float max_response = responses(grey8);
    float thr = static_cast<float>(static_cast<double>(max_response) * options_.quality_level);
    if (thr >= 0.f) {
      // responses() collected the local maxima above a lower bound of the threshold: keep those
      // above it (the keys order as their responses).
      thr = thr == 0.f ? 0.f : thr;  // +0
      const std::uint64_t lowest = key_of(thr, 0xffffffffu);
      keys_.erase(std::remove_if(keys_.begin(), keys_.end(), [lowest](std::uint64_t k) { return k <= lowest; }),
                  keys_.end());
    } else {
      collect(thr);  // every response negative: the general comparison over the whole image
    }
    select(out);
  }

 private:
  /// Every pixel's response into resp_; returns the largest. On the way, each row's local maxima
  /// above max(0, the threshold of the largest response so far) - a lower bound of the final
  /// threshold when that is not negative - into keys_.
  float responses(const cv::Mat& img) {
    const int w = w_, h = h_, b = options_.block_size, r = b / 2;
    const auto wz = static_cast<std::size_t>(w);
    resp_.resize(wz * static_cast<std::size_t>(h));
    for (auto& p : pad_) p.resize(wz + static_cast<std::size_t>(b));
    hmax_.resize(3 * wz);
    hits_.resize(wz + 8);
    keys_.clear();
    ring_.resize(3 * static_cast<std::size_t>(b) * wz);
    sum_.resize(3 * wz);
    std::fill(sum_.begin(), sum_.end(), 0.0);

    double scale = static_cast<double>(1 << 2) * b;  // OpenCV's cornerEigenValsVecs scale, ksize 3
    scale *= 255.0;
    scale = 1.0 / scale;
    // The Sobel filter reads a sub-matrix's parent image beyond its border (reflected at the
    // parent's border), as OpenCV's does; the later steps work on images of the input's size.
    cv::Size whole;
    cv::Point ofs;
    img.locateROI(whole, ofs);
    const detail::SobelParams ks{static_cast<float>(scale), static_cast<float>(2 * scale),
                                 detail::reflect101(ofs.x - 1, whole.width) - ofs.x,
                                 detail::reflect101(ofs.x + w, whole.width) - ofs.x};
    const auto row_at = [&](int y) {
      const int g = detail::reflect101(ofs.y + y, whole.height) - ofs.y;
      return img.data + static_cast<std::ptrdiff_t>(g) * static_cast<std::ptrdiff_t>(img.step[0]);
    };

    // Virtual row k (-r <= k < h - r + b - 1) of horizontal box sums, ring slot (k + r) mod b.
    const auto slot = [&](int k, int c) { return ring_.data() + ((static_cast<std::size_t>(k + r) % b) * 3 + c) * wz; };
    const auto box_row = [&](int k) {
      const int y = detail::reflect101(k, h);
      const std::uint8_t* up = row_at(y - 1);
      const std::uint8_t* mid = row_at(y);
      const std::uint8_t* dn = row_at(y + 1);
      sobel_row(up, mid, dn, ks, {pad_[0].data() + r, pad_[1].data() + r, pad_[2].data() + r});
      for (int c = 0; c < 3; ++c) {
        float* p = pad_[c].data() + r;
        for (int x = -r; x < 0; ++x) p[x] = p[detail::reflect101(x, w)];
        for (int x = w; x < w + b - 1 - r; ++x) p[x] = p[detail::reflect101(x, w)];
        box_row_k(pad_[c].data(), b, slot(k, c));
      }
    };

    for (int k = -r; k < -r + b - 1; ++k) {
      box_row(k);
      for (int c = 0; c < 3; ++c) {
        const double* s = slot(k, c);
        double* d = sum_.data() + static_cast<std::size_t>(c) * wz;
        for (int x = 0; x < w; ++x) d[x] += s[x];
      }
    }
    detail::ResponseParams rp;
    rp.harris = options_.use_harris;
    rp.k = options_.harris_k;
    rp.kf = static_cast<float>(options_.harris_k);
    rp.split = detail::HarrisSplit::of(static_cast<long long>(w) * h, have_avx_);
    float mx = -std::numeric_limits<float>::max();
    for (int y = 0; y < h; ++y) {
      const int knew = y - r + b - 1;
      box_row(knew);
      double* sum[3];
      const double *add[3], *sub[3];
      for (int c = 0; c < 3; ++c) {
        sum[c] = sum_.data() + static_cast<std::size_t>(c) * wz;
        add[c] = slot(knew, c);
        sub[c] = slot(y - r, c);
      }
      rp.row_start = static_cast<long long>(y) * w;
      float* out = resp_.data() + static_cast<std::size_t>(y) * wz;
      switch (path_) {
#if GEOTRACK_X86
        case ShiTomasiPath::avx512:
          mx = detail::column_response_avx512(sum, add, sub, w, rp, out, mx);
          break;
        case ShiTomasiPath::avx2:
          mx = detail::column_response_avx2(sum, add, sub, w, rp, out, mx);
          break;
#endif
        default:
          mx = detail::column_response_portable(sum, add, sub, 0, w, rp, out, mx);
          break;
      }
      if (w >= 3) scan_row(y, mx);
    }
    return mx;
  }

  /// Row y's horizontal maxima; then, from y = 2 on, the local maxima of row y - 1 (its three
  /// rows are done) above max(0, mx quality_level) into keys_.
  void scan_row(int y, float mx) {
    const auto wz = static_cast<std::size_t>(w_);
    const float* row = resp_.data() + static_cast<std::size_t>(y) * wz;
    const auto hrow = [&](int yy) { return hmax_.data() + static_cast<std::size_t>(yy % 3) * wz; };
    const float t = std::max(0.f, static_cast<float>(static_cast<double>(mx) * options_.quality_level));
    const int w1 = w_ - 1;
    switch (path_) {
#if GEOTRACK_X86
      case ShiTomasiPath::avx512:
        detail::hmax_row_avx512(row, 1, w1, hrow(y));
        break;
      case ShiTomasiPath::avx2:
        detail::hmax_row_avx2(row, 1, w1, hrow(y));
        break;
#endif
      default:
        detail::hmax_row_portable(row, 1, w1, hrow(y));
        break;
    }
    if (y < 2) return;
    const float* mid = row - wz;
    int* hits = hits_.data();
    int n = 0;
    switch (path_) {
#if GEOTRACK_X86
      case ShiTomasiPath::avx512:
        n = detail::local_max_h_avx512(hrow(y - 2), mid, hrow(y), 1, w1, t, hits);
        break;
      case ShiTomasiPath::avx2:
        n = detail::local_max_h_avx2(hrow(y - 2), mid, hrow(y), 1, w1, t, hits);
        break;
#endif
      default:
        n = detail::local_max_h_portable(hrow(y - 2), mid, hrow(y), 1, w1, t, hits);
        break;
    }
    const auto base = static_cast<std::uint32_t>(static_cast<std::size_t>(y - 1) * wz);
    for (int i = 0; i < n; ++i) keys_.push_back(key_of(mid[hits[i]], base + static_cast<std::uint32_t>(hits[i])));
  }

  void sobel_row(const std::uint8_t* up, const std::uint8_t* mid, const std::uint8_t* dn, detail::SobelParams ks,
                 const detail::Products& out) const {
    switch (path_) {
#if GEOTRACK_X86
      case ShiTomasiPath::avx512:
        detail::sobel_row_avx512(up, mid, dn, w_, ks, out);
        return;
      case ShiTomasiPath::avx2:
        detail::sobel_row_avx2(up, mid, dn, w_, ks, out);
        return;
#endif
      default:
        detail::sobel_row_portable(up, mid, dn, w_, ks, out);
        return;
    }
  }
  void box_row_k(const float* p, int b, double* out) const {
    switch (path_) {
#if GEOTRACK_X86
      case ShiTomasiPath::avx512:
        detail::box_row_avx512(p, w_, b, out);
        return;
      case ShiTomasiPath::avx2:
        detail::box_row_avx2(p, w_, b, out);
        return;
#endif
      default:
        detail::box_row_portable(p, w_, b, out);
        return;
    }
  }

  /// Order key of a candidate: response (as an ordered integer) then position, both descending
  /// (OpenCV sorts the responses' addresses by value, ties by address, larger first).
  [[nodiscard]] static std::uint64_t key_of(float v, std::uint32_t idx) noexcept {
    std::uint32_t u = 0;
    std::memcpy(&u, &v, sizeof u);
    u = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
    return (static_cast<std::uint64_t>(u) << 32) | idx;
  }

  /// The local maxima above the threshold, not on the image's border, into keys_ (the general
  /// comparison of OpenCV's thresholded image with its dilation, for a negative threshold).
  void collect(float thr) {
    keys_.clear();
    const int w = w_, h = h_;
    if (w < 3 || h < 3) return;
    const auto wz = static_cast<std::size_t>(w);
    for (int y = 1; y < h - 1; ++y) {
      const float* mid = resp_.data() + static_cast<std::size_t>(y) * wz;
      const auto base = static_cast<std::uint32_t>(static_cast<std::size_t>(y) * wz);
      const auto emit = [&](int x) { keys_.push_back(key_of(mid[x], base + static_cast<std::uint32_t>(x))); };
      switch (path_) {
#if GEOTRACK_X86
        case ShiTomasiPath::avx512:
          detail::local_max_avx512(mid - wz, mid, mid + wz, 1, w - 1, thr, emit);
          break;
        case ShiTomasiPath::avx2:
          detail::local_max_avx2(mid - wz, mid, mid + wz, 1, w - 1, thr, emit);
          break;
#endif
        default:
          detail::local_max_portable(mid - wz, mid, mid + wz, 1, w - 1, thr, emit);
          break;
      }
    }
  }

  /// Ranks keys_ and keeps the corners (distance filter, count).
  void select(std::vector<cv::Point2f>& out) {
    const std::size_t n = keys_.size();
    if (n == 0) return;
    const auto greater = [](std::uint64_t a, std::uint64_t b) { return a > b; };
    const std::size_t limit = options_.max_corners > 0 ? static_cast<std::size_t>(options_.max_corners) : n;
    const auto wz = static_cast<std::uint32_t>(w_);
    const auto point = [wz](std::uint64_t key) {
      const auto idx = static_cast<std::uint32_t>(key);
      return cv::Point2f(static_cast<float>(idx % wz), static_cast<float>(idx / wz));
    };
    const double md = options_.min_distance;
    if (md < 1 || md * md <= 1) {
      // No candidate can be rejected: distinct pixels are at least 1 px apart.
      const std::size_t m = std::min(limit, n);
      if (m < n) std::nth_element(keys_.begin(), keys_.begin() + static_cast<std::ptrdiff_t>(m), keys_.end(), greater);
      std::sort(keys_.begin(), keys_.begin() + static_cast<std::ptrdiff_t>(m), greater);
      out.reserve(m);
      for (std::size_t i = 0; i < m; ++i) out.push_back(point(keys_[i]));
      return;
    }
    // OpenCV's grid: cells of round(min_distance) px; a candidate is checked against the accepted
    // corners of its cell and the 8 around it.
    const int cell = static_cast<int>(std::nearbyint(md));
    const int gw = (w_ + cell - 1) / cell, gh = (h_ + cell - 1) / cell;
    const double md2 = md * md;
    const auto cells = static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh);
    if (head_.size() != cells) head_.assign(cells, -1);
    next_.clear();
    std::sort(keys_.begin(), keys_.end(), greater);
    for (std::size_t i = 0; i < n && out.size() < limit; ++i) {
      const cv::Point2f p = point(keys_[i]);
      const int x = static_cast<int>(p.x), y = static_cast<int>(p.y);
      const int xc = x / cell, yc = y / cell;
      const int x1 = std::max(0, xc - 1), y1 = std::max(0, yc - 1);
      const int x2 = std::min(gw - 1, xc + 1), y2 = std::min(gh - 1, yc + 1);
      bool good = true;
      for (int yy = y1; yy <= y2 && good; ++yy)
        for (int xx = x1; xx <= x2 && good; ++xx)
          for (int j =
                   head_[static_cast<std::size_t>(yy) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(xx)];
               j >= 0; j = next_[static_cast<std::size_t>(j)]) {
            const cv::Point2f& q = out[static_cast<std::size_t>(j)];
            const float ddx = static_cast<float>(x) - q.x, ddy = static_cast<float>(y) - q.y;
            const float d2 = detail::no_contract(ddx * ddx) + detail::no_contract(ddy * ddy);
            if (static_cast<double>(d2) < md2) {
              good = false;
              break;
            }
          }
      if (!good) continue;
      const std::size_t c = static_cast<std::size_t>(yc) * static_cast<std::size_t>(gw) + static_cast<std::size_t>(xc);
      next_.push_back(head_[c]);
      head_[c] = static_cast<int>(out.size());
      out.push_back(p);
    }
    for (const cv::Point2f& p : out)  // leave the grid empty for the next call
      head_[static_cast<std::size_t>(static_cast<int>(p.y) / cell) * static_cast<std::size_t>(gw) +
            static_cast<std::size_t>(static_cast<int>(p.x) / cell)] = -1;
  }

  Options options_;
  ShiTomasiPath path_ = ShiTomasiPath::portable;
  bool have_avx_ = false;  ///< whether OpenCV's AVX response loop runs on this CPU (Harris order)
  int w_ = 0, h_ = 0;
  std::vector<float> resp_;
  std::vector<float> pad_[3];  ///< one row of dx dx, dx dy, dy dy with the block's border
  std::vector<double> ring_;   ///< block_size rows x 3 channels of horizontal box sums
  std::vector<double> sum_;    ///< 3 channels of vertical running sums
  std::vector<float> hmax_;    ///< 3 rows (ring) of horizontal response maxima
  std::vector<int> hits_;      ///< one row's local maxima (columns)
  std::vector<std::uint64_t> keys_;
  std::vector<int> head_, next_;  ///< distance grid: first corner of each cell, next in its cell
};

}  // namespace geotrack::features
