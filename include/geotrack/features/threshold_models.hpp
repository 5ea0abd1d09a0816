// SPDX-License-Identifier: MIT
/// @file The reference's linear threshold models for detectors without a feature-count parameter
/// (BRISK, KAZE, AKAZE): threshold = b + m * K (stabilo's fitted table).
#pragma once

#include <string_view>

namespace geotrack::features {

/// Detectors that have a threshold model.
enum class ThresholdDetector { brisk, kaze, akaze };

/// Coefficients of one row of the table: threshold = b + m * K, K = wanted feature count.
struct ThresholdModel {
  double m = 0;
  double b = 0;
  [[nodiscard]] constexpr double operator()(double k) const noexcept { return b + m * k; }
};

/// The row for a detector, with exclusion masks on/off and CLAHE on/off (the reference fitted a
/// separate model for each, because masks and CLAHE change how many keypoints a threshold yields).
[[nodiscard]] constexpr ThresholdModel threshold_model(ThresholdDetector d, bool mask, bool clahe) noexcept {
  // Index: mask * 2 + clahe, rows in the order of the reference table.
  constexpr ThresholdModel akaze[4] = {{-1.238671541205360271e-06, 1.399651010429193293e-02},
                                       {-1.433874243028384286e-06, 1.797921843899690300e-02},
                                       {-1.007223706389076417e-06, 1.163307906351335880e-02},
                                       {-1.420484216983836093e-06, 1.574875889009140148e-02}};
  constexpr ThresholdModel brisk[4] = {{-5.697760528375401222e-03, 1.362927870041904157e+02},
                                       {-6.082518482010841263e-03, 1.538229586731700920e+02},
                                       {-5.026162052230478440e-03, 1.261693929838898498e+02},
                                       {-5.684927998372675539e-03, 1.451210374444453635e+02}};
  constexpr ThresholdModel kaze[4] = {{-1.342082518515861633e-06, 1.445548677509021600e-02},
                                      {-1.471458874258221078e-06, 1.783699945834927095e-02},
                                      {-9.680610223378339583e-07, 1.147348454716152349e-02},
                                      {-1.350186975845170620e-06, 1.509247010983386615e-02}};
  const int i = (mask ? 2 : 0) + (clahe ? 1 : 0);
  switch (d) {
    case ThresholdDetector::brisk:
      return brisk[i];
    case ThresholdDetector::kaze:
      return kaze[i];
    case ThresholdDetector::akaze:
      return akaze[i];
  }
  return {};
}

/// Thresholds used when no model applies (OpenCV-like defaults of the reference).
inline constexpr double kBriskDefaultThreshold = 130;
inline constexpr double kKazeDefaultThreshold = 0.01;
inline constexpr double kAkazeDefaultThreshold = 0.01;

}  // namespace geotrack::features
