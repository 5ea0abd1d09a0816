// SPDX-License-Identifier: MIT
/// @file `geotrack stabilize-bench`: registers N distorted copies of a scene (the campaign's
/// seeded distortions) with the OpenCV or the fast policy set on T threads and prints throughput
/// and accuracy (generation excluded from the timing).
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/campaign/distortion.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/metrics/registration.hpp"
#include "geotrack/registration/fast_registrar.hpp"

namespace cmd_stabilize_bench {  // not anonymous: the program is a unity build (CMakeLists.txt)

using namespace geotrack;

struct Args {
  std::string image, boxes;
  int frames = 20, threads = 1, opencv_threads = -1, max_features = 2000;
  std::string policy = "fast", box_format = "auto";
  std::uint64_t seed = 0;
  double ratio = 0.9, downsample = 0.5, threshold = 2.0, confidence = 0.999999, ref_multiplier = 2.0;
  int max_iters = 5000;
  bool no_mask = false, json = false;
};

std::vector<Box> load_boxes(const Args& a, int w, int h) {
  const std::filesystem::path p(a.boxes);
  const bool pixel = a.box_format == "pixel";
  if (pixel) return io::read_pixel_boxes(p);
  std::vector<Box> out;
  for (const auto& d : io::read_yolo_labels(p, w, h)) out.push_back(d.box);
  return out;
}

template <class R>
std::vector<registration::RegistrationReport> run(const Args& a, const registration::RegistrarOptions& ro,
                                                  typename R::Fitter fitter, const cv::Mat& scene,
                                                  const std::vector<Box>& boxes, const std::vector<cv::Mat>& frames,
                                                  const std::vector<std::vector<Box>>& fboxes, double& wall_s) {
  registration::StabilizationRunner<R> runner(
      {.threads = a.threads}, [&] { return R(ro, typename R::Detector(), typename R::Matcher(), fitter); });
  (void)runner.set_reference(scene, boxes);
  const auto t0 = std::chrono::steady_clock::now();
  auto reps = runner.register_frames(frames, fboxes);
  wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return reps;
}

void setup(CLI::App& app) {
  static Args a;
  auto* cmd =
      app.add_subcommand("stabilize-bench", "Register N distorted copies of a scene and print throughput and accuracy");
  cmd->add_option("SCENE_IMAGE", a.image, "scene image (BGR)")->required()->check(CLI::ExistingFile);
  cmd->add_option("BOXES", a.boxes, "the scene's vehicle boxes (YOLO normalised, or pixel with --box-format pixel)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--frames", a.frames, "number of distorted frames (default 20)")->check(CLI::PositiveNumber);
  cmd->add_option("--threads", a.threads, "frames registered concurrently (default 1)")->check(CLI::PositiveNumber);
  cmd->add_option("--opencv-threads", a.opencv_threads,
                  "cv::setNumThreads inside each call (default -1 = leave OpenCV's default)");
  cmd->add_option("--policy", a.policy,
                  "opencv (BF matcher + cv USAC_MAGSAC) or fast (SIMD matcher + geotrack MAGSAC++); default fast")
      ->check(CLI::IsMember({"opencv", "fast"}));
  cmd->add_option("--seed", a.seed, "distortion seed (default 0)");
  cmd->add_option("--box-format", a.box_format, "yolo or pixel (default auto = yolo)")
      ->check(CLI::IsMember({"auto", "yolo", "pixel"}));
  cmd->add_option("--max-features", a.max_features, "ORB features per frame K (default 2000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--ref-multiplier", a.ref_multiplier, "K_ref = round(M * K) (default 2.0)");
  cmd->add_option("--ratio", a.ratio, "ratio-test ratio (default 0.9)");
  cmd->add_option("--downsample", a.downsample, "resize ratio before detection (default 0.5)");
  cmd->add_option("--threshold", a.threshold, "robust reprojection threshold in px (default 2.0)");
  cmd->add_option("--max-iters", a.max_iters, "robust maximum iterations (default 5000)");
  cmd->add_option("--confidence", a.confidence, "robust confidence (default 0.999999)");
  cmd->add_flag("--no-mask", a.no_mask, "no exclusion masks (default: masks on, margin 0.15)");
  cmd->add_flag("--json", a.json, "print one JSON object");
  cmd->callback([] {
    if (a.opencv_threads >= 0) cv::setNumThreads(a.opencv_threads);
    const cv::Mat scene = cv::imread(a.image, cv::IMREAD_COLOR);
    if (scene.empty()) throw make_error({a.image}, "cannot decode image");
    const auto boxes = load_boxes(a, scene.cols, scene.rows);
    registration::RegistrarOptions ro;
    ro.max_features = a.max_features;
    ro.ref_multiplier = a.ref_multiplier;
    ro.filter.ratio = a.ratio;
    ro.downsample = a.downsample;
    ro.use_masks = !a.no_mask;
    ro.benchmark_mode = true;
    registration::validate(ro);

    // Generation (excluded from the timing).
    Rng rng(a.seed);
    std::vector<cv::Mat> frames;
    std::vector<std::vector<Box>> fboxes;
    std::vector<Homography> truth;
    for (int i = 0; i < a.frames; ++i) {
      const auto d = campaign::draw_distortion(rng, scene.cols, scene.rows);
      truth.push_back(campaign::true_homography(d, scene.cols, scene.rows));
      frames.push_back(campaign::distort_image(scene, d));
      fboxes.push_back(campaign::warp_boxes(boxes, truth.back(), scene.cols, scene.rows));
    }

    double wall_s = 0;
    std::vector<registration::RegistrationReport> reps;
    if (a.policy == "opencv") {
      robust::OpenCvFitter f({.threshold_px = a.threshold, .confidence = a.confidence, .max_iterations = a.max_iters});
      reps = run<registration::PaperRegistrar>(a, ro, f, scene, boxes, frames, fboxes, wall_s);
    } else {
      robust::Fitter f(
          {.threshold_px = a.threshold,
           .ransac = {.confidence = a.confidence, .max_iterations = static_cast<std::size_t>(a.max_iters)}});
      reps = run<registration::FastRegistrar>(a, ro, f, scene, boxes, frames, fboxes, wall_s);
    }
    std::vector<double> ce, ms;
    for (std::size_t i = 0; i < reps.size(); ++i) {
      ce.push_back(metrics::mean_corner_error(truth[i], reps[i].ref_from_cur, scene.cols, scene.rows));
      ms.push_back(reps[i].ms.total_ms);
    }
    nlohmann::json j;
    j["frames"] = a.frames;
    j["threads"] = a.threads;
    j["policy"] = a.policy;
    j["frames_per_s"] = a.frames / wall_s;
    j["ms_per_frame"] = metrics::median(ms);
    j["hea_1px"] = metrics::hea(ce, 1.0);
    j["hea_2px"] = metrics::hea(ce, 2.0);
    j["median_corner_error_px"] = metrics::median(ce);
    // Per-step medians (ms per frame, wall time of the step inside its thread).
    for (const auto& f : registration::kStepFields) {
      std::vector<double> v;
      for (const auto& r : reps) v.push_back(r.ms.*f.ms);
      j["steps_ms"][f.name] = metrics::median(v);
    }
    if (a.json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf(
          "%d frames, %d thread(s), policy %s: %.2f frames/s, median %.2f ms/frame, HEA@1px %.3f, "
          "HEA@2px %.3f, median corner error %.3f px\n",
          a.frames, a.threads, a.policy.c_str(), a.frames / wall_s, metrics::median(ms), metrics::hea(ce, 1.0),
          metrics::hea(ce, 2.0), metrics::median(ce));
    }
  });
}

GEOTRACK_REGISTER_COMMAND("stabilize-bench", setup);

}  // namespace cmd_stabilize_bench
