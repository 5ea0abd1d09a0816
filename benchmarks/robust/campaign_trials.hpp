// SPDX-License-Identifier: MIT
/// @file Builds the registration campaign's trials once (the three Songdo scenes in sorted order,
/// paper defaults, seed 0, the campaign's distortions) and keeps each trial's correspondences and
/// true homography, so robust fitters can be compared on identical input.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "geotrack/campaign/distortion.hpp"
#include "geotrack/campaign/scenes.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/matching/binary_knn.hpp"
#include "geotrack/metrics/registration.hpp"
#include "geotrack/registration/registrar.hpp"

namespace geotrack::bench {

struct Trial {
  std::vector<robust::Correspondence> corr;  ///< src = distorted frame, dst = original scene
  Homography truth;                          ///< distorted_from_original
  int w = 0, h = 0;
};

/// Trials per scene: GEOTRACK_BENCH_TRIALS (default 100, the campaign's N).
inline int trials_per_scene() {
  if (const char* e = std::getenv("GEOTRACK_BENCH_TRIALS"); e && *e) return std::max(1, std::atoi(e));
  return 100;
}

/// The campaign's trials with the paper's registration defaults (matches are identical with the
/// exact SIMD matcher, which only makes the preparation faster). Empty when the data is absent.
/// Optional on-disk cache of the trials (GEOTRACK_BENCH_CACHE = a file path), to iterate quickly.
inline bool load_cache(const char* path, int n, std::vector<Trial>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  int stored = 0;
  std::size_t count = 0;
  f.read(reinterpret_cast<char*>(&stored), sizeof stored).read(reinterpret_cast<char*>(&count), sizeof count);
  if (!f || stored != n) return false;
  out.resize(count);
  for (auto& t : out) {
    std::size_t m = 0;
    f.read(reinterpret_cast<char*>(&m), sizeof m);
    t.corr.resize(m);
    f.read(reinterpret_cast<char*>(t.corr.data()), static_cast<std::streamsize>(m * sizeof(robust::Correspondence)));
    f.read(reinterpret_cast<char*>(t.truth.data()), sizeof(double) * 9);
    f.read(reinterpret_cast<char*>(&t.w), sizeof t.w).read(reinterpret_cast<char*>(&t.h), sizeof t.h);
  }
  return static_cast<bool>(f);
}
inline void save_cache(const char* path, int n, const std::vector<Trial>& v) {
  std::ofstream f(path, std::ios::binary);
  const std::size_t count = v.size();
  f.write(reinterpret_cast<const char*>(&n), sizeof n).write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const auto& t : v) {
    const std::size_t m = t.corr.size();
    f.write(reinterpret_cast<const char*>(&m), sizeof m);
    f.write(reinterpret_cast<const char*>(t.corr.data()),
            static_cast<std::streamsize>(m * sizeof(robust::Correspondence)));
    f.write(reinterpret_cast<const char*>(t.truth.data()), sizeof(double) * 9);
    f.write(reinterpret_cast<const char*>(&t.w), sizeof t.w).write(reinterpret_cast<const char*>(&t.h), sizeof t.h);
  }
}

inline const std::vector<Trial>& campaign_trials() {
  static const std::vector<Trial> trials = [] {
    std::vector<Trial> out;
    const char* cache = std::getenv("GEOTRACK_BENCH_CACHE");
    if (cache && *cache && load_cache(cache, trials_per_scene(), out)) return out;
    const auto dir = std::filesystem::path(GEOTRACK_DATA_DIR) / "songdo-scenes";
    if (!std::filesystem::exists(dir)) return out;
    const auto scenes = campaign::load_scenes(dir);
    Rng rng(0);
    const int n = trials_per_scene();
    registration::Registrar<features::Orb, matching::BinaryKnnMatcher, robust::OpenCvFitter> reg;
    for (const auto& s : scenes) {
      (void)reg.set_reference(s.image, s.boxes);
      for (int t = 0; t < n; ++t) {
        const auto d = campaign::draw_distortion(rng, s.image.cols, s.image.rows);
        Trial tr;
        tr.truth = campaign::true_homography(d, s.image.cols, s.image.rows);
        tr.w = s.image.cols;
        tr.h = s.image.rows;
        const cv::Mat img = campaign::distort_image(s.image, d);
        const auto boxes = campaign::warp_boxes(s.boxes, tr.truth, s.image.cols, s.image.rows);
        registration::RegistrationTrace trace;
        (void)reg.register_frame(img, boxes, &trace);
        tr.corr = std::move(trace.correspondences);
        out.push_back(std::move(tr));
      }
    }
    if (cache && *cache) save_cache(cache, n, out);
    return out;
  }();
  return trials;
}

/// Corner error of a fit; +inf for a failed fit (the campaign's identity fallback is worse).
inline double trial_error(const Trial& t, const robust::Report& r) {
  return r.ok() ? metrics::mean_corner_error(t.truth, r.model, t.w, t.h)
                : metrics::mean_corner_error(t.truth, Homography::Identity(), t.w, t.h);
}

}  // namespace geotrack::bench
