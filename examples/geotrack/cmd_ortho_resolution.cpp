// SPDX-License-Identifier: MIT
/// @file `geotrack gcp-error` and `geotrack ortho-resolution`: GCP validation of a homography and
/// the cut-out resolution table (paper §3.5.3, Table tab:ortho_error).
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>

#include "command.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/metrics/gcp.hpp"
#include "geotrack/metrics/ortho_resolution.hpp"
#include "geotrack/registration/georegistration.hpp"
#include "georegister_common.hpp"

namespace cmd_ortho_resolution {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct GcpArgs {
  std::string homography, gcps;
  bool json = false;
};

void setup_gcp(CLI::App& app) {
  auto args = std::make_shared<GcpArgs>();
  auto* cmd = app.add_subcommand(
      "gcp-error", "Reprojection error of ground control points under a homography (mean, sd, max in px)");
  cmd->add_option("H", args->homography,
                  "Homography ortho_from_frame (9 numbers, the _geo_transf.txt format, or OpenCV XML/YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("GCPS", args->gcps, "CSV with columns frame_x, frame_y, ortho_x, ortho_y (px)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", args->json, "Print {mean_px, sd_px, max_px, count}");
  cmd->callback([args] {
    const auto e = geotrack::metrics::gcp_error(geotrack::cli::read_homography_any(args->homography),
                                                geotrack::metrics::read_gcps(args->gcps));
    if (e.status != geotrack::Status::ok)
      throw geotrack::make_error({args->gcps}, "cannot evaluate: " + std::string(geotrack::to_string(e.status)));
    if (args->json)
      std::printf("%s\n",
                  nlohmann::json{
                      {"mean_px", e.mean_px}, {"sd_px", e.sd_px}, {"max_px", e.max_px}, {"count", e.errors_px.size()}}
                      .dump()
                      .c_str());
    else
      std::printf("%zu GCPs: mean %.3f px, sd %.3f px, max %.3f px\n", e.errors_px.size(), e.mean_px, e.sd_px,
                  e.max_px);
  });
}
GEOTRACK_REGISTER_COMMAND("gcp-error", setup_gcp);

struct ResArgs {
  std::string image, ortho, gcps;
  std::vector<int> widths{2000, 3000, 4000, 5000, 6000, 7000, 8000};
  bool json = false;
  geotrack::registration::GeoregistrationOptions opt;
};

void setup_res(CLI::App& app) {
  auto args = std::make_shared<ResArgs>();
  auto* cmd = app.add_subcommand("ortho-resolution",
                                 "Register IMAGE to ORTHO resized to several widths and tabulate the GCP error, "
                                 "inliers and time (the paper's cut-out resolution table)");
  cmd->add_option("IMAGE", args->image, "Source image (master frame)")->required()->check(CLI::ExistingFile);
  cmd->add_option("ORTHO", args->ortho, "Full-resolution cut-out")->required()->check(CLI::ExistingFile);
  cmd->add_option("GCPS", args->gcps,
                  "GCP CSV (frame_x, frame_y in IMAGE px; ortho_x, ortho_y in full-resolution ORTHO px)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--widths", args->widths, "Cut-out widths to test (px, default 2000,3000,...,8000)")->delimiter(',');
  geotrack::cli::add_georegistration_options(*cmd, args->opt);
  cmd->add_flag("--json", args->json, "Print one JSON array of rows");
  cmd->callback([args] {
    const cv::Mat a = cv::imread(args->image, cv::IMREAD_COLOR), b = cv::imread(args->ortho, cv::IMREAD_COLOR);
    if (a.empty()) throw geotrack::make_error({args->image}, "cannot read image");
    if (b.empty()) throw geotrack::make_error({args->ortho}, "cannot read image");
    geotrack::registration::Georegistrar<> g(args->opt);
    const auto rows =
        geotrack::metrics::resolution_table(g, a, b, geotrack::metrics::read_gcps(args->gcps), args->widths);
    nlohmann::json out = nlohmann::json::array();
    if (!args->json)
      std::printf(
          "| cut-out width (px) | status | inliers | GCP error mean (px) | sd (px) | time (s) | peak memory (MiB) "
          "|\n|---|---|---|---|---|---|---|\n");
    for (const auto& r : rows) {
      if (args->json)
        out.push_back({{"width_px", r.width_px},
                       {"status", std::string(geotrack::to_string(r.report.status))},
                       {"inliers", r.report.inliers},
                       {"gcp_mean_px", r.gcp.mean_px},
                       {"gcp_sd_px", r.gcp.sd_px},
                       {"ms", r.report.total_ms},
                       {"peak_rss_mib", r.report.peak_rss_mib}});
      else
        std::printf("| %d | %s | %zu | %.2f | %.2f | %.1f | %.0f |\n", r.width_px,
                    std::string(geotrack::to_string(r.report.status)).c_str(), r.report.inliers, r.gcp.mean_px,
                    r.gcp.sd_px, r.report.total_ms / 1000, r.report.peak_rss_mib);
    }
    if (args->json) std::printf("%s\n", out.dump().c_str());
  });
}
GEOTRACK_REGISTER_COMMAND("ortho-resolution", setup_res);

}  // namespace cmd_ortho_resolution
