// SPDX-License-Identifier: MIT
/// @file The command-line edge of `geotrack register`: its CLI11 options (names, help, defaults,
/// checks) and the registration configuration they give; the configuration files, box files and
/// the JSON report are the application layer's (geotrack/app/register.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "command.hpp"
#include "geotrack/app/register.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/registration/config.hpp"

namespace geotrack::cli {

/// The registration options of `geotrack register` (defaults: the paper's, RegistrationConfig).
struct RegisterOptions {
  std::string box_format = "auto", config;
  std::string detector = "orb", matcher = "bf", filter = "ratio", model = "projective", estimator = "opencv";
  double ratio = 0.9, downsample = 0.5, ref_multiplier = 2.0, threshold = 2.0, confidence = 0.999999;
  int max_features = 2000, method = 38, max_iters = 5000;
  bool clahe = false, no_mask = false, benchmark_mode = false;
  /// `geotrack register --fast`: registration::apply_fast_registration after the --config file,
  /// before the other options (which win); the program adds the flag (the Python module has its own).
  bool fast = false;
};

/// Adds the registration options (everything but the images, the box files and --json) to `cmd`.
inline void add_register_options(CLI::App* cmd, RegisterOptions& a) {
  cmd->add_option("--box-format", a.box_format,
                  "Box file format: yolo (class xc yc w h, normalised), pixel (xc yc w h, px) or auto "
                  "(.txt = yolo, .csv/.boxes/.pix = pixel); default auto")
      ->check(CLI::IsMember({"auto", "yolo", "pixel"}));
  cmd->add_option("--config", a.config,
                  "YAML or JSON mapping of registration keys (detector, matcher, filter, ratio, "
                  "method, threshold, max_features, downsample, ref_multiplier, clahe, mask, ...), "
                  "or a whole pipeline configuration (its stabilo section); default: none");
  cmd->add_option("--detector", a.detector, "Feature detector: orb, sift, rsift, brisk, kaze, akaze; default orb")
      ->check(CLI::IsMember({"orb", "sift", "rsift", "rootsift", "brisk", "kaze", "akaze"}));
  cmd->add_option("--matcher", a.matcher,
                  "Descriptor matcher: bf, flann or simd (geotrack's exact SIMD Hamming or L2 k-NN, the "
                  "same matches as bf); default bf")
      ->check(CLI::IsMember({"bf", "flann", "simd"}));
  cmd->add_option("--estimator", a.estimator,
                  "Robust fitter: opencv (cv::findHomography with --method) or geotrack (own MAGSAC++); "
                  "default opencv")
      ->check(CLI::IsMember({"opencv", "geotrack"}));
  cmd->add_option("--filter", a.filter, "Match filter: ratio, none (cross-checked) or distance; default ratio")
      ->check(CLI::IsMember({"ratio", "none", "distance"}));
  cmd->add_option("--ratio", a.ratio, "Ratio test ratio / distance fraction, in (0, 1] (unitless); default 0.9");
  cmd->add_option("--downsample", a.downsample, "Resize ratio before detection, in (0, 1] (unitless); default 0.5");
  cmd->add_option("--max-features", a.max_features, "Features per current frame K (count); default 2000");
  cmd->add_option("--ref-multiplier", a.ref_multiplier,
                  "Reference features K_ref = round(M * K) (unitless); default 2.0");
  cmd->add_flag("--clahe", a.clahe, "CLAHE (clip 1.0, 8x8 tiles) on the grey image; default off");
  cmd->add_flag("--no-mask", a.no_mask, "Do not mask the vehicle boxes out; default: masks on, margin 0.15");
  cmd->add_option("--model", a.model, "Model: projective, affine (6 DoF) or similarity (4 DoF); default projective")
      ->check(CLI::IsMember({"projective", "affine", "similarity"}));
  cmd->add_option("--method", a.method,
                  "OpenCV robust method code: 4 LMEDS, 8 RANSAC, 16 RHO, 32 USAC_DEFAULT, 33 USAC_PARALLEL, 35 "
                  "USAC_FAST, 36 USAC_ACCURATE, 37 USAC_PROSAC, 38 USAC_MAGSAC; default 38");
  cmd->add_option("--threshold", a.threshold, "Reprojection threshold (px); default 2.0");
  cmd->add_option("--max-iters", a.max_iters, "Robust fit iterations (count); default 5000");
  cmd->add_option("--confidence", a.confidence, "Robust fit confidence, in (0, 1); default 0.999999");
  cmd->add_flag("--benchmark-mode", a.benchmark_mode, "On failure report the identity; default off");
}

/// The registration configuration of parsed register options: `base` (defaults, or a
/// configuration applied by the caller), then the --config file, then --fast, then every option given on
/// `cmd` (an option left at its default does not override the file).
/// @throws Error for a bad value (naming the key).
[[nodiscard]] inline registration::RegistrationConfig registration_config(const RegisterOptions& a, const CLI::App* cmd,
                                                                          registration::RegistrationConfig c = {}) {
  if (!a.config.empty()) apply_registration_config_file(c, a.config);
  if (a.fast) registration::apply_fast_registration(c);
  const auto given = [&](const char* name) { return cmd->count(name) > 0; };
  const auto set = [&](const char* opt, const char* key, const std::string& v) {
    if (given(opt)) registration::set_config_value(c, key, v, {"", 0, ""});
  };
  set("--detector", "detector", a.detector);
  set("--matcher", "matcher", a.matcher);
  set("--estimator", "estimator", a.estimator);
  set("--filter", "filter", a.filter);
  set("--model", "model", a.model);
  set("--ratio", "ratio", format_g(a.ratio, 17));
  set("--downsample", "downsample", format_g(a.downsample, 17));
  set("--max-features", "max_features", std::to_string(a.max_features));
  set("--ref-multiplier", "ref_multiplier", format_g(a.ref_multiplier, 17));
  set("--method", "method", std::to_string(a.method));
  set("--threshold", "threshold", format_g(a.threshold, 17));
  set("--max-iters", "max_iters", std::to_string(a.max_iters));
  set("--confidence", "confidence", format_g(a.confidence, 17));
  if (a.clahe) c.clahe = true;
  if (a.no_mask) c.mask = false;
  if (a.benchmark_mode) c.benchmark_mode = true;
  return c;
}

/// The box format of parsed register options.
[[nodiscard]] inline BoxFormat box_format(const RegisterOptions& a) { return parse_box_format(a.box_format); }

}  // namespace geotrack::cli
