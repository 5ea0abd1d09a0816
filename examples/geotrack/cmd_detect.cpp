// SPDX-License-Identifier: MIT
/// @file `geotrack detect`: pre-labels for annotation. Runs a detector backend of the program (an
/// ONNX YOLO model, sliced or not, or replayed detections) on images or the frames of a video and
/// writes YOLO label files (`class xc yc w h`, normalised, one file per image or frame), with
/// optional overlays (boxes drawn) and masked images (vehicles blacked out).
#include <chrono>
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "command.hpp"
#include "geotrack/app/extract.hpp"
#include "geotrack/io/labels.hpp"
#include "geotrack/pipeline/video.hpp"
#include "training_data.hpp"

namespace cmd_detect {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

struct Args {
  std::vector<std::string> inputs;
  std::string out_dir, model, detections, detections_format = "auto", overlay, masked, classes;
  int imgsz = 1920, max_det = 300, slice = 0;
  double conf = 0.25, iou = 0.7, slice_overlap = 0.2;
  std::vector<int> keep_classes;
  std::int64_t every = 1;
  bool with_conf = false;
};

/// One image or frame done: its labels, overlay and masked image.
void write_outputs(const Args& a, const std::string& name, const cv::Mat& img, const Detections& dets,
                   const io::ClassMap& names) {
  const auto labels = io::labels_from_detections(dets, img.cols, img.rows, a.with_conf);
  io::write_training_labels(fs::path(a.out_dir) / (name + ".txt"), labels);
  if (!a.overlay.empty()) {
    cv::Mat o = img.clone();
    cli::draw_labels(o, labels, &names);
    cli::write_image(fs::path(a.overlay) / (name + ".jpg"), o);
  }
  if (!a.masked.empty()) {
    cv::Mat m = img.clone();
    cli::mask_labels(m, labels);
    cli::write_image(fs::path(a.masked) / (name + ".png"), m);  // lossless: a mask's black stays black
  }
}

void run(const Args& a) {
  std::vector<fs::path> images, videos;
  for (const auto& s : a.inputs) {
    const fs::path p(s);
    if (fs::is_directory(p)) {
      std::vector<fs::path> in;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && cli::is_image_file(e.path())) in.push_back(e.path());
      std::sort(in.begin(), in.end());
      if (in.empty()) throw make_error({p.string()}, "the folder holds no image (.jpg, .png, ...)");
      images.insert(images.end(), in.begin(), in.end());
    } else if (cli::is_image_file(p)) {
      images.push_back(p);
    } else {
      videos.push_back(p);
    }
  }
  cli::PipelineConfig cfg;
  cfg.extraction.model = a.model;
  auto& d = cfg.detection;
  d.imgsz = a.imgsz, d.conf = a.conf, d.iou = a.iou, d.max_det = a.max_det, d.slice = a.slice,
  d.slice_overlap = a.slice_overlap;
  for (int c : a.keep_classes) d.classes.push_back(static_cast<ClassId>(c));
  cli::DetectionSource src;
  src.detections = a.detections, src.format = app::parse_detection_format(a.detections_format);
  const auto names = io::parse_class_map(a.classes);
  const bool quiet = cli::global_options().quiet;
  const bool bar = !quiet && ::isatty(STDERR_FILENO) != 0;  // per-frame progress only on a terminal
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0, boxes = 0;
  if (!images.empty()) {
    auto det = cli::make_detector(src, cfg, images.front());
    for (std::size_t i = 0; i < images.size(); ++i) {
      const cv::Mat img = cli::read_image(images[i]);
      const Detections dets = det.detect(img, static_cast<FrameIndex>(i));
      write_outputs(a, images[i].stem().string(), img, dets, names);
      ++done, boxes += dets.size();
      if (bar)
        std::fprintf(stderr, "\r[%zu/%zu] %s: %zu boxes", i + 1, images.size(), images[i].filename().string().c_str(),
                     dets.size());
    }
    if (bar) std::fprintf(stderr, "\n");
  }
  for (const auto& v : videos) {
    auto det = cli::make_detector(src, cfg, v);
    pipeline::VideoFileSource source(v);
    const auto info = source.info();
    pipeline::VideoFrame f;
    char name[64];
    while (source.next(f)) {
      if (f.index % a.every != 0) continue;
      const Detections dets = det.detect(f.image, f.index);
      std::snprintf(name, sizeof name, "_%06lld", static_cast<long long>(f.index));
      write_outputs(a, v.stem().string() + name, f.image, dets, names);
      ++done, boxes += dets.size();
      if (bar)
        std::fprintf(stderr, "\r%s frame %lld/%lld: %zu boxes", v.filename().string().c_str(),
                     static_cast<long long>(f.index), static_cast<long long>(info.frame_count), dets.size());
    }
    if (bar) std::fprintf(stderr, "\n");
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet) std::printf("%zu label files, %zu boxes -> %s (%.1f s)\n", done, boxes, a.out_dir.c_str(), s);
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* cmd =
      app.add_subcommand("detect",
                         "Pre-labels for annotation: run a detector (ONNX YOLO model, sliced or not, or replayed "
                         "detections) on images or video frames and write YOLO label files, overlays and masks");
  cmd->add_option("INPUT", a->inputs,
                  "Images, folders of images, or videos (video frames are named <stem>_<frame 0-based, 6 digits>)")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("-o,--out-dir", a->out_dir, "Folder of the YOLO label files (<image stem>.txt)")->required();
  cmd->add_option("--model", a->model,
                  "Detector: a YOLOv8-layout ONNX model; default: none (then --detections is required)");
  cmd->add_option("--detections", a->detections,
                  "Replay detections instead of a model: a MOT file, a track file or a YOLO folder "
                  "(frame k = the k-th image or video frame); default: none");
  cmd->add_option("--detections-format", a->detections_format, "Replay format: auto, mot, yolo, tracks; default auto")
      ->check(CLI::IsMember({"auto", "mot", "yolo", "tracks"}));
  cmd->add_option("--imgsz", a->imgsz, "Network input size (px, multiple of 32); default 1920");
  cmd->add_option("--conf", a->conf, "Confidence threshold; default 0.25")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--iou", a->iou, "NMS IoU threshold; default 0.7")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--max-det", a->max_det, "Boxes kept per image; default 300")->check(CLI::PositiveNumber);
  cmd->add_option("--keep-class", a->keep_classes, "Keep only these class ids (repeatable); default: all")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--slice", a->slice, "Sliced inference: tile size (px); default 0 (whole image only)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--slice-overlap", a->slice_overlap, "Tile overlap fraction; default 0.2")
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--every", a->every, "Video: label every N-th frame (frames 0, N, 2N, ...); default 1")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--with-conf", a->with_conf, "Write the confidence as a 6th field");
  cmd->add_option("--overlay", a->overlay,
                  "Also write each image with its boxes drawn to this folder (<stem>.jpg); default: none");
  cmd->add_option("--masked", a->masked,
                  "Also write each image with the boxes blacked out to this folder (<stem>.png); default: none");
  cmd->add_option("--classes", a->classes,
                  "Class names of the overlays: a names file or 0=car,1=bus; default: the paper's six classes");
  cmd->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("detect", setup);

}  // namespace cmd_detect
