// SPDX-License-Identifier: MIT
/// @file Where the pipeline's outputs of one video go (the reference's `output:` section): a bare
/// folder name is created next to the video, an absolute path is shared by all videos; each
/// file is `<stem><postfix>.<ext>`.
#pragma once

#include <filesystem>
#include <string>

namespace geotrack::app {

/// The `output:` section of the configuration (reference key names and defaults).
struct OutputNaming {
  std::string folder = "results";                      ///< output root: bare name (beside the video) or absolute path
  std::string tracks_postfix;                          ///< `<stem><postfix>.txt` (track file); default ''
  std::string georeferenced_postfix;                   ///< `<stem><postfix>.csv`; default ''
  std::string stab_transform_postfix = "_vid_transf";  ///< `<stem><postfix>.txt`
  std::string geo_transform_postfix = "_geo_transf";   ///< `<stem><postfix>.txt`
  std::string visualization_postfix;                   ///< `<stem><postfix>_mode_<X>.<ext>`; default ''
};

/// Output files of one video.
struct OutputPaths {
  std::filesystem::path dir, tracks, vid_transf, geo_transf, csv;
  std::filesystem::path reg_sigma;        ///< `<stem>_reg_sigma.txt`: the registration's per-frame error estimate
  std::filesystem::path registration;     ///< `<stem>_registration.csv`: per-frame registration outcome (extract)
  std::filesystem::path report;           ///< `<stem>_report.html`: the interactive report (batch)
  std::filesystem::path provenance;       ///< `<stem>_run.json`: what batch ran, on which inputs, how long (batch)
  std::filesystem::path extract_summary;  ///< `<stem>_extract.json`: extract's --summary-json (batch)
  std::filesystem::path config;           ///< `<stem>_config.yaml`: the effective configuration (extract)
  std::string stem;
  [[nodiscard]] std::filesystem::path visualization(int mode, const std::string& ext = "mp4",
                                                    const std::string& postfix = {}) const {
    return dir / (stem + postfix + "_mode_" + std::to_string(mode) + "." + ext);
  }
};

[[nodiscard]] inline OutputPaths output_paths(const std::filesystem::path& video, const OutputNaming& n = {}) {
  OutputPaths p;
  p.stem = video.stem().string();
  const std::filesystem::path folder(n.folder);
  p.dir = folder.is_absolute() ? folder : video.parent_path() / folder;
  p.tracks = p.dir / (p.stem + n.tracks_postfix + ".txt");
  p.vid_transf = p.dir / (p.stem + n.stab_transform_postfix + ".txt");
  p.geo_transf = p.dir / (p.stem + n.geo_transform_postfix + ".txt");
  p.csv = p.dir / (p.stem + n.georeferenced_postfix + ".csv");
  p.reg_sigma = p.dir / (p.stem + "_reg_sigma.txt");
  p.registration = p.dir / (p.stem + "_registration.csv");
  p.report = p.dir / (p.stem + "_report.html");
  p.provenance = p.dir / (p.stem + "_run.json");
  p.extract_summary = p.dir / (p.stem + "_extract.json");
  p.config = p.dir / (p.stem + "_config.yaml");
  return p;
}

/// Removes temporary files `<target>.tmp.<pid>` left by an interrupted atomic write.
inline void remove_stale_temporaries(const std::filesystem::path& target) {
  std::error_code ec;
  if (!std::filesystem::is_directory(target.parent_path(), ec)) return;
  const std::string prefix = target.filename().string() + ".tmp.";
  for (const auto& e : std::filesystem::directory_iterator(target.parent_path(), ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) std::filesystem::remove(e.path(), ec);
}

}  // namespace geotrack::app
