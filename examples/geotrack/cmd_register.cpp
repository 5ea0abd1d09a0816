// SPDX-License-Identifier: MIT
/// @file `geotrack register REF_IMAGE CUR_IMAGE`: the homography that maps CUR_IMAGE onto
/// REF_IMAGE with the registration policies chosen on the command line (paper §3.4).
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "config_files.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/registration.hpp"

namespace {

namespace fs = std::filesystem;
using namespace geotrack;

struct Args {
  std::string ref_image, cur_image, ref_boxes, cur_boxes, box_format = "auto", config;
  std::string detector = "orb", matcher = "bf", filter = "ratio", model = "projective", estimator = "opencv";
  double ratio = 0.9, downsample = 0.5, ref_multiplier = 2.0, threshold = 2.0, confidence = 0.999999;
  int max_features = 2000, method = 38, max_iters = 5000;
  bool clahe = false, no_mask = false, json = false, benchmark_mode = false;
};

cv::Mat read_image(const std::string& path) {
  if (!fs::exists(path)) throw make_error({path, 0, ""}, "image file not found");
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) throw make_error({path, 0, ""}, "cannot decode the image");
  return img;
}

std::vector<Box> read_boxes(const std::string& path, const std::string& format, const cv::Size& size) {
  if (path.empty()) return {};
  std::string f = format;
  if (f == "auto") {
    const std::string ext = fs::path(path).extension().string();
    if (ext == ".txt") f = "yolo";
    else if (ext == ".csv" || ext == ".boxes" || ext == ".pix") f = "pixel";
    else throw make_error({path, 0, "box-format"}, "cannot tell the box format from the extension (.txt = YOLO, .csv/.boxes/.pix = pixel): pass --box-format", ext);
  }
  if (f == "pixel") return io::read_pixel_boxes(path);
  std::vector<Box> out;
  for (const auto& d : io::read_yolo_labels(path, size.width, size.height)) out.push_back(d.box);
  return out;
}

std::string status_line(const registration::RegistrationReport& r) {
  return std::string(to_string(r.status)) + " (fallback " + std::string(registration::to_string(r.fallback)) + ")";
}

