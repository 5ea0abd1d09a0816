// SPDX-License-Identifier: MIT
/// @file `geotrack master-frames`: choose one master frame per location and register every clip's
/// reference frame to it (paper §3.5.2).
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cctype>
#include <cstdio>

#include "command.hpp"
#include "geotrack/geo/crs.hpp"
#include "geotrack/geo/master_frames.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/io/yolo.hpp"
#include "geotrack/registration/georegistration.hpp"
#include "georegister_common.hpp"

namespace cmd_master_frames {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::vector<std::string> inputs, logs, boxes;
  std::string out, crs = "EPSG:5186";
  bool register_frames = false;
  geotrack::geo::MasterFrameOptions opt;
  geotrack::registration::GeoregistrationOptions reg;
};

/// Frame 0 of a video, or the image itself.
cv::Mat reference_frame(const std::string& path) {
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (!img.empty()) return img;
  cv::VideoCapture cap(path);
  if (!cap.isOpened() || !cap.read(img) || img.empty())
    throw geotrack::make_error({path}, "cannot read an image or a first video frame");
  return img;
}

/// "U12" -> "U": the geo-trax clip naming <label><N>.
std::string location_of(const std::string& clip) {
  std::string s = clip;
  while (!s.empty() && std::isdigit(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s.empty() ? clip : s;
}

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("master-frames",
                                 "Pick the master frame of each location (the least vehicle-covered reference frame "
                                 "among the N nearest to the mean hover position) and optionally register every "
                                 "clip's reference frame to it");
  cmd->add_option("INPUTS", args->inputs,
                  "Reference frames (images) or clips (videos: frame 0 is used), named <location><N>")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--flight-logs", args->logs,
                  "One flight-log CSV per input, in the same order (the position of frame 0)")
      ->required();
  cmd->add_option("--boxes", args->boxes,
                  "One YOLO label file per input with the reference frame's vehicle boxes (default: none)");
  cmd->add_option("--nearest", args->opt.nearest,
                  "Candidates nearest to the mean position that compete on coverage (default 20)");
  cmd->add_option("--crs", args->crs,
                  "Local metric CRS for distances: EPSG:5186 or UTM zone like UTM52N (default EPSG:5186)");
  cmd->add_flag("--register", args->register_frames,
                "Register each reference frame to its master (writes <clip>_ref_to_master.txt)");
  geotrack::cli::add_georegistration_options(*cmd, args->reg);
  cmd->add_option("-o,--out", args->out, "Output folder: master_frames.csv, <location>_master.png, homographies")
      ->required();
  cmd->callback([args] {
    if (args->logs.size() != args->inputs.size())
      throw geotrack::make_error({"", 0, "flight-logs"}, "need one flight log per input",
                                 geotrack::value_text(args->logs.size()));
    if (!args->boxes.empty() && args->boxes.size() != args->inputs.size())
      throw geotrack::make_error({"", 0, "boxes"}, "need one box file per input",
                                 geotrack::value_text(args->boxes.size()));
    const auto crs = geotrack::geo::crs_from_name(args->crs);
    std::vector<geotrack::geo::MasterCandidate> cand;
    std::vector<cv::Size> sizes;
    for (std::size_t i = 0; i < args->inputs.size(); ++i) {
      const auto log = geotrack::io::read_flight_log(args->logs[i]);
      const geotrack::io::FlightLogRecord* first = nullptr;
      for (const auto& r : log)
        if (r.latitude && r.longitude) {
          first = &r;
          break;
        }
      if (!first) throw geotrack::make_error({args->logs[i]}, "no record with a GPS position");
      const cv::Mat frame = reference_frame(args->inputs[i]);
      double coverage = 0;
      if (!args->boxes.empty()) {
        std::vector<geotrack::Box> b;
        for (const auto& d : geotrack::io::read_yolo_labels(args->boxes[i], frame.cols, frame.rows)) b.push_back(d.box);
        coverage = geotrack::geo::box_coverage(b, frame.cols, frame.rows);
      }
      const std::string clip = std::filesystem::path(args->inputs[i]).stem().string();
      cand.push_back({clip, location_of(clip), crs.forward(*first->latitude, *first->longitude), coverage});
    }
    const auto choices = geotrack::geo::select_master_frames(cand, args->opt);
    std::filesystem::create_directories(args->out);
    std::string csv = "location,master,distance_m,coverage,competitors\n";
    for (const auto& c : choices) {
      const auto& m = cand[c.index];
      char buf[256];
      std::snprintf(buf, sizeof buf, "%s,%s,%.3f,%.6f,%zu\n", c.location.c_str(), m.clip.c_str(), c.distance_m,
                    c.coverage, c.competitors);
      csv += buf;
      std::printf("%s: master %s (%.1f m from the mean position, coverage %.2f%%, %zu competitors)\n",
                  c.location.c_str(), m.clip.c_str(), c.distance_m, 100 * c.coverage, c.competitors);
      const cv::Mat master = reference_frame(args->inputs[c.index]);
      cv::imwrite((std::filesystem::path(args->out) / (c.location + "_master.png")).string(), master);
      if (!args->register_frames) continue;
      geotrack::registration::Georegistrar<> g(args->reg);
      for (std::size_t i = 0; i < cand.size(); ++i) {
        if (cand[i].location != c.location) continue;
        const auto path = std::filesystem::path(args->out) / (cand[i].clip + "_ref_to_master.txt");
        if (i == c.index) {
          geotrack::io::write_geo_transf(path, geotrack::Homography::Identity());
          continue;
        }
        const auto rep = g.register_pair(reference_frame(args->inputs[i]), master);
        std::printf("  %s -> %s: %s, %zu inliers, %.0f ms\n", cand[i].clip.c_str(), m.clip.c_str(),
                    std::string(geotrack::to_string(rep.status)).c_str(), rep.inliers, rep.total_ms);
        if (rep.ok()) geotrack::io::write_geo_transf(path, rep.dst_from_src);
      }
    }
    geotrack::io::write_file_atomic(std::filesystem::path(args->out) / "master_frames.csv", csv);
  });
}

GEOTRACK_REGISTER_COMMAND("master-frames", setup);

}  // namespace cmd_master_frames
