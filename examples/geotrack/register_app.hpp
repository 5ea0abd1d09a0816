// SPDX-License-Identifier: MIT
/// @file The logic of `geotrack register`, shared by the program and the Python module
/// (`geotrack.register`, `geotrack.Registrar`): its options (names, defaults, checks), the
/// registration-key configuration (a YAML/JSON file or an in-memory mapping), box files, and the
/// JSON report of one registration.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/numeric.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/registration/make_registrar.hpp"
#include "geotrack/registration/config.hpp"
#include "geotrack/registration/report.hpp"
#include "command.hpp"
#include "geotrack/app/config.hpp"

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

/// Applies a mapping of registration keys (registration::set_config_value's keys, the
/// reference's `stabilo` names included) or, when it has a pipeline section (`stabilo`,
/// `extraction`, ...), a whole pipeline configuration's `stabilo` section. `label` names the
/// source in errors (a file, or "<config dict>").
/// @throws Error naming the source, line and key.
inline void apply_registration_yaml(registration::RegistrationConfig& c, const YAML::Node& root,
                                    const std::string& label) {
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw make_error({label, 0, ""}, "the configuration must be a mapping of registration keys");
  static constexpr const char* kSections[] = {"processing", "output",      "extraction", "stabilo",
                                              "tracker",    "ultralytics", "georef",     "visualization",
                                              "input",      "batch",       "plotting"};
  for (const auto& kv : root)  // a key that is not a scalar made yaml-cpp throw (docs/security.md)
    if (!kv.first.IsScalar()) throw make_error({label, kv.first.Mark().line + 1, ""}, "a key must be a plain name");
  for (const auto& kv : root)
    for (const char* s : kSections)
      if (kv.first.as<std::string>() == s) {
        PipelineConfig p;
        p.stabilo = c;
        apply_yaml(p, root, label);
        c = p.stabilo;
        return;
      }
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (!kv.second.IsScalar()) throw make_error({label, kv.second.Mark().line + 1, key}, "expected a single value");
    registration::set_config_value(c, key, kv.second.Scalar(), {label, kv.second.Mark().line + 1, ""});
  }
}

/// apply_registration_yaml on a YAML or JSON file. @throws Error naming the file.
inline void apply_registration_config_file(registration::RegistrationConfig& c, const std::string& path) {
  if (!std::filesystem::exists(path)) throw make_error({path, 0, ""}, "configuration file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw make_error({path, e.mark.line + 1, ""}, std::string("cannot parse the configuration: ") + e.msg);
  }
  apply_registration_yaml(c, root, path);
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

/// make_registrar, with an error that names the configuration file when one was given.
[[nodiscard]] inline registration::AnyRegistrar make_registrar_for(const registration::RegistrationConfig& c,
                                                                   const std::string& config_label) {
  try {
    return registration::make_registrar(c);
  } catch (const Error& e) {
    if (config_label.empty()) throw;
    throw make_error({config_label, 0, ""},
                     std::string("invalid settings (from this file or the command line): ") + e.what());
  }
}

/// Reads an image as the program does (3-channel BGR). @throws Error naming the file.
[[nodiscard]] inline cv::Mat read_register_image(const std::string& path) {
  if (!std::filesystem::exists(path)) throw make_error({path, 0, ""}, "image file not found");
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) throw make_error({path, 0, ""}, "cannot decode the image");
  return img;
}

/// Reads a box file: YOLO labels (de-normalised by `size`) or pixel boxes; `format` auto tells
/// them apart by the extension. @throws Error naming the file.
[[nodiscard]] inline std::vector<Box> read_register_boxes(const std::string& path, const std::string& format,
                                                          const cv::Size& size) {
  if (path.empty()) return {};
  std::string f = format;
  if (f == "auto") {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".txt")
      f = "yolo";
    else if (ext == ".csv" || ext == ".boxes" || ext == ".pix")
      f = "pixel";
    else
      throw make_error(
          {path, 0, "box-format"},
          "cannot tell the box format from the extension (.txt = YOLO, .csv/.boxes/.pix = pixel): pass --box-format",
          ext);
  }
  if (f == "pixel") return io::read_pixel_boxes(path);
  std::vector<Box> out;
  for (const auto& d : io::read_yolo_labels(path, size.width, size.height)) out.push_back(d.box);
  return out;
}

/// The JSON report of `geotrack register --json`: H (row-major), status, fallback, counts and
/// milliseconds per step (`ref` is the reference's report, for its keypoints and time).
[[nodiscard]] inline nlohmann::ordered_json register_json(const registration::RegistrationReport& rep,
                                                          const registration::RegistrationReport& ref) {
  nlohmann::ordered_json j;
  std::vector<double> h;
  for (int i = 0; i < 9; ++i) h.push_back(rep.ref_from_cur(i / 3, i % 3));
  j["H"] = h;
  j["status"] = std::string(to_string(rep.status));
  j["fallback"] = std::string(registration::to_string(rep.fallback));
  j["keypoints_ref"] = ref.keypoints_ref;
  j["keypoints_cur"] = rep.keypoints_cur;
  j["good_matches"] = rep.good_matches;
  j["inliers"] = rep.inliers;
  j["ms"] = rep.ms.total_ms;
  for (const auto& f : registration::kStepFields) j["ms_steps"][f.name] = rep.ms.*f.ms;
  j["ms_steps"]["set_reference"] = ref.ms.total_ms;
  return j;
}

}  // namespace geotrack::cli
