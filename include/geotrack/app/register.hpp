// SPDX-License-Identifier: MIT
/// @file Registering one image pair as a library call (paper §3.4): the registration-key
/// configuration (a YAML/JSON file or an in-memory mapping), box files (YOLO or pixel), the
/// registrar of a configuration, and the JSON report of one registration (`geotrack register
/// --json`, `geotrack.register`).
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "geotrack/app/config.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/registration/config.hpp"
#include "geotrack/registration/make_registrar.hpp"
#include "geotrack/registration/report.hpp"

namespace geotrack::app {

/// The format of a box file: `automatic` tells YOLO (`.txt`) from pixel boxes (`.csv`, `.boxes`,
/// `.pix`) by the extension.
enum class BoxFormat : std::uint8_t {
  automatic,  ///< by the extension
  yolo,       ///< YOLO labels: class xc yc w h, normalised to the image size
  pixel,      ///< pixel boxes: xc yc w h (px)
};

namespace detail {
inline constexpr const char* kBoxFormatNames[] = {"auto", "yolo", "pixel"};
}  // namespace detail

[[nodiscard]] constexpr std::string_view to_string(BoxFormat f) noexcept {
  return detail::kBoxFormatNames[static_cast<int>(f)];
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline BoxFormat parse_box_format(std::string_view s,
                                                const SourceLocation& where = {"", 0, "box_format"}) {
  return detail::parse_enum<BoxFormat>(detail::kBoxFormatNames, s, where, "expected auto, yolo or pixel");
}

/// Applies a mapping of registration keys (registration::set_config_value's keys, the
/// reference's `stabilo` names included) or, when it has a pipeline section (`stabilo`,
/// `extraction`, ...), a whole pipeline configuration's `stabilo` section. `label` names the
/// source in errors (a file, or "<config dict>").
/// @throws Error naming the source, line and key; `c` may be partly updated.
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

/// registration::make_registrar, with an error that names the configuration file when one was
/// given (`config_label`, '' = none). @throws Error naming the field and value.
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

/// Reads an image as `geotrack register` does (3-channel BGR). @throws Error naming the file.
[[nodiscard]] inline cv::Mat read_register_image(const std::string& path) {
  if (!std::filesystem::exists(path)) throw make_error({path, 0, ""}, "image file not found");
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) throw make_error({path, 0, ""}, "cannot decode the image");
  return img;
}

/// Reads a box file: YOLO labels (de-normalised by `size`, px) or pixel boxes; BoxFormat::automatic
/// tells them apart by the extension. An empty path gives no boxes.
/// @throws Error naming the file (and `box-format` when the extension says nothing).
[[nodiscard]] inline std::vector<Box> read_register_boxes(const std::string& path, BoxFormat format,
                                                          const cv::Size& size) {
  if (path.empty()) return {};
  if (format == BoxFormat::automatic) {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".txt")
      format = BoxFormat::yolo;
    else if (ext == ".csv" || ext == ".boxes" || ext == ".pix")
      format = BoxFormat::pixel;
    else
      throw make_error(
          {path, 0, "box-format"},
          "cannot tell the box format from the extension (.txt = YOLO, .csv/.boxes/.pix = pixel): pass --box-format",
          ext);
  }
  if (format == BoxFormat::pixel) return io::read_pixel_boxes(path);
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

}  // namespace geotrack::app
