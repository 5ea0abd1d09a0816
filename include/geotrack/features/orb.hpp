// SPDX-License-Identifier: MIT
/// @file geotrack's own ORB (Rublee et al., ICCV 2011): FAST-9 corners (Rosten & Drummond) on a
/// scale pyramid, ranked by the Harris response, oriented by the intensity centroid, described
/// by rBRIEF with the standard learned pattern - the same keypoints, responses, angles and
/// descriptors as `cv::ORB` of OpenCV 4.6 with its defaults (the paper's detector), several times
/// faster (docs/performance.md), with AVX-512 / AVX2 kernels chosen at run time.
///
/// Thread safety: one object per thread (it keeps its pyramid buffers between calls).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/features/detail/orb_filters.hpp"
#include "geotrack/features/detail/orb_kernels.hpp"
#include "geotrack/features/orb_path.hpp"
#include "geotrack/features/types.hpp"

namespace geotrack::features {

namespace detail {
/// CPU time of the calling thread (ms): step timings that do not depend on the machine's load
/// (wall time where the platform has no per-thread clock).
inline double thread_cpu_ms() noexcept {
#if defined(CLOCK_THREAD_CPUTIME_ID)
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
#else
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
#endif
}
}  // namespace detail

/// CPU time of the calling thread in each step of the last `detect_and_compute` (ms).
struct OrbTimings {
  double pyramid_ms = 0;     ///< image and mask pyramid (resize, mask threshold)
  double fast_ms = 0;        ///< FAST scores, non-maximum suppression, mask, first cull
  double harris_ms = 0;      ///< Harris responses and the final cull
  double angle_ms = 0;       ///< intensity-centroid orientation
  double blur_ms = 0;        ///< 7 x 7 Gaussian smoothing of the levels that have keypoints
  double descriptor_ms = 0;  ///< rBRIEF
  double total_ms = 0;
  std::vector<double> level_fast_ms;  ///< fast_ms per pyramid level
  std::vector<int> level_keypoints;   ///< keypoints kept per level
};

/// ORB equal to `cv::ORB::create(nfeatures)` of OpenCV 4.6 (scale factor 1.2, 8 levels, edge
/// threshold 31, first level 0, WTA_K 2, Harris score, patch 31, FAST threshold 20): same
/// keypoints in the same order, same responses, angles, sizes and octaves, same descriptors
/// (tests/features/orb_test.cpp, on the Songdo scenes and random images, every path).
///
/// What it does, per pyramid level l (scale s_l = 1.2^l in float, size round(W / s_l) x
/// round(H / s_l), each level resized from the previous one with OpenCV's bit-exact bilinear
/// resize, the mask likewise and then kept only where it is 255):
/// 1. FAST-9 with threshold t: score = (the largest t' at which the pixel is a corner) - 1, 3 x 3
///    non-maximum suppression (strictly greater than all 8 neighbours), then the mask, then the
///    border (keypoints closer than the edge threshold to the level's edge are dropped).
/// 2. The best 2 n_l by FAST score are kept, n_l = the level's share of the wanted count
///    (geometric in 1 / 1.2, the remainder on the last level); OpenCV's selection is
///    `nth_element` + `partition` (ties at the boundary kept), reproduced with the same calls so
///    that the order matches too.
/// 3. Harris response over a 7 x 7 block of 3 x 3 Sobel gradients (k = 0.04, OpenCV's float
///    evaluation order, no fused multiply-add), then the best n_l are kept the same way.
/// 4. Orientation: the angle (degrees, cv::fastAtan2) of the intensity centroid over the disc of
///    radius 15.
/// 5. rBRIEF: 256 tests of the learned pattern (features/detail/orb_pattern.hpp) rotated by the
///    angle, on the level smoothed by a 7 x 7 Gaussian (sigma 2, reflected border).
/// Keypoints are returned level by level, in the image's pixel coordinates (x s_l, y s_l), size
/// 31 s_l, octave l.
class SimdOrb {
 public:
  using Descriptor = std::uint8_t;
  struct Options {
    OrbPath path = OrbPath::automatic;  ///< kernel path; a forced path must be supported
    float scale_factor = 1.2f;          ///< pyramid decimation ratio (> 1); default 1.2 (OpenCV's)
    int levels = 8;                     ///< pyramid levels, 1..32; default 8
    /// Border without keypoints (px of each level), 22..1000; default 31. At least 22 so that
    /// every rotated test stays inside the level.
    int edge_threshold = 31;
    int fast_threshold = 20;  ///< FAST intensity threshold (grey levels), 0..254; default 20
  };

