// SPDX-License-Identifier: MIT
/// @file Image-based georegistration (paper §3.5.2; geo-trax's master frames): register a frame to another image of the
/// same place - a reference frame to its master frame, a master frame to the orthophoto cut-out - with the paper's
/// settings: RootSIFT with up to 250 000 features, brute force, ratio 0.55, MAGSAC++ at 3 px, 10 000 iterations,
/// confidence 0.999999, no masks, no downscaling, no CLAHE; the source (current) image is the
/// query; while the registration fails and the budget is above 10 000 features, the budget is
/// halved and the registration retried; fewer than 50 inliers is a warning.
///
/// Beyond the reference (options, off by default unless stated):
/// - `min_inliers` (default 20): a fit with fewer inliers is `no_consensus` (the reference only
///   warns), so two unrelated images never give a silently wrong homography;
/// - `tile_px` > 0: features are detected per tile (with overlap) and the strongest kept, which
///   bounds memory on very large cut-outs (OpenCV's SIFT doubles the image first: an 8 000 x 8 000
///   cut-out needs > 10 GiB untiled).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/memory.hpp"
#include "geotrack/features/concepts.hpp"
#include "geotrack/features/opencv_detectors.hpp"
#include "geotrack/io/homography_cache.hpp"
#include "geotrack/matching/brute_force.hpp"
#include "geotrack/matching/concepts.hpp"
#include "geotrack/matching/filters.hpp"
#include "geotrack/robust/opencv_fitter.hpp"
#include "geotrack/robust/types.hpp"

namespace geotrack::registration {

struct GeoregistrationOptions {
  int max_features = 250000;  ///< initial feature budget per image (> 0)
  int min_features = 10000;   ///< no retry once the budget is at or below this
  double ratio = 0.55;        ///< strict ratio test, (0, 1]
  robust::OpenCvFitter::Options fitter{.model = robust::ModelKind::projective,
                                       .method = robust::method::kUsacMagsac,
                                       .threshold_px = 3.0,
                                       .confidence = 0.999999,
                                       .max_iterations = 10000};
  int warn_inliers = 50;     ///< warn below this many inliers
  int min_inliers = 20;      ///< fewer inliers -> no_consensus (0 = the reference: accept any model)
  int tile_px = 0;           ///< > 0: detect in tiles of this side (px) with `tile_overlap_px` overlap
  int tile_overlap_px = 64;  ///< tile overlap (px)
};

/// @throws Error naming the field and value.
inline void validate(const GeoregistrationOptions& o) {
  auto bad = [](const char* f, const std::string& what, double v) {
    throw make_error({"", 0, f}, what, value_text(v));
  };
  if (o.max_features <= 0) bad("max_features", "must be > 0", o.max_features);
  if (o.min_features <= 0) bad("min_features", "must be > 0", o.min_features);
  if (!(o.ratio > 0 && o.ratio <= 1)) bad("ratio", "must be in (0, 1]", o.ratio);
  if (o.min_inliers < 0) bad("min_inliers", "must be >= 0", o.min_inliers);
  if (o.tile_px < 0 || (o.tile_px > 0 && o.tile_px <= 2 * o.tile_overlap_px))
    bad("tile_px", "must be 0 or > 2 * tile_overlap_px", o.tile_px);
  robust::OpenCvFitter::validate(o.fitter);
}

struct [[nodiscard]] GeoregistrationReport {
  Status status = Status::failed;  ///< ok, too_few_features, too_few_matches, no_consensus, degenerate, failed
  Homography dst_from_src = Homography::Identity();  ///< maps source pixels to destination pixels (identity unless ok)
  std::size_t keypoints_src = 0, keypoints_dst = 0, good_matches = 0, inliers = 0;
  int attempts = 0;                                              ///< registrations tried (budget halvings + 1)
  int features_used = 0;                                         ///< the budget of the last attempt
  bool warn_few_inliers = false;                                 ///< inliers < warn_inliers
  double detect_ms = 0, match_ms = 0, fit_ms = 0, total_ms = 0;  ///< last attempt's steps; total over all attempts
  double peak_rss_mib = -1;  ///< peak resident memory during the call (MiB; -1 = unknown)
  [[nodiscard]] bool ok() const noexcept { return status == Status::ok; }
};

namespace detail {

/// Features detected per tile and merged: keypoints shifted to image coordinates, those in a
/// tile's overlap margin (except at the image border) dropped to avoid duplicates, then the
/// strongest `k` kept.
template <features::FeatureDetector F>
features::Features detect_tiled(F& det, const cv::Mat& grey, int k, int tile, int overlap) {
  features::Features all;
  all.kind = det.kind();
  std::vector<cv::Mat> descs;
  for (int y0 = 0; y0 < grey.rows; y0 += tile - 2 * overlap) {
    for (int x0 = 0; x0 < grey.cols; x0 += tile - 2 * overlap) {
      const cv::Rect r(x0, y0, std::min(tile, grey.cols - x0), std::min(tile, grey.rows - y0));
      // Each tile gets a share of the budget proportional to its area (plus slack).
      const double share = static_cast<double>(r.area()) / static_cast<double>(grey.total());
      const int kt = std::max(16, static_cast<int>(1.5 * share * k));
      features::Features f = det.detect_and_compute(grey(r), cv::Mat(), kt);
      for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
        cv::KeyPoint kp = f.keypoints[i];
        const bool inner_x =
            (x0 == 0 || kp.pt.x >= overlap) && (r.x + r.width == grey.cols || kp.pt.x < r.width - overlap);
        const bool inner_y =
            (y0 == 0 || kp.pt.y >= overlap) && (r.y + r.height == grey.rows || kp.pt.y < r.height - overlap);
        if (!inner_x || !inner_y) continue;
        kp.pt.x += static_cast<float>(x0), kp.pt.y += static_cast<float>(y0);
        all.keypoints.push_back(kp);
        descs.push_back(f.descriptors.row(static_cast<int>(i)));
      }
      if (x0 + tile >= grey.cols) break;
    }
    if (y0 + tile >= grey.rows) break;
  }
  std::vector<std::size_t> order(all.keypoints.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return all.keypoints[a].response > all.keypoints[b].response; });
  if (order.size() > static_cast<std::size_t>(k)) order.resize(static_cast<std::size_t>(k));
  features::Features out;
  out.kind = all.kind;
  for (std::size_t i : order) {
    out.keypoints.push_back(all.keypoints[i]);
    out.descriptors.push_back(descs[i]);
  }
  return out;
}

}  // namespace detail

