// SPDX-License-Identifier: MIT
/// @file The files of one processed video that `geotrack report` reads, found in a run folder by
/// the pipeline's naming (`<stem>.csv`, `<stem>.txt`, `<stem>_vid_transf.txt`, ...) and by the
/// inputs that `geotrack batch` recorded in `<stem>_run.json`; any of them may be given instead.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::report {

namespace fs = std::filesystem;

/// Inputs of one report ('' = not available; only `csv` is required).
struct RunFiles {
  fs::path run_dir;
  std::string stem;
  fs::path csv;              ///< the dataset CSV (required)
  fs::path tracks;           ///< geo-trax track file: raw and stabilised boxes
  fs::path vid_transf;       ///< per-frame homographies to the reference frame
  fs::path geo_transf;       ///< reference -> orthophoto homography
  fs::path registration;     ///< per-frame registration log (extract)
  fs::path flight_log;       ///< flight-log CSV or DJI .SRT
  fs::path background;       ///< orthophoto image (Ortho_X/Y pixels)
  fs::path video;            ///< the video (reference frame as background; frame count)
  fs::path provenance;       ///< `<stem>_run.json` written by batch
  fs::path extract_summary;  ///< `<stem>_extract.json` (extract --summary-json)
  /// `summary.json` of a `geotrack measures -o` folder (`<stem>_measures/`, `measures/`): the
  /// Measures view reads it and the tables beside it.
  fs::path measures;
};

/// True when the first line of a CSV names the dataset's Vehicle_ID column.
[[nodiscard]] inline bool is_dataset_csv(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return false;
  io::LineReader r(p);
  std::string_view line;
  return r.next(line) && line.rfind("Vehicle_ID", 0) == 0;
}

/// True when the first line is the flight-log CSV header (`frame,timestamp,...`).
[[nodiscard]] inline bool is_flight_log_csv(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return false;
  io::LineReader r(p);
  std::string_view line;
  return r.next(line) && line.rfind("frame,timestamp", 0) == 0;
}

namespace detail {
inline fs::path first_existing(std::initializer_list<fs::path> ps) {
  std::error_code ec;
  for (const auto& p : ps)
    if (!p.empty() && fs::is_regular_file(p, ec)) return p;
  return {};
}
inline fs::path json_path(const nlohmann::json& j, const char* key) {
  if (j.contains("inputs") && j["inputs"].contains(key) && j["inputs"][key].is_string())
    return fs::path(j["inputs"][key].get<std::string>());
  return {};
}
}  // namespace detail

/// Completes `given` from the run folder: the dataset CSV is the only `*.csv` with a Vehicle_ID
/// header (or `given.csv`); the other files follow its stem, then `<stem>_run.json`'s inputs, then
/// the folder above (geo-trax keeps `<stem>_flightlog.csv` there).
/// @throws Error naming the folder when it has no dataset CSV or several (give --csv).
[[nodiscard]] inline RunFiles discover_run_files(const fs::path& run_dir, RunFiles given) {
  std::error_code ec;
  RunFiles f = std::move(given);
  f.run_dir = run_dir;
  if (!fs::is_directory(run_dir, ec))
    throw make_error({run_dir.string()}, "not a folder (expected a run folder with the dataset CSV)");
  if (f.csv.empty()) {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(run_dir, ec))
      if (e.path().extension() == ".csv" && is_dataset_csv(e.path())) found.push_back(e.path());
    std::sort(found.begin(), found.end());
    if (found.empty())
      throw make_error(
          {run_dir.string()},
          "no dataset CSV (a .csv whose header starts with Vehicle_ID): run georeference first, or give --csv");
    if (found.size() > 1)
      throw make_error({run_dir.string()}, "several dataset CSVs; choose one with --csv",
                       found[0].filename().string() + ", " + found[1].filename().string());
    f.csv = found.front();
  } else if (!is_dataset_csv(f.csv)) {
    throw make_error({f.csv.string(), 1, "Vehicle_ID"}, "not a dataset CSV (its header must start with Vehicle_ID)");
  }
  if (f.stem.empty()) f.stem = f.csv.stem().string();
  const fs::path d = f.csv.parent_path();
  const auto in = [&](const std::string& name) { return d / (f.stem + name); };
  if (f.provenance.empty()) f.provenance = detail::first_existing({in("_run.json")});
  if (f.extract_summary.empty()) f.extract_summary = detail::first_existing({in("_extract.json")});
  nlohmann::json prov;
  if (!f.provenance.empty()) {
    try {
      prov = nlohmann::json::parse(io::read_file(f.provenance));
    } catch (const nlohmann::json::parse_error& e) {
      throw make_error({f.provenance.string()}, std::string("invalid JSON: ") + e.what());
    }
  }
  if (f.tracks.empty()) f.tracks = detail::first_existing({in(".txt")});
  if (f.vid_transf.empty()) f.vid_transf = detail::first_existing({in("_vid_transf.txt")});
  if (f.geo_transf.empty())
    f.geo_transf = detail::first_existing({in("_geo_transf.txt"), detail::json_path(prov, "geo_transf")});
  if (f.registration.empty()) f.registration = detail::first_existing({in("_registration.csv")});
  if (f.measures.empty())
    f.measures = detail::first_existing({in("_measures") / "summary.json", d / "measures" / "summary.json"});
  else if (fs::is_directory(f.measures, ec))
    f.measures /= "summary.json";
  if (f.video.empty()) f.video = detail::first_existing({detail::json_path(prov, "video")});
  const fs::path vdir = f.video.empty() ? fs::path() : f.video.parent_path();
  if (f.flight_log.empty()) {
    f.flight_log = detail::first_existing({detail::json_path(prov, "flight_log"), in("_flightlog.csv"),
                                           d.parent_path() / (f.stem + "_flightlog.csv"), in(".SRT"), in(".srt")});
    if (f.flight_log.empty() && !vdir.empty()) {
      const fs::path beside = vdir / (f.stem + ".csv");  // batch's convention: <video stem>.csv beside the video
      if (is_flight_log_csv(beside)) f.flight_log = beside;
    }
  }
  if (f.background.empty())
    f.background = detail::first_existing({detail::json_path(prov, "orthophoto"), in("_ortho.png"), in("_ortho.jpg"),
                                           vdir.empty() ? fs::path() : vdir / "orthophoto.png", d / "orthophoto.png"});
  return f;
}

}  // namespace geotrack::report