  /// @throws geotrack::Error naming the option and value.
  static void validate(const Options& o) {
    if (!(o.scale_factor > 1.f) || !std::isfinite(o.scale_factor))
      throw make_error({"", 0, "scale_factor"}, "must be > 1", value_text(o.scale_factor));
    if (o.levels < 1 || o.levels > 32) throw make_error({"", 0, "levels"}, "must be in 1..32", value_text(o.levels));
    if (o.edge_threshold < detail::kOrbDescRadius || o.edge_threshold > 1000)
      throw make_error({"", 0, "edge_threshold"}, "must be in 22..1000", value_text(o.edge_threshold));
    if (o.fast_threshold < 0 || o.fast_threshold > 254)
      throw make_error({"", 0, "fast_threshold"}, "must be in 0..254", value_text(o.fast_threshold));
    if (!is_supported(o.path))
      throw make_error({"", 0, "path"}, "SIMD path not supported by this CPU", std::string(to_string(o.path)));
  }

  SimdOrb() : SimdOrb(Options{}) {}
  explicit SimdOrb(const Options& o) : options_(o) {
    validate(o);
    path_ = o.path == OrbPath::automatic ? best_orb_path() : o.path;
  }
  /// Copies share nothing (the buffers are per object).
  SimdOrb(const SimdOrb& o) : options_(o.options_), path_(o.path_), levels_(), scores_(), blur_(), timings_() {}
  SimdOrb& operator=(const SimdOrb& o) {
    options_ = o.options_;
    path_ = o.path_;
    return *this;
  }
  SimdOrb(SimdOrb&&) noexcept = default;
  SimdOrb& operator=(SimdOrb&&) noexcept = default;
  ~SimdOrb() = default;

  [[nodiscard]] static constexpr DescriptorKind kind() noexcept { return DescriptorKind::binary; }
  [[nodiscard]] const Options& options() const noexcept { return options_; }
  /// The kernel path actually used (never `automatic`).
  [[nodiscard]] OrbPath path() const noexcept { return path_; }
  /// Step timings of the last call.
  [[nodiscard]] const OrbTimings& timings() const noexcept { return timings_; }

  /// Keypoints and descriptors of an 8-bit grey image (FeatureDetector).
  /// @param mask empty, or CV_8UC1 of the image's size: non-zero = keypoints allowed
  /// @param max_features wanted number of keypoints (> 0; OpenCV's `nfeatures`)
  /// (Deferred: docs/architecture.md, "Compile cost".)
  template <class = void>
  [[nodiscard]] Features detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features);

 private:
  struct Candidate {
    int x = 0, y = 0;
    float response = 0;
  };
  struct Level {
    cv::Mat image, mask, blurred;   ///< level 1+ images (level 0 uses the input), reused
    detail::LinearResizer resizer;  ///< from the previous level's size to this one's
    std::vector<Candidate> kp;
    float scale = 1;
  };

  /// OpenCV's KeyPointsFilter::retainBest: the best n by response, ties at the boundary kept;
  /// the same std::nth_element and std::partition calls so that the order is the same too.
  static void retain_best(std::vector<Candidate>& v, int n) {
    if (n < 0 || v.size() <= static_cast<std::size_t>(n)) return;
    if (n == 0) {
      v.clear();
      return;
    }
    const auto greater = [](const Candidate& a, const Candidate& b) { return a.response > b.response; };
    std::nth_element(v.begin(), v.begin() + (n - 1), v.end(), greater);
    const float boundary = v[static_cast<std::size_t>(n - 1)].response;
    const auto end =
        std::partition(v.begin() + n, v.end(), [boundary](const Candidate& c) { return c.response >= boundary; });
    v.resize(static_cast<std::size_t>(end - v.begin()));
  }