/// Registers a source image to a destination image (both BGR or grey, any sizes).
/// @tparam F feature detector (RootSIFT by default), M matcher, R robust fitter.
/// Thread safety: one object per thread.
template <features::FeatureDetector F = features::RootSift, matching::DescriptorMatcher M = matching::BruteForceMatcher,
          robust::RobustFitter R = robust::OpenCvFitter>
class Georegistrar {
 public:
  using Options = GeoregistrationOptions;

  /// The fitter is built from `options.fitter` when R is the OpenCV adaptor.
  explicit Georegistrar(Options options = {}, F detector = F(),
                        M matcher = M()) requires std::same_as<R, robust::OpenCvFitter>
      : options_(std::move(options)),
        detector_(std::move(detector)),
        matcher_(std::move(matcher)),
        fitter_(options_.fitter) {
    validate(options_);
  }
  Georegistrar(Options options, F detector, M matcher, R fitter)
      : options_(std::move(options)),
        detector_(std::move(detector)),
        matcher_(std::move(matcher)),
        fitter_(std::move(fitter)) {
    validate(options_);
  }

  /// @throws Error for images that are not 8-bit 1/3/4-channel.
  GeoregistrationReport register_pair(const cv::Mat& src, const cv::Mat& dst) {
    const auto t0 = std::chrono::steady_clock::now();
    GeoregistrationReport rep;
    reset_peak_rss();
    if (src.empty() || dst.empty()) {
      rep.status = Status::empty_input;
      return rep;
    }
    const cv::Mat gs = grey(src), gd = grey(dst);
    for (int k = options_.max_features;; k /= 2) {
      ++rep.attempts;
      rep.features_used = k;
      try {
        attempt(gs, gd, k, rep);
      } catch (const cv::Exception&) {
        rep.status = Status::failed;  // e.g. out of memory at this budget: retry smaller
      }
      if (rep.ok() || k <= options_.min_features) break;
    }
    rep.total_ms = ms_since(t0);
    rep.peak_rss_mib = peak_rss_mib();
    return rep;
  }

  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  static double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  }
  static cv::Mat grey(const cv::Mat& m) {
    if (m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3 && m.channels() != 4))
      throw make_error({"", 0, "image"}, "georegistration needs an 8-bit image with 1, 3 or 4 channels",
                       value_text(m.type()));
    if (m.channels() == 1) return m;
    cv::Mat g;
    cv::cvtColor(m, g, m.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    return g;
  }
  features::Features detect(const cv::Mat& g, int k) {
    if (options_.tile_px > 0 && (g.cols > options_.tile_px || g.rows > options_.tile_px))
      return detail::detect_tiled(detector_, g, k, options_.tile_px, options_.tile_overlap_px);
    return detector_.detect_and_compute(g, cv::Mat(), k);
  }
  void attempt(const cv::Mat& gs, const cv::Mat& gd, int k, GeoregistrationReport& rep) {
    auto t = std::chrono::steady_clock::now();
    const features::Features fs = detect(gs, k), fd = detect(gd, k);
    rep.detect_ms = ms_since(t);
    rep.keypoints_src = fs.size(), rep.keypoints_dst = fd.size();
    rep.good_matches = rep.inliers = 0;
    rep.match_ms = rep.fit_ms = 0;
    rep.dst_from_src = Homography::Identity();
    if (fs.empty() || fd.empty()) {
      rep.status = Status::too_few_features;
      return;
    }
    t = std::chrono::steady_clock::now();
    const matching::Matches m = matching::ratio_filter(matcher_.knn2(fs, fd), options_.ratio);  // source = query
    rep.match_ms = ms_since(t);
    rep.good_matches = m.size();
    std::vector<robust::Correspondence> c(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) {
      const cv::Point2f s = fs.keypoints[static_cast<std::size_t>(m[i].query)].pt;
      const cv::Point2f d = fd.keypoints[static_cast<std::size_t>(m[i].train)].pt;
      c[i] = {Vec2(s.x, s.y), Vec2(d.x, d.y)};
    }
    const robust::Report fit = fitter_.fit(std::span<const robust::Correspondence>(c));
    rep.fit_ms = fit.fit_ms;
    rep.inliers = fit.num_inliers;
    rep.warn_few_inliers = rep.inliers < static_cast<std::size_t>(std::max(0, options_.warn_inliers));
    rep.status = fit.status;
    if (fit.ok() && rep.inliers < static_cast<std::size_t>(options_.min_inliers)) rep.status = Status::no_consensus;
    if (rep.ok()) rep.dst_from_src = fit.model;
  }

  Options options_;
  [[no_unique_address]] F detector_;
  [[no_unique_address]] M matcher_;
  [[no_unique_address]] R fitter_;
};

