// SPDX-License-Identifier: MIT
/// @file `geotrack report RUN_DIR`: one self-contained, offline HTML page to inspect a processed
/// video (trajectories over the orthophoto, profiles, time slider, space-time diagrams per lane,
/// registration quality, flight-log checks, every finding, the traffic measures, provenance). docs/report.md.
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "geotrack/report/write.hpp"

namespace geotrack::cli {
namespace cmd_report {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct ReportArgs {
  std::string run_dir, out, frame_size;
  report::RunFiles files;
  std::string csv, tracks, vid_transf, geo_transf, registration, flight_log, background, video, measures;
  report::ReportOptions opt;
};

void run(ReportArgs a) {
  namespace fs = std::filesystem;
  auto& f = a.files;
  f.csv = a.csv, f.tracks = a.tracks, f.vid_transf = a.vid_transf, f.geo_transf = a.geo_transf;
  f.registration = a.registration, f.flight_log = a.flight_log, f.background = a.background, f.video = a.video;
  f.measures = a.measures;
  if (!a.frame_size.empty()) {
    const auto [w, h] = io::parse_wxh_int(a.frame_size, {"", 0, "--frame-size"}, "expected WxH in pixels");
    a.opt.frame_w = static_cast<int>(w), a.opt.frame_h = static_cast<int>(h);
  }
  const report::RunFiles files = report::discover_run_files(a.run_dir, f);
  const fs::path out = a.out.empty() ? files.csv.parent_path() / (files.stem + "_report.html") : fs::path(a.out);
  const auto t0 = std::chrono::steady_clock::now();
  const report::ReportSummary s = report::write_report(files, a.opt, out);
  if (!global_options().quiet) {
    std::error_code ec;
    const auto bytes = fs::file_size(out, ec);
    std::fprintf(
        stderr,
        "report: %zu vehicles, %zu CSV rows (%zu drawn, tolerance %.2g px), %zu frames, background %s, %zu finding(s) "
        "(%zu errors), %.2f MB in %.2f s -> %s\n",
        s.vehicles, s.rows, s.kept, a.opt.path_tolerance_px, s.frames, s.background.c_str(), s.findings, s.errors,
        static_cast<double>(bytes) / 1e6, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
        out.string().c_str());
    if (global_options().verbose) {
      const auto show = [](const char* what, const fs::path& p) {
        std::fprintf(stderr, "  %-13s %s\n", what, p.empty() ? "(none)" : p.string().c_str());
      };
      show("dataset", files.csv), show("tracks", files.tracks), show("vid_transf", files.vid_transf);
      show("geo_transf", files.geo_transf), show("registration", files.registration),
          show("flight log", files.flight_log);
      show("background", files.background), show("video", files.video), show("provenance", files.provenance);
      show("measures", files.measures);
    }
  }
}

void setup(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand(
      "report",
      "Write one self-contained HTML report of a processed video that opens from disk with no network: trajectories\n"
      "over the orthophoto (or the reference frame) coloured by class or speed, hover for ID, class, size and speed,\n"
      "click for speed and acceleration over time, raw vs stabilised path and lane changes. A time slider plays the\n"
      "vehicles. Space-time diagrams per lane, registration quality per frame, flight-log checks, every finding of\n"
      "check-dataset and check-log linked to its vehicle or frames, and the provenance. Paths are drawn from the CSV\n"
      "rows kept within the tolerances below (display only, the page links the full CSV). Files are found in RUN_DIR\n"
      "by the pipeline's names: <stem>.csv, <stem>.txt, <stem>_vid_transf.txt, <stem>_registration.csv, "
      "<stem>_run.json.");
  cmd->add_option("RUN_DIR", a->run_dir, "Run folder: the output folder of extract/georeference or batch")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("-o,--out", a->out, "Output HTML file (written atomically); default RUN_DIR/<stem>_report.html");
  cmd->add_option("--csv", a->csv, "Dataset CSV; default: the only CSV in RUN_DIR whose header starts with Vehicle_ID")
      ->check(CLI::ExistingFile);
  cmd->add_option("--tracks", a->tracks,
                  "geo-trax track file for the raw vs stabilised paths; default <stem>.txt beside the CSV")
      ->check(CLI::ExistingFile);
  cmd->add_option("--vid-transf", a->vid_transf, "Per-frame homographies; default <stem>_vid_transf.txt beside the CSV")
      ->check(CLI::ExistingFile);
  cmd->add_option("--geo-transf", a->geo_transf,
                  "Reference -> orthophoto homography; default <stem>_geo_transf.txt, else batch's record")
      ->check(CLI::ExistingFile);
  cmd->add_option("--registration", a->registration,
                  "Per-frame registration log; default <stem>_registration.csv beside the CSV")
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--flight-log", a->flight_log,
         "Flight-log CSV or DJI .SRT; default: batch's record, <stem>_flightlog.csv here or one folder up, else none")
      ->check(CLI::ExistingFile);
  cmd->add_option("--background", a->background,
                  "Orthophoto image (pixels = Ortho_X/Y); default: batch's record, orthophoto.png beside the video, "
                  "else the video's reference frame, else none")
      ->check(CLI::ExistingFile);
  cmd->add_option("--measures", a->measures,
                  "A geotrack measures -o folder (or its summary.json) for the Measures view; default "
                  "<stem>_measures/ or measures/ beside the CSV, else none")
      ->check(CLI::ExistingPath);
  cmd->add_option("--video", a->video,
                  "The video (reference frame as background, frame count); default: batch's record, else none")
      ->check(CLI::ExistingFile);
  cmd->add_option("--fps", a->opt.fps, "Frame rate (frames/s); default: the run's summary, else 29.97002997")
      ->check(CLI::PositiveNumber);
  cmd->add_option(
      "--frame-size", a->frame_size,
      "Video frame size WxH (px) for the corner displacement; default: the run's summary or the video, else 3840x2160");
  cmd->add_option("--path-tolerance", a->opt.path_tolerance_px,
                  "Drawn paths: largest distance of a dropped row from the line at its time (orthophoto px, default 1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--speed-tolerance", a->opt.speed_tolerance_kmh,
                  "Speed profiles: largest error of a dropped row (km/h, default 0.5)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--accel-tolerance", a->opt.accel_tolerance,
                  "Acceleration profiles: largest error of a dropped row (m/s^2, default 0.1)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--st-tolerance", a->opt.st_tolerance_m,
                  "Space-time diagrams: largest distance error of a dropped row (m, default 0.25)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--background-max", a->opt.background_max_px,
                  "Longest side of the embedded background (px, >= 64, default 2048)")
      ->check(CLI::Range(64, 32768));
  cmd->add_option("--jpeg-quality", a->opt.jpeg_quality, "JPEG quality of the embedded background (1-100, default 85)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--title", a->opt.title, "Page title; default: the video's stem");
  cmd->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("report", setup);

}  // namespace cmd_report
}  // namespace geotrack::cli