  void fast_level(const detail::ImageView& im, const cv::Mat& mask, std::vector<Candidate>& out);
  void fast_row(const detail::ImageView& im, int y, int x0, int x1, std::uint8_t* row) const {
    const int t = options_.fast_threshold;
    switch (path_) {
#if GEOTRACK_X86
      case OrbPath::avx512:
        detail::fast_scores_avx512(im, y, x0, x1, t, row);
        return;
      case OrbPath::avx2:
        detail::fast_scores_avx2(im, y, x0, x1, t, row);
        return;
#endif
      default:
        detail::fast_scores_portable(im, y, x0, x1, t, row);
        return;
    }
  }
  [[nodiscard]] detail::HarrisSums harris(const detail::ImageView& im, int x, int y) const {
#if GEOTRACK_X86
    if (path_ != OrbPath::portable) return detail::harris_sums_avx2(im, x, y);
#endif
    return detail::harris_sums_portable(im, x, y);
  }
  [[nodiscard]] detail::Moments moments(const detail::ImageView& im, int x, int y) const {
    switch (path_) {
#if GEOTRACK_X86
      case OrbPath::avx512:
        return detail::ic_moments_avx512(im, x, y);
      case OrbPath::avx2:
        return detail::ic_moments_avx2(im, x, y);
#endif
      default:
        return detail::ic_moments_portable(im, x, y, umax_);
    }
  }
  void brief(const std::uint8_t* centre, std::ptrdiff_t step, float c, float s, std::uint8_t* d) const {
    switch (path_) {
#if GEOTRACK_X86
      case OrbPath::avx512:
        detail::brief_avx512(centre, step, c, s, d);
        return;
      case OrbPath::avx2:
        detail::brief_avx2(centre, step, c, s, d);
        return;
#endif
      default:
        detail::brief_portable(centre, step, c, s, d);
        return;
    }
  }

  Options options_;
  OrbPath path_ = OrbPath::portable;
  std::array<int, detail::kOrbHalfPatch + 2> umax_ = detail::orb_umax();
  std::vector<Level> levels_;
  std::vector<std::uint8_t> scores_;  ///< 3 rows of FAST scores (ring)
  detail::Gaussian7 blur_;
  OrbTimings timings_;
};

inline void SimdOrb::fast_level(const detail::ImageView& im, const cv::Mat& mask, std::vector<Candidate>& out) {
  out.clear();
  const int e = options_.edge_threshold;
  if (im.width <= 2 * e || im.height <= 2 * e) return;
  const auto w = static_cast<std::size_t>(im.width);
  scores_.resize(3 * w);
  std::uint8_t* ring[3] = {scores_.data(), scores_.data() + w, scores_.data() + 2 * w};
  // Scores on [e - 1, W - e + 1) x [e - 1, H - e + 1): the keypoint region and its 1-px ring.
  const int x0 = e - 1, x1 = im.width - e + 1;
  fast_row(im, e - 1, x0, x1, ring[(e - 1) % 3]);
  fast_row(im, e, x0, x1, ring[e % 3]);
  for (int y = e; y < im.height - e; ++y) {
    fast_row(im, y + 1, x0, x1, ring[(y + 1) % 3]);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    const auto emit = [&](int x) { out.push_back({x, y, static_cast<float>(ring[y % 3][x])}); };
    switch (path_) {
#if GEOTRACK_X86
      case OrbPath::avx512:
        detail::fast_nms_avx512(ring[(y - 1) % 3], ring[y % 3], ring[(y + 1) % 3], m, e, im.width - e, emit);
        break;
      case OrbPath::avx2:
        detail::fast_nms_avx2(ring[(y - 1) % 3], ring[y % 3], ring[(y + 1) % 3], m, e, im.width - e, emit);
        break;
#endif
      default:
        detail::fast_nms_portable(ring[(y - 1) % 3], ring[y % 3], ring[(y + 1) % 3], m, e, im.width - e, emit);
        break;
    }
  }
}

