// SPDX-License-Identifier: MIT
/// @file 1-D smoothers for speed profiles (paper Appendix B, eq. gaussian_smoothing): a Gaussian
/// filter equal to SciPy's `gaussian_filter1d` and a Savitzky-Golay filter equal to SciPy's
/// `savgol_filter`, with SciPy's boundary modes.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/traffic/concepts.hpp"

namespace geotrack::traffic::smoothing {

/// How a signal is extended beyond its ends (SciPy `ndimage` names). For x = a b c d:
enum class Boundary : std::uint8_t {
  reflect,   ///< half-sample symmetric: d c b a | a b c d | d c b a (SciPy default; the code and dataset)
  mirror,    ///< whole-sample symmetric: d c b | a b c d | c b a (the paper's printed r(j))
  nearest,   ///< edge value repeated: a a a | a b c d | d d d
  constant,  ///< a constant `cval`: k k k | a b c d | k k k
  interp,    ///< Savitzky-Golay only: polynomial fit on the first/last window (SciPy `interp`)
};

[[nodiscard]] constexpr std::string_view to_string(Boundary b) noexcept {
  switch (b) {
    case Boundary::reflect:
      return "reflect";
    case Boundary::mirror:
      return "mirror";
    case Boundary::nearest:
      return "nearest";
    case Boundary::constant:
      return "constant";
    case Boundary::interp:
      return "interp";
  }
  return "?";
}
/// @throws Error for a name that is not one of the modes.
[[nodiscard]] inline Boundary parse_boundary(std::string_view s) {
  for (Boundary b : {Boundary::reflect, Boundary::mirror, Boundary::nearest, Boundary::constant, Boundary::interp})
    if (s == to_string(b)) return b;
  throw make_error({}, "unknown boundary mode (reflect, mirror, nearest, constant, interp)", s);
}

namespace detail {
/// NumPy's pairwise summation (`np.sum` of a contiguous float64 array), bit for bit.
[[nodiscard]] inline double numpy_sum(const double* a, std::size_t n) noexcept {
  if (n < 8) {
    double r = 0.0;
    for (std::size_t i = 0; i < n; ++i) r += a[i];
    return r;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (std::size_t j = 0; j < 8; ++j) r[j] += a[i + j];
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return numpy_sum(a, n2) + numpy_sum(a + n2, n - n2);
}

/// Index in [0, n) of the extended sample j (any integer) for the index-mapping modes.
[[nodiscard]] inline std::int64_t map_index(std::int64_t j, std::int64_t n, Boundary mode) noexcept {
  if (j >= 0 && j < n) return j;
  switch (mode) {
    case Boundary::nearest:
      return j < 0 ? 0 : n - 1;
    case Boundary::mirror: {
      if (n == 1) return 0;
      const std::int64_t p = 2 * n - 2;
      std::int64_t m = j % p;
      if (m < 0) m += p;
      return m >= n ? p - m : m;
    }
    case Boundary::reflect:
    default: {
      const std::int64_t p = 2 * n;
      std::int64_t m = j % p;
      if (m < 0) m += p;
      return m >= n ? p - 1 - m : m;
    }
  }
}

/// The line extended by `r` samples on both sides with the boundary mode.
inline void extend(std::span<const double> x, std::int64_t r, Boundary mode, double cval, std::vector<double>& out) {
  const auto n = static_cast<std::int64_t>(x.size());
  out.resize(static_cast<std::size_t>(n + 2 * r));
  for (std::int64_t j = -r; j < n + r; ++j) {
    double v;
    if (j >= 0 && j < n)
      v = x[static_cast<std::size_t>(j)];
    else if (mode == Boundary::constant)
      v = cval;
    else
      v = x[static_cast<std::size_t>(map_index(j, n, mode))];
    out[static_cast<std::size_t>(j + r)] = v;
  }
}

/// SciPy `correlate1d` of x with a symmetric kernel w[0..r] (w[0] the centre), in its summation
/// order: x0*w0, then the pairs from the outermost inwards.
inline void correlate_symmetric(std::span<const double> x, std::span<const double> w, Boundary mode, double cval,
                                std::span<double> y) {
  const auto r = static_cast<std::int64_t>(w.size()) - 1;
  thread_local std::vector<double> ext;
  extend(x, r, mode, cval, ext);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double* c = ext.data() + i + static_cast<std::size_t>(r);
    double t = c[0] * w[0];
    for (std::int64_t j = r; j >= 1; --j) t += (c[-j] + c[j]) * w[static_cast<std::size_t>(j)];
    y[i] = t;
  }
}
}  // namespace detail

/// Gaussian smoothing, equal to SciPy `gaussian_filter1d(x, sigma, mode=..., truncate=...)`:
/// radius int(truncate * sigma + 0.5), weights exp(-i^2 / (2 sigma^2)) normalised by their NumPy
/// sum. Defaults are the paper's (Appendix B: sigma 14 frames) and the reference's (truncate 3,
/// reflect). Thread-safe; O(N * radius).
class Gaussian {
 public:
  struct Options {
    double sigma = 14.0;                    ///< standard deviation (samples), > 0
    double truncate = 3.0;                  ///< radius = int(truncate * sigma + 0.5) (sigmas), >= 0
    Boundary boundary = Boundary::reflect;  ///< reflect, mirror, nearest or constant
    double cval = 0.0;                      ///< value beyond the ends for Boundary::constant
  };
  /// @throws Error naming the option for sigma <= 0, a negative truncate or Boundary::interp.
  static void validate(const Options& o) {
    if (!(o.sigma > 0) || !std::isfinite(o.sigma))
      throw make_error({"", 0, "sigma"}, "must be > 0", value_text(o.sigma));
    if (!(o.truncate >= 0) || !std::isfinite(o.truncate))
      throw make_error({"", 0, "truncate"}, "must be >= 0", value_text(o.truncate));
    if (!(o.truncate * o.sigma <= 1e6))
      throw make_error({"", 0, "sigma"}, "radius truncate * sigma must be <= 1e6 samples", value_text(o.sigma));
    if (o.boundary == Boundary::interp)
      throw make_error({"", 0, "boundary"}, "interp is for Savitzky-Golay only", "interp");
  }
  Gaussian() : Gaussian(Options{}) {}
  explicit Gaussian(const Options& o) : opt_(o) {
    validate(o);
    const auto r = static_cast<std::int64_t>(o.truncate * o.sigma + 0.5);
    std::vector<double> full(static_cast<std::size_t>(2 * r + 1));
    const double s2 = o.sigma * o.sigma;
    for (std::int64_t i = -r; i <= r; ++i)
      full[static_cast<std::size_t>(i + r)] = std::exp(-0.5 / s2 * static_cast<double>(i * i));
    const double sum = detail::numpy_sum(full.data(), full.size());
    half_.resize(static_cast<std::size_t>(r + 1));
    for (std::int64_t i = 0; i <= r; ++i)
      half_[static_cast<std::size_t>(i)] = full[static_cast<std::size_t>(i + r)] / sum;
  }
  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  [[nodiscard]] std::int64_t radius() const noexcept { return static_cast<std::int64_t>(half_.size()) - 1; }
  /// Smooths x into y (same size). Precondition: y.size() == x.size(), no aliasing.
  void operator()(std::span<const double> x, std::span<double> y) const {
    GEOTRACK_ASSERT(x.size() == y.size(), "output size must equal input size");
    if (x.empty()) return;
    detail::correlate_symmetric(x, half_, opt_.boundary, opt_.cval, y);
  }

