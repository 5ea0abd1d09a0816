// SPDX-License-Identifier: MIT
/// @file The campaign's scene folder: images with YOLO box files of the same stem, visited in
/// sorted file-name order (the order that reproduces the reference's stored results).
#pragma once

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <future>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/io/yolo.hpp"

namespace geotrack::campaign {

/// One scene: the original image (BGR uint8) and its vehicle boxes (pixels).
struct Scene {
  std::string name;  ///< image file name, e.g. "00003.jpg" (the output's key)
  cv::Mat image;
  std::vector<Box> boxes;
};

/// Image file name extensions a scene folder may hold (lower case).
inline bool is_scene_image(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ".jpg" || e == ".jpeg" || e == ".png" || e == ".bmp" || e == ".tif" || e == ".tiff";
}

/// Loads every image of `dir` (sorted by file name) with the YOLO labels `<stem>.txt` beside it.
/// @throws Error when the folder is missing or holds no image, an image cannot be decoded or is
/// not 3-channel, or a label file is missing or malformed (file, line and field named).
[[nodiscard]] inline std::vector<Scene> load_scenes(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw make_error({dir.string()}, "scene folder not found");
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && is_scene_image(e.path())) images.push_back(e.path());
  std::sort(images.begin(), images.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename().string() < b.filename().string(); });
  if (images.empty()) throw make_error({dir.string()}, "no scene image (.jpg, .png, ...) in the folder");
  auto load = [](const fs::path& p) {
    Scene s;
    s.name = p.filename().string();
    s.image = cv::imread(p.string(), cv::IMREAD_COLOR);
    if (s.image.empty()) throw make_error({p.string()}, "cannot decode image");
    fs::path labels = p;
    labels.replace_extension(".txt");
    if (!fs::exists(labels)) throw make_error({labels.string()}, "missing YOLO box file for scene " + s.name);
    for (const auto& d : io::read_yolo_labels(labels, s.image.cols, s.image.rows)) s.boxes.push_back(d.box);
    return s;
  };
  // Decoding a 4K JPEG takes ~0.1 s: the scenes are decoded a core's worth at a time in
  // parallel (the first error in file order is the one reported).
  const std::size_t width = std::max(1u, std::thread::hardware_concurrency());
  std::vector<Scene> out;
  for (std::size_t i = 0; i < images.size(); i += width) {
    std::vector<std::future<Scene>> loads;
    for (std::size_t k = i; k < std::min(images.size(), i + width); ++k)
      loads.push_back(std::async(std::launch::async, load, images[k]));
    for (auto& f : loads) out.push_back(f.get());
  }
  return out;
}

}  // namespace geotrack::campaign