template <class>
Features SimdOrb::detect_and_compute(const cv::Mat& grey, const cv::Mat& mask, int max_features) {
  const auto ms_since = [](double& t) {
    const double now = detail::thread_cpu_ms();
    const double ms = now - t;
    t = now;
    return ms;
  };
  const double start = detail::thread_cpu_ms();
  double t = start;
  Features out;
  out.kind = kind();
  const int n_levels = options_.levels;
  timings_ = {};
  timings_.level_fast_ms.assign(static_cast<std::size_t>(n_levels), 0.0);
  timings_.level_keypoints.assign(static_cast<std::size_t>(n_levels), 0);
  if (grey.empty()) return out;
  GEOTRACK_ASSERT(grey.type() == CV_8UC1, "ORB needs an 8-bit grey image");
  GEOTRACK_ASSERT(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == grey.size()),
                  "the mask must be CV_8UC1 and the size of the image");
  GEOTRACK_ASSERT(max_features > 0, "the wanted feature count must be positive");

  // 1. Pyramid (levels 1+ resized from the previous level, as OpenCV does).
  levels_.resize(static_cast<std::size_t>(n_levels));
  const auto sf = static_cast<double>(options_.scale_factor);
  const bool masked = !mask.empty();
  int last_level = n_levels;  // levels too small to hold a keypoint end the pyramid
  for (int l = 0; l < n_levels; ++l) {
    Level& L = levels_[static_cast<std::size_t>(l)];
    L.scale = static_cast<float>(std::pow(sf, static_cast<double>(l)));
    L.kp.clear();
    if (l == 0) continue;
    const cv::Size sz(detail::round_even(static_cast<float>(grey.cols) / L.scale),
                      detail::round_even(static_cast<float>(grey.rows) / L.scale));
    if (l >= last_level || sz.width < 1 || sz.height < 1) {
      last_level = std::min(last_level, l);
      continue;
    }
    const Level& P = levels_[static_cast<std::size_t>(l - 1)];
    const cv::Mat& prev = l == 1 ? grey : P.image;
    L.image.create(sz, CV_8U);
    L.resizer.prepare(prev.size(), sz);
    L.resizer.run(prev, L.image, path_);
    if (masked) {
      L.mask.create(sz, CV_8U);
      L.resizer.run(l == 1 ? mask : P.mask, L.mask, path_);
      cv::threshold(L.mask, L.mask, 254, 0, cv::THRESH_TOZERO);
    }
  }
  const auto level_image = [&](int l) -> const cv::Mat& {
    return l == 0 ? grey : levels_[static_cast<std::size_t>(l)].image;
  };
  // Without a mask this call uses none: the levels' masks may be a previous call's (another size).
  static const cv::Mat no_mask;
  const auto level_mask = [&](int l) -> const cv::Mat& {
    return !masked ? no_mask : l == 0 ? mask : levels_[static_cast<std::size_t>(l)].mask;
  };
  const auto view = [](const cv::Mat& m) {
    return detail::ImageView{m.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(m.step[0]), m.cols, m.rows};
  };
  timings_.pyramid_ms = ms_since(t);

  // Features per level: geometric in 1 / scale factor, the remainder on the last level.
  std::vector<int> wanted(static_cast<std::size_t>(n_levels));
  {
    const auto factor = static_cast<float>(1.0 / sf);
    float per_scale = static_cast<float>(max_features) * (1 - factor) /
                      (1 - static_cast<float>(std::pow(static_cast<double>(factor), static_cast<double>(n_levels))));
    int sum = 0;
    for (int l = 0; l < n_levels - 1; ++l) {
      wanted[static_cast<std::size_t>(l)] = detail::round_even(per_scale);
      sum += wanted[static_cast<std::size_t>(l)];
      per_scale = per_scale * factor;
    }
    wanted[static_cast<std::size_t>(n_levels - 1)] = std::max(max_features - sum, 0);
  }

  // 2. FAST + first cull (2 n_l by FAST score).
  for (int l = 0; l < last_level; ++l) {
    Level& L = levels_[static_cast<std::size_t>(l)];
    double tl = detail::thread_cpu_ms();
    fast_level(view(level_image(l)), level_mask(l), L.kp);
    retain_best(L.kp, 2 * wanted[static_cast<std::size_t>(l)]);
    timings_.level_fast_ms[static_cast<std::size_t>(l)] = ms_since(tl);
  }
  timings_.fast_ms = ms_since(t);

  // 3. Harris responses, then the final cull (n_l).
  for (int l = 0; l < last_level; ++l) {
    Level& L = levels_[static_cast<std::size_t>(l)];
    const detail::ImageView im = view(level_image(l));
    for (Candidate& c : L.kp) c.response = detail::harris_response(harris(im, c.x, c.y));
    retain_best(L.kp, wanted[static_cast<std::size_t>(l)]);
  }
  timings_.harris_ms = ms_since(t);

  std::size_t total = 0;
  for (int l = 0; l < last_level; ++l) total += levels_[static_cast<std::size_t>(l)].kp.size();
  out.keypoints.reserve(total);

  // 4. Orientation by the intensity centroid (on the unsmoothed level).
  for (int l = 0; l < last_level; ++l) {
    Level& L = levels_[static_cast<std::size_t>(l)];
    const detail::ImageView im = view(level_image(l));
    const float size = static_cast<float>(2 * detail::kOrbHalfPatch + 1) * L.scale;
    for (const Candidate& c : L.kp) {
      const detail::Moments m = moments(im, c.x, c.y);
      out.keypoints.emplace_back(static_cast<float>(c.x) * L.scale, static_cast<float>(c.y) * L.scale, size,
                                 cv::fastAtan2(static_cast<float>(m.m01), static_cast<float>(m.m10)), c.response, l,
                                 -1);
    }
    timings_.level_keypoints[static_cast<std::size_t>(l)] = static_cast<int>(L.kp.size());
  }
  timings_.angle_ms = ms_since(t);
  if (out.keypoints.empty()) {
    timings_.total_ms = ms_since(t) + timings_.pyramid_ms + timings_.fast_ms + timings_.harris_ms + timings_.angle_ms;
    return out;
  }

  // 5. Smoothing of the levels that have keypoints (only the pixels a test can reach: 18 px
  // around the keypoints, the largest rotated offset of the pattern), then rBRIEF.
  for (int l = 0; l < last_level; ++l) {
    Level& L = levels_[static_cast<std::size_t>(l)];
    if (L.kp.empty()) continue;
    const cv::Mat& src = level_image(l);
    L.blurred.create(src.size(), CV_8U);
    int y0 = src.rows, y1 = 0, x0 = src.cols, x1 = 0;
    for (const Candidate& c : L.kp) {
      y0 = std::min(y0, c.y), y1 = std::max(y1, c.y);
      x0 = std::min(x0, c.x), x1 = std::max(x1, c.x);
    }
    constexpr int r = detail::kOrbTestReach;
    blur_.run(view(src), L.blurred.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(L.blurred.step[0]), x0 - r,
              x1 + r + 1, y0 - r, y1 + r + 1, path_);
  }
  timings_.blur_ms = ms_since(t);
  out.descriptors.create(static_cast<int>(out.keypoints.size()), 32, CV_8U);
  const auto deg_to_rad = static_cast<float>(CV_PI / 180.f);
  std::size_t i = 0;
  for (int l = 0; l < last_level; ++l) {
    const Level& L = levels_[static_cast<std::size_t>(l)];
    const auto step = static_cast<std::ptrdiff_t>(L.blurred.step[0]);
    for (const Candidate& c : L.kp) {
      const float angle = out.keypoints[i].angle * deg_to_rad;
      const auto ca = static_cast<float>(std::cos(static_cast<double>(angle)));
      const auto sa = static_cast<float>(std::sin(static_cast<double>(angle)));
      brief(L.blurred.ptr<std::uint8_t>(c.y) + c.x, step, ca, sa,
            out.descriptors.ptr<std::uint8_t>(static_cast<int>(i)));
      ++i;
    }
  }
  timings_.descriptor_ms = ms_since(t);
  timings_.total_ms = detail::thread_cpu_ms() - start;
  return out;
}

}  // namespace geotrack::features