 private:
  Options opt_;
  std::vector<double> half_;  // w[0] centre .. w[r]
};

/// Savitzky-Golay smoothing, equal to SciPy `savgol_filter(x, window, order, mode=...)` for
/// mode nearest (the default here, as in the reference) and interp (SciPy's default). With interp
/// and a signal shorter than the window (where SciPy raises) it falls back to nearest.
class SavitzkyGolay {
 public:
  struct Options {
    int window = 15;                        ///< odd window length (samples), > order
    int order = 2;                          ///< polynomial order, >= 0
    Boundary boundary = Boundary::nearest;  ///< nearest, interp, reflect, mirror or constant
    double cval = 0.0;                      ///< value beyond the ends for Boundary::constant
  };
  /// @throws Error for an even or non-positive window, order < 0 or order >= window.
  static void validate(const Options& o) {
    if (o.window < 1 || o.window % 2 == 0 || o.window > 1001)
      throw make_error({"", 0, "window"}, "must be odd and in [1, 1001]", value_text(o.window));
    if (o.order < 0 || o.order >= o.window)
      throw make_error({"", 0, "order"}, "must be >= 0 and < window", value_text(o.order));
  }
  // Constructor templates with an unused parameter: the dynamic-size QR below is instantiated
  // only where a SavitzkyGolay is built (docs/architecture.md, "Compile cost").
  template <class = void>
  SavitzkyGolay() : SavitzkyGolay(Options{}) {}
  template <class = void>
  explicit SavitzkyGolay(const Options& o) : opt_(o) {
    validate(o);
    const int h = o.window / 2;
    // Least-squares fit of a degree-`order` polynomial on t = -h..h, evaluated at 0: the first
    // row of the pseudo-inverse of the Vandermonde matrix.
    Eigen::MatrixXd v(o.window, o.order + 1);
    for (int i = 0; i < o.window; ++i)
      for (int k = 0; k <= o.order; ++k) v(i, k) = std::pow(static_cast<double>(i - h), k);
    const Eigen::MatrixXd pinv = v.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(o.window, o.window));
    coeffs_.resize(static_cast<std::size_t>(o.window));
    for (int i = 0; i < o.window; ++i) coeffs_[static_cast<std::size_t>(i)] = pinv(0, i);
    // Edge evaluation matrix for interp: fitted values at every window position.
    edge_ = v * pinv;
  }
  [[nodiscard]] const Options& options() const noexcept { return opt_; }
  /// Smooths x into y (same size). Precondition: y.size() == x.size(), no aliasing.
  void operator()(std::span<const double> x, std::span<double> y) const {
    GEOTRACK_ASSERT(x.size() == y.size(), "output size must equal input size");
    if (x.empty()) return;
    const auto n = static_cast<std::int64_t>(x.size());
    const std::int64_t h = opt_.window / 2;
    const bool interp = opt_.boundary == Boundary::interp && n >= opt_.window;
    const Boundary mode =
        opt_.boundary == Boundary::interp ? (interp ? Boundary::constant : Boundary::nearest) : opt_.boundary;
    thread_local std::vector<double> ext;
    detail::extend(x, h, mode, interp ? 0.0 : opt_.cval, ext);
    for (std::int64_t i = 0; i < n; ++i) {
      double t = 0.0;
      for (std::int64_t j = 0; j < opt_.window; ++j)
        t += ext[static_cast<std::size_t>(i + j)] * coeffs_[static_cast<std::size_t>(j)];
      y[static_cast<std::size_t>(i)] = t;
    }
    if (!interp) return;
    const auto w = static_cast<std::int64_t>(opt_.window);
    for (std::int64_t i = 0; i < h; ++i) {  // first window positions 0..h-1, last n-h..n-1
      double lo = 0.0, hi = 0.0;
      for (std::int64_t j = 0; j < w; ++j) {
        lo += edge_(i, j) * x[static_cast<std::size_t>(j)];
        hi += edge_(w - h + i, j) * x[static_cast<std::size_t>(n - w + j)];
      }
      y[static_cast<std::size_t>(i)] = lo;
      y[static_cast<std::size_t>(n - h + i)] = hi;
    }
  }

 private:
  Options opt_;
  std::vector<double> coeffs_;
  Eigen::MatrixXd edge_;
};

}  // namespace geotrack::traffic::smoothing
