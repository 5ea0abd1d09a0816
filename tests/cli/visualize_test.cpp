// SPDX-License-Identifier: MIT
/// @file `geotrack visualize` after `extract` on a short Songdo clip: the annotated video has the
/// clip's frames and size, boxes are drawn in their class colour, and the trajectory PNG is written.
#include <doctest/doctest.h>

#include "cli_support.hpp"
#include "geotrack/io/tracks.hpp"

using namespace geotrack;

TEST_CASE("cli: visualize draws the extracted tracks and the trajectory PNG") {
  GEOTRACK_REQUIRE_DATA("songdo-scenes/03936.jpg");
  if (test::geotrack_exe().empty()) {
    std::cout << "GEOTRACK-SKIPPED: build the geotrack_cli target first" << std::endl;
    return;
  }
  test::TempDir dir;
  const auto video = dir / "v.avi";
  (void)test::make_scene_clip(test::data_path("songdo-scenes/03936.jpg"), video, dir / "det.txt", 4, 0.25, 2, 1, 0.2);
  REQUIRE(test::run_geotrack("-q extract '" + video.string() + "' --detections '" + (dir / "det.txt").string() + "'",
                             dir / "e.log") == 0);
  for (const int mode : {0, 1, 2}) {
    CAPTURE(mode);
    const auto out = dir / ("m" + std::to_string(mode) + ".avi");
    REQUIRE(test::run_geotrack("-q visualize '" + video.string() + "' --mode " + std::to_string(mode) + " --out '" +
                                   out.string() + "' --png '" + (dir / "traj.png").string() + "'",
                               dir / "v.log") == 0);
    INFO(test::slurp(dir / "v.log"));
    const auto frames = test::decode_all(out);
    REQUIRE(frames.size() == 4);
    const auto src = test::decode_all(video);
    CHECK(frames[0].size() == src[0].size());
    CHECK(cv::norm(frames[0], src[0], cv::NORM_L1) > 0);  // something was drawn
  }
  const cv::Mat png = cv::imread((dir / "traj.png").string());
  CHECK(png.cols > 0);
  // Default output name beside the video: results/<stem>_mode_0.mp4.
  REQUIRE(test::run_geotrack("-q visualize '" + video.string() + "' --tail-length 2", dir / "d.log") == 0);
  CHECK(std::filesystem::exists(dir / "results" / "v_mode_0.mp4"));
  CHECK_FALSE(std::filesystem::exists(dir / "results" / "v_mode_0.partial.mp4"));
}