void run(const Args& a, CLI::App* cmd) {
  registration::RegistrationConfig c;
  if (!a.config.empty()) cli::apply_registration_config_file(c, a.config);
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

  registration::AnyRegistrar reg = [&] {
    try {
      return registration::make_registrar(c);
    } catch (const Error& e) {
      if (a.config.empty()) throw;
      throw make_error({a.config, 0, ""}, std::string("invalid settings (from this file or the command line): ") + e.what());
    }
  }();
  const cv::Mat ref = read_image(a.ref_image), cur = read_image(a.cur_image);
  const std::vector<Box> ref_boxes = read_boxes(a.ref_boxes, a.box_format, ref.size());
  const std::vector<Box> cur_boxes = read_boxes(a.cur_boxes, a.box_format, cur.size());
  const auto ref_rep = reg.set_reference(ref, ref_boxes);
  auto rep = reg.register_frame(cur, cur_boxes);
  rep.keypoints_ref = ref_rep.keypoints_ref;

  if (a.json) {
    nlohmann::ordered_json j;
    std::vector<double> h;
    for (int i = 0; i < 9; ++i) h.push_back(rep.ref_from_cur(i / 3, i % 3));
    j["H"] = h;
    j["status"] = std::string(to_string(rep.status));
    j["fallback"] = std::string(registration::to_string(rep.fallback));
    j["keypoints_ref"] = rep.keypoints_ref;
    j["keypoints_cur"] = rep.keypoints_cur;
    j["good_matches"] = rep.good_matches;
    j["inliers"] = rep.inliers;
    j["ms"] = rep.ms.total_ms;
    for (const auto& f : registration::kStepFields) j["ms_steps"][f.name] = rep.ms.*f.ms;
    j["ms_steps"]["set_reference"] = ref_rep.ms.total_ms;
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::printf("H (maps %s to %s):\n", a.cur_image.c_str(), a.ref_image.c_str());
  for (int i = 0; i < 3; ++i)
    std::printf("  %s %s %s\n", format_g(rep.ref_from_cur(i, 0), 16).c_str(), format_g(rep.ref_from_cur(i, 1), 16).c_str(),
                format_g(rep.ref_from_cur(i, 2), 16).c_str());
  std::printf("status: %s\n", status_line(rep).c_str());
  std::printf("keypoints: ref %zu, cur %zu; good matches %zu; inliers %zu%s%s\n", rep.keypoints_ref, rep.keypoints_cur,
              rep.good_matches, rep.inliers, rep.warn_few_matches ? " [warning: < 20 good matches]" : "",
              rep.warn_few_inliers ? " [warning: < 10 inliers]" : "");
  std::printf("time (ms): reference %.1f; frame %.1f = grey %.1f, clahe %.1f, mask %.1f, resize %.1f, detect %.1f, "
              "match %.1f, fit %.1f\n",
              ref_rep.ms.total_ms, rep.ms.total_ms, rep.ms.grey_ms, rep.ms.clahe_ms, rep.ms.mask_ms, rep.ms.resize_ms,
              rep.ms.detect_ms, rep.ms.match_ms, rep.ms.fit_ms);
}

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("register", "Estimate the homography that maps CUR_IMAGE onto REF_IMAGE (paper §3.4); "
                                             "options override --config, defaults are the paper's");
  auto a = std::make_shared<Args>();
  cmd->add_option("REF_IMAGE", a->ref_image, "Reference image (any format OpenCV reads)")->required();
  cmd->add_option("CUR_IMAGE", a->cur_image, "Current image, registered onto the reference")->required();
  cmd->add_option("--ref-boxes", a->ref_boxes, "Vehicle boxes of the reference image (masked out); default: none");
  cmd->add_option("--cur-boxes", a->cur_boxes, "Vehicle boxes of the current image (masked out); default: none");
  cmd->add_option("--box-format", a->box_format,
                  "Box file format: yolo (class xc yc w h, normalised), pixel (xc yc w h, px) or auto "
                  "(.txt = yolo, .csv/.boxes/.pix = pixel); default auto")
      ->check(CLI::IsMember({"auto", "yolo", "pixel"}));
  cmd->add_option("--config", a->config, "YAML or JSON mapping of registration keys (detector, matcher, filter, ratio, "
                                         "method, threshold, max_features, downsample, ref_multiplier, clahe, mask, ...); "
                                         "default: none");
  cmd->add_option("--detector", a->detector, "Feature detector: orb, sift, rsift, brisk, kaze, akaze; default orb")
      ->check(CLI::IsMember({"orb", "sift", "rsift", "rootsift", "brisk", "kaze", "akaze"}));
  cmd->add_option("--matcher", a->matcher, "Descriptor matcher: bf, flann or simd (geotrack's exact SIMD Hamming k-NN, binary "
                                           "descriptors); default bf")->check(CLI::IsMember({"bf", "flann", "simd"}));
  cmd->add_option("--estimator", a->estimator, "Robust fitter: opencv (cv::findHomography with --method) or geotrack (own MAGSAC++); "
                                               "default opencv")->check(CLI::IsMember({"opencv", "geotrack"}));
  cmd->add_option("--filter", a->filter, "Match filter: ratio, none (cross-checked) or distance; default ratio")
      ->check(CLI::IsMember({"ratio", "none", "distance"}));
  cmd->add_option("--ratio", a->ratio, "Ratio test ratio / distance fraction, in (0, 1] (unitless); default 0.9");
  cmd->add_option("--downsample", a->downsample, "Resize ratio before detection, in (0, 1] (unitless); default 0.5");
  cmd->add_option("--max-features", a->max_features, "Features per current frame K (count); default 2000");
  cmd->add_option("--ref-multiplier", a->ref_multiplier, "Reference features K_ref = round(M * K) (unitless); default 2.0");
  cmd->add_flag("--clahe", a->clahe, "CLAHE (clip 1.0, 8x8 tiles) on the grey image; default off");
  cmd->add_flag("--no-mask", a->no_mask, "Do not mask the vehicle boxes out; default: masks on, margin 0.15");
  cmd->add_option("--model", a->model, "Model: projective, affine (6 DoF) or similarity (4 DoF); default projective")
      ->check(CLI::IsMember({"projective", "affine", "similarity"}));
  cmd->add_option("--method", a->method,
                  "OpenCV robust method code: 4 LMEDS, 8 RANSAC, 16 RHO, 32 USAC_DEFAULT, 33 USAC_PARALLEL, 35 "
                  "USAC_FAST, 36 USAC_ACCURATE, 37 USAC_PROSAC, 38 USAC_MAGSAC; default 38");
  cmd->add_option("--threshold", a->threshold, "Reprojection threshold (px); default 2.0");
  cmd->add_option("--max-iters", a->max_iters, "Robust fit iterations (count); default 5000");
  cmd->add_option("--confidence", a->confidence, "Robust fit confidence, in (0, 1); default 0.999999");
  cmd->add_flag("--benchmark-mode", a->benchmark_mode, "On failure report the identity; default off");
  cmd->add_flag("--json", a->json, "Print one JSON object (H row-major, status, counts, ms) instead of text; default off");
  cmd->callback([a, cmd] { run(*a, cmd); });
}

GEOTRACK_REGISTER_COMMAND("register", setup);

}  // namespace
