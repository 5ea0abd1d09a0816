// SPDX-License-Identifier: MIT
/// @file The FLANN matcher policy: an LSH index for binary descriptors (table_number 6, key_size
/// 12, multi_probe_level 1) and FLANN's linear (exact) index for float descriptors, checks = 100
/// (what the reference's `algorithm = 0` selects; stabilo).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include <cstdint>
#include <optional>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/features/types.hpp"
#include "geotrack/matching/concepts.hpp"
#include "geotrack/matching/detail/convert.hpp"

namespace geotrack::matching {

/// Approximate (binary, LSH) or exact (float, linear index) k-NN through cv::FlannBasedMatcher.
/// LSH may return fewer than two neighbours for a query (then `second == -1`).
/// Thread safety: one object per thread.
struct FlannMatcher {
  struct Options {
    int lsh_table_number = 6;       ///< LSH hash tables (binary descriptors)
    int lsh_key_size = 12;          ///< LSH key size, bits (binary descriptors)
    int lsh_multi_probe_level = 1;  ///< LSH multi-probe level (binary descriptors)
    int checks = 100;               ///< FLANN search checks
    /// LSH tables are drawn from OpenCV's per-thread RNG (cv::theRNG). A seed makes every
    /// knn2 call reproducible (the thread's RNG is restored afterwards); nullopt uses the
    /// thread's RNG stream as it is (the reference's behaviour after cv::setRNGSeed).
    std::optional<std::uint64_t> lsh_seed = 0;
  };
  /// @throws Error for a non-positive table number, key size or check count.
  FlannMatcher() : FlannMatcher(Options{}) {}
  explicit FlannMatcher(Options o) : options_(o) { validate(o); }
  static void validate(const Options& o) {
    if (o.lsh_table_number <= 0)
      throw make_error({"", 0, "lsh_table_number"}, "must be > 0", value_text(o.lsh_table_number));
    if (o.lsh_key_size <= 0 || o.lsh_key_size > 32)
      throw make_error({"", 0, "lsh_key_size"}, "must be in [1, 32]", value_text(o.lsh_key_size));
    if (o.lsh_multi_probe_level < 0)
      throw make_error({"", 0, "lsh_multi_probe_level"}, "must be >= 0", value_text(o.lsh_multi_probe_level));
    if (o.checks <= 0) throw make_error({"", 0, "checks"}, "must be > 0", value_text(o.checks));
  }

  [[nodiscard]] KnnMatches knn2(const features::Features& query, const features::Features& train) const {
    const int nq = query.descriptors.rows;
    if (nq == 0) return {};
    if (train.descriptors.empty()) return detail::to_knn2({}, nq);
    cv::Ptr<cv::flann::IndexParams> index;
    if (query.kind == features::DescriptorKind::binary)
      index = cv::makePtr<cv::flann::LshIndexParams>(options_.lsh_table_number, options_.lsh_key_size,
                                                     options_.lsh_multi_probe_level);
    else
      index = cv::makePtr<cv::flann::LinearIndexParams>();
    cv::FlannBasedMatcher fm(index, cv::makePtr<cv::flann::SearchParams>(options_.checks));
    std::vector<std::vector<cv::DMatch>> knn;
    cv::Mat q = query.descriptors, t = train.descriptors;
    if (options_.lsh_seed && query.kind == features::DescriptorKind::binary) {
      const cv::RNG saved = cv::theRNG();
      cv::theRNG() = cv::RNG(*options_.lsh_seed);
      try {
        fm.knnMatch(q, t, knn, 2);
      } catch (...) {
        cv::theRNG() = saved;
        throw;
      }
      cv::theRNG() = saved;
    } else {
      fm.knnMatch(q, t, knn, 2);
    }
    return detail::to_knn2(knn, nq);
  }
  [[nodiscard]] const Options& options() const noexcept { return options_; }

 private:
  Options options_;
};

}  // namespace geotrack::matching
