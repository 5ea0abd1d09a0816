// SPDX-License-Identifier: MIT
/// @file Helpers of the CLI tests: running the built `geotrack` program, and making short videos
/// of a real Songdo scene moved by known homographies, with the matching replayed detections.
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "geotrack/core/homography.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/io/yolo.hpp"
#include "test_support.hpp"

namespace geotrack::test {

/// The geotrack program of this build tree ('' when it was not built).
inline std::filesystem::path geotrack_exe() {
  const auto p = binary_dir() / "bin" / "geotrack";
  return std::filesystem::exists(p) ? p : std::filesystem::path();
}

/// Runs `geotrack ARGS` (a shell command line) with stdout+stderr into `log`; returns the exit code.
inline int run_geotrack(const std::string& args, const std::filesystem::path& log, const std::string& env = {}) {
  const std::string cmd =
      env + (env.empty() ? "" : " ") + "'" + geotrack_exe().string() + "' " + args + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A clip of a real scene: frame 0 is the scene, frame k the scene warped by cur_from_ref[k].
struct SceneClip {
  std::vector<Homography> cur_from_ref;  ///< per frame; [0] = identity
  std::vector<Detections> detections;    ///< per frame: the scene's boxes mapped into frame k
  cv::Size size;
};

/// Writes `frames` frames of `scene_jpg` (resized by `scale`) to `video` (MJPG AVI) and the
/// detections to `mot` (MOTChallenge, 1-based frames, class in column 8). Frame k is shifted by
/// (dx*k, dy*k) px and rotated by rot_deg*k degrees about the image centre.
inline SceneClip make_scene_clip(const std::filesystem::path& scene_jpg, const std::filesystem::path& video,
                                 const std::filesystem::path& mot, int frames, double scale, double dx, double dy,
                                 double rot_deg, double fps = 29.97) {
  cv::Mat scene = cv::imread(scene_jpg.string(), cv::IMREAD_COLOR);
  REQUIRE_FALSE(scene.empty());
  const auto labels = scene_jpg.parent_path() / (scene_jpg.stem().string() + ".txt");
  const Detections boxes = io::read_yolo_labels(labels, scene.cols, scene.rows);
  cv::resize(scene, scene, cv::Size(), scale, scale, cv::INTER_AREA);
  SceneClip clip;
  clip.size = scene.size();
  cv::VideoWriter w(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, clip.size);
  REQUIRE(w.isOpened());
  std::ofstream det(mot);
  det.precision(10);
  for (int k = 0; k < frames; ++k) {
    const cv::Mat R =
        cv::getRotationMatrix2D(cv::Point2f(clip.size.width / 2.f, clip.size.height / 2.f), rot_deg * k, 1.0);
    Homography H = Homography::Identity();
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) H(r, c) = R.at<double>(r, c);
    H(0, 2) += dx * k, H(1, 2) += dy * k;
    cv::Mat Hcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
    cv::Mat frame;
    cv::warpPerspective(scene, frame, Hcv, clip.size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    w.write(frame);
    Detections dk;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const Box s{boxes[i].box.cx * scale, boxes[i].box.cy * scale, boxes[i].box.w * scale, boxes[i].box.h * scale};
      const MappedBox m = map_box(H, s);
      if (!m) continue;
      const Box b = m.box.clipped(clip.size.width, clip.size.height);
      if (b.w < 2 || b.h < 2) continue;
      const double score = 0.7 + 0.25 * static_cast<double>((i * 7) % 10) / 10.0;
      dk.push_back({b, boxes[i].class_id, score});
      const auto t = b.tlwh();
      det << (k + 1) << ",-1," << t.x << "," << t.y << "," << t.w << "," << t.h << "," << score << ","
          << boxes[i].class_id << "\n";
    }
    clip.cur_from_ref.push_back(H);
    clip.detections.push_back(dk);
  }
  return clip;
}

/// Decodes every frame of a video (what geotrack sees).
inline std::vector<cv::Mat> decode_all(const std::filesystem::path& video) {
  cv::VideoCapture cap(video.string());
  std::vector<cv::Mat> out;
  cv::Mat f;
  while (cap.read(f)) out.push_back(f.clone());
  return out;
}

}  // namespace geotrack::test
