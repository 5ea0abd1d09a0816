// SPDX-License-Identifier: MIT
/// @file The inputs of a batch: the videos of a folder (searched recursively, sorted by path) or of
/// a manifest (one path per line), and the per-video path templates ({dir}, {stem}, {name}, {out})
/// of the detections and the reference -> orthophoto homography.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::app {

/// One video of a batch manifest: its path (relative paths resolved against the manifest's
/// folder) and where it was listed.
struct ManifestEntry {
  std::filesystem::path video;  ///< the video's path
  SourceLocation where;         ///< the manifest's file and line
};

/// Reads a manifest: one video path per line, '#' comments and blank lines skipped, order kept.
/// @throws Error naming the file when it cannot be read.
[[nodiscard]] inline std::vector<ManifestEntry> read_manifest(const std::filesystem::path& input) {
  std::vector<ManifestEntry> out;
  io::LineReader r(input);
  std::string_view line;
  while (r.next(line)) {
    const auto t = io::trim(line);
    if (t.empty() || t.front() == '#') continue;
    std::filesystem::path p{std::string(t)};
    if (p.is_relative()) p = input.parent_path() / p;
    out.push_back({p, r.where("video")});
  }
  return out;
}

/// Which files of a folder are the batch's videos.
struct VideoDiscovery {
  std::vector<std::string> extensions{"mp4", "mov", "avi", "mkv"};  ///< without the dot, case-insensitive
  std::vector<std::string> folders_exclude{"results"};              ///< sub-folder names not searched
  std::vector<std::string> exclude_patterns;  ///< skip videos whose file name contains one of these
};

/// The videos of a folder (recursive, sorted by path) or of a manifest (one path per line, '#'
/// comments, relative paths relative to the manifest's folder, order kept).
/// @throws Error naming the manifest's file and line of a video that does not exist.
[[nodiscard]] inline std::vector<std::filesystem::path> discover_videos(const std::filesystem::path& input,
                                                                        const VideoDiscovery& d = {}) {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  const auto excluded_name = [&](const std::string& name) {
    return std::any_of(d.exclude_patterns.begin(), d.exclude_patterns.end(),
                       [&](const std::string& p) { return !p.empty() && name.find(p) != std::string::npos; });
  };
  if (fs::is_directory(input)) {
    for (auto it = fs::recursive_directory_iterator(input); it != fs::recursive_directory_iterator(); ++it) {
      const auto name = it->path().filename().string();
      if (it->is_directory()) {
        if (std::find(d.folders_exclude.begin(), d.folders_exclude.end(), name) != d.folders_exclude.end())
          it.disable_recursion_pending();
        continue;
      }
      std::string ext = it->path().extension().string();
      for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (!ext.empty()) ext.erase(0, 1);
      if (std::find(d.extensions.begin(), d.extensions.end(), ext) == d.extensions.end()) continue;
      if (excluded_name(name)) continue;
      out.push_back(it->path());
    }
    std::sort(out.begin(), out.end());
    return out;
  }
  for (const ManifestEntry& e : read_manifest(input)) {
    if (!fs::exists(e.video)) throw make_error(e.where, "video not found", e.video.string());
    out.push_back(e.video);
  }
  return out;
}

/// Replaces {dir} (the video's folder), {stem}, {name} (the video's file name) and {out} (its
/// output folder) in a per-video path template.
[[nodiscard]] inline std::string expand_path_template(std::string t, const std::filesystem::path& video,
                                                      const std::filesystem::path& out_dir) {
  const std::pair<std::string, std::string> keys[] = {{"{dir}", video.parent_path().string()},
                                                      {"{stem}", video.stem().string()},
                                                      {"{name}", video.filename().string()},
                                                      {"{out}", out_dir.string()}};
  for (const auto& [k, v] : keys)
    for (std::size_t p; (p = t.find(k)) != std::string::npos;) t.replace(p, k.size(), v);
  return t;
}

}  // namespace geotrack::app
