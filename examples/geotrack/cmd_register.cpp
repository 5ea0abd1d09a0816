// SPDX-License-Identifier: MIT
/// @file `geotrack register REF_IMAGE CUR_IMAGE`: the homography that maps CUR_IMAGE onto
/// REF_IMAGE with the registration policies chosen on the command line (paper §3.4).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/registration.hpp"
#include "register_app.hpp"

namespace cmd_register {  // not anonymous: the program is a unity build (CMakeLists.txt)

using namespace geotrack;

struct Args {
  std::string ref_image, cur_image, ref_boxes, cur_boxes;
  cli::RegisterOptions reg;
  bool json = false;
};

std::string status_line(const registration::RegistrationReport& r) {
  return std::string(to_string(r.status)) + " (fallback " + std::string(registration::to_string(r.fallback)) + ")";
}

void run(const Args& a, CLI::App* cmd) {
  const registration::RegistrationConfig c = cli::registration_config(a.reg, cmd);
  registration::AnyRegistrar reg = cli::make_registrar_for(c, a.reg.config);
  const cv::Mat ref = cli::read_register_image(a.ref_image), cur = cli::read_register_image(a.cur_image);
  const std::vector<Box> ref_boxes = cli::read_register_boxes(a.ref_boxes, cli::box_format(a.reg), ref.size());
  const std::vector<Box> cur_boxes = cli::read_register_boxes(a.cur_boxes, cli::box_format(a.reg), cur.size());
  const auto ref_rep = reg.set_reference(ref, ref_boxes);
  auto rep = reg.register_frame(cur, cur_boxes);
  rep.keypoints_ref = ref_rep.keypoints_ref;

  if (a.json) {
    std::printf("%s\n", cli::register_json(rep, ref_rep).dump().c_str());
    return;
  }
  std::printf("H (maps %s to %s):\n", a.cur_image.c_str(), a.ref_image.c_str());
  for (int i = 0; i < 3; ++i)
    std::printf("  %s %s %s\n", format_g(rep.ref_from_cur(i, 0), 16).c_str(),
                format_g(rep.ref_from_cur(i, 1), 16).c_str(), format_g(rep.ref_from_cur(i, 2), 16).c_str());
  std::printf("status: %s\n", status_line(rep).c_str());
  std::printf("keypoints: ref %zu, cur %zu; good matches %zu; inliers %zu%s%s\n", rep.keypoints_ref, rep.keypoints_cur,
              rep.good_matches, rep.inliers, rep.warn_few_matches ? " [warning: < 20 good matches]" : "",
              rep.warn_few_inliers ? " [warning: < 10 inliers]" : "");
  std::printf(
      "time (ms): reference %.1f; frame %.1f = grey %.1f, clahe %.1f, mask %.1f, resize %.1f, detect %.1f, "
      "match %.1f, fit %.1f\n",
      ref_rep.ms.total_ms, rep.ms.total_ms, rep.ms.grey_ms, rep.ms.clahe_ms, rep.ms.mask_ms, rep.ms.resize_ms,
      rep.ms.detect_ms, rep.ms.match_ms, rep.ms.fit_ms);
}

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("register",
                                 "Estimate the homography that maps CUR_IMAGE onto REF_IMAGE (paper §3.4); "
                                 "options override --config, defaults are the paper's");
  auto a = std::make_shared<Args>();
  cmd->add_option("REF_IMAGE", a->ref_image, "Reference image (any format OpenCV reads)")->required();
  cmd->add_option("CUR_IMAGE", a->cur_image, "Current image, registered onto the reference")->required();
  cmd->add_option("--ref-boxes", a->ref_boxes, "Vehicle boxes of the reference image (masked out); default: none");
  cmd->add_option("--cur-boxes", a->cur_boxes, "Vehicle boxes of the current image (masked out); default: none");
  // registration_config applies it after --config and before the options given with it.
  cmd->add_flag("--fast", a->reg.fast,
                "The fast registration choices of extract's --fast: --matcher simd --estimator geotrack and "
                "geotrack's ORB (docs/fast-mode.md; options given next to it win); default off (the paper's mode)");
  cli::add_register_options(cmd, a->reg);
  cmd->add_flag("--json", a->json,
                "Print one JSON object (H row-major, status, counts, ms) instead of text; default off");
  cmd->callback([a, cmd] { run(*a, cmd); });
}

GEOTRACK_REGISTER_COMMAND("register", setup);

}  // namespace cmd_register
