// SPDX-License-Identifier: MIT
/// @file `geotrack georegister`: register an image to another image of the same place (a reference
/// frame to its master frame, a master frame to the orthophoto cut-out), paper §3.5.2.
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>

#include "command.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/registration/georegistration.hpp"
#include "georegister_common.hpp"

namespace cmd_georegister {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string image, ortho, out, cache, truth;
  bool json = false;
  geotrack::registration::GeoregistrationOptions opt;
};

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("georegister",
                                 "Register IMAGE to ORTHO (RootSIFT, BF, ratio 0.55, MAGSAC++ 3 px by default) and "
                                 "write the homography ortho_from_image (one row of 9 values, %.20g)");
  cmd->add_option("IMAGE", args->image, "Source image (e.g. the master frame)")->required()->check(CLI::ExistingFile);
  cmd->add_option("ORTHO", args->ortho, "Destination image (e.g. the orthophoto cut-out)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", args->out, "Output homography file (the _geo_transf.txt format); default: not written");
  cmd->add_option("--cache", args->cache,
                  "Cache file keyed by the MD5 of both images: reused when they are unchanged; default: no cache");
  cmd->add_option("--truth", args->truth,
                  "Ground-truth homography (OpenCV XML/YAML or 9 numbers) to report the corner error; default none");
  geotrack::cli::add_georegistration_options(*cmd, args->opt);
  cmd->add_flag("--json", args->json,
                "Print one JSON object (H, status, inliers, good_matches, keypoints, attempts, ms, peak_rss_mib)");
  cmd->callback([args] {
    geotrack::registration::Georegistrar<> g(args->opt);
    geotrack::registration::CachedGeoregistration r;
    if (!args->cache.empty()) {
      r = geotrack::registration::georegister_cached(g, args->image, args->ortho, args->cache);
    } else {
      const cv::Mat a = cv::imread(args->image, cv::IMREAD_COLOR), b = cv::imread(args->ortho, cv::IMREAD_COLOR);
      if (a.empty()) throw geotrack::make_error({args->image}, "cannot read image");
      if (b.empty()) throw geotrack::make_error({args->ortho}, "cannot read image");
      r.report = g.register_pair(a, b);
    }
    const auto& rep = r.report;
    std::optional<double> corner;
    if (!args->truth.empty() && rep.ok()) {
      const cv::Mat a = cv::imread(args->image, cv::IMREAD_GRAYSCALE);
      corner = geotrack::cli::corner_error(rep.dst_from_src, geotrack::cli::read_homography_any(args->truth), a.cols,
                                           a.rows);
    }
    if (rep.ok() && !args->out.empty()) geotrack::io::write_geo_transf(args->out, rep.dst_from_src);
    if (args->json) {
      nlohmann::json j = geotrack::cli::report_json(rep);
      j["from_cache"] = r.from_cache;
      if (corner) j["corner_error_px"] = *corner;
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf(
          "status %s%s: %zu inliers of %zu good matches (%zu / %zu keypoints, %d attempt(s), %d features), %.0f ms, "
          "peak %.0f MiB\n",
          std::string(geotrack::to_string(rep.status)).c_str(), r.from_cache ? " (from cache)" : "", rep.inliers,
          rep.good_matches, rep.keypoints_src, rep.keypoints_dst, rep.attempts, rep.features_used, rep.total_ms,
          rep.peak_rss_mib);
      if (rep.warn_few_inliers) std::printf("warning: fewer than %d inliers\n", args->opt.warn_inliers);
      if (corner) std::printf("corner error vs truth: %.3f px\n", *corner);
      if (rep.ok()) geotrack::cli::print_matrix(rep.dst_from_src);
    }
    if (!rep.ok()) throw CLI::RuntimeError(3);
  });
}

GEOTRACK_REGISTER_COMMAND("georegister", setup);

}  // namespace cmd_georegister
