// SPDX-License-Identifier: MIT
/// @file Options of the Registrar, with the paper's defaults (§3.4.2; stabilo).
#pragma once

#include <cmath>
#include <string>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/matching/filters.hpp"

namespace geotrack::registration {

/// Registration settings independent of the three policies (the detector, matcher and robust
/// fitter carry their own options). Every default is the paper's optimum.
struct RegistrarOptions {
  int max_features = 2000;           ///< K, features per current frame, > 0
  double ref_multiplier = 2.0;       ///< K_ref = round(ref_multiplier * K) for the reference frame, > 0
  matching::FilterOptions filter{};  ///< ratio test, ratio 0.9
  double downsample = 0.5;           ///< resize ratio before detection, in (0, 1]
  bool use_masks = true;             ///< exclusion masks from the vehicle boxes
  double mask_margin = 0.15;         ///< relative box enlargement for the masks, >= 0
  bool clahe = false;                ///< CLAHE on the full-resolution grey image
  double clahe_clip_limit = 1.0;     ///< CLAHE clip limit, > 0
  int clahe_tile = 8;                ///< CLAHE tiles per side, > 0
  bool benchmark_mode = false;       ///< failure -> identity (else last good, else unchanged)
  bool allow_size_mismatch = false;  ///< register frames of another size than the reference
  int warn_good_matches = 20;        ///< report a warning below this many good matches
  int warn_inliers = 10;             ///< report a warning below this many inliers

  /// K_ref = round(ref_multiplier * K), half to even like Python's round().
  [[nodiscard]] int reference_features() const noexcept {
    return static_cast<int>(round_half_even(ref_multiplier * max_features));
  }
};

/// @throws Error naming the field and value of the first invalid option.
inline void validate(const RegistrarOptions& o) {
  const auto bad = [](const char* field, const char* what, double v) {
    throw make_error({"", 0, field}, what, value_text(v));
  };
  if (o.max_features <= 0) bad("max_features", "must be > 0", o.max_features);
  if (!(o.ref_multiplier > 0) || o.reference_features() <= 0)
    bad("ref_multiplier", "must give K_ref >= 1", o.ref_multiplier);
  matching::validate(o.filter);
  if (!(o.downsample > 0 && o.downsample <= 1)) bad("downsample", "must be in (0, 1]", o.downsample);
  if (!(o.mask_margin >= 0) || !std::isfinite(o.mask_margin))
    bad("mask_margin", "must be finite and >= 0", o.mask_margin);
  if (!(o.clahe_clip_limit > 0)) bad("clahe_clip_limit", "must be > 0", o.clahe_clip_limit);
  if (o.clahe_tile <= 0) bad("clahe_tile", "must be > 0", o.clahe_tile);
}

}  // namespace geotrack::registration