/// A georegistration read from or written to a cache file.
struct CachedGeoregistration {
  GeoregistrationReport report;  ///< the fresh report, or (from cache) status ok and the matrix only
  bool from_cache = false;
};

/// Registers the image files `src` -> `dst`, reusing `cache` when its MD5 key matches the two
/// files' bytes; a successful fresh registration is written to the cache (atomically).
/// @throws Error when an image cannot be read or the cache file is malformed.
template <class G>
CachedGeoregistration georegister_cached(G& registrar, const std::filesystem::path& src,
                                         const std::filesystem::path& dst, const std::filesystem::path& cache) {
  const std::string key = io::image_pair_key(src, dst);
  if (const auto c = io::read_homography_cache(cache); c && c->key == key) {
    CachedGeoregistration out;
    out.report.status = Status::ok;
    out.report.dst_from_src = c->matrix;
    out.from_cache = true;
    return out;
  }
  const cv::Mat a = cv::imread(src.string(), cv::IMREAD_COLOR), b = cv::imread(dst.string(), cv::IMREAD_COLOR);
  if (a.empty()) throw make_error({src.string()}, "cannot read image");
  if (b.empty()) throw make_error({dst.string()}, "cannot read image");
  CachedGeoregistration out{registrar.register_pair(a, b), false};
  if (out.report.ok()) {
    char stats[200];
    std::snprintf(stats, sizeof stats,
                  "inliers=%zu good_matches=%zu keypoints_src=%zu keypoints_dst=%zu features=%d ms=%.0f",
                  out.report.inliers, out.report.good_matches, out.report.keypoints_src, out.report.keypoints_dst,
                  out.report.features_used, out.report.total_ms);
    io::write_homography_cache(cache, {out.report.dst_from_src, key, stats});
  }
  return out;
}

}  // namespace geotrack::registration
