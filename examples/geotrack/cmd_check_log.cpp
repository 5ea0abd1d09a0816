// SPDX-License-Identifier: MIT
/// @file `geotrack check-log`: flight-log anomaly checks of a hovering clip (Appendix C).
#include "command.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/wrangling/log_checks.hpp"
#include "geotrack/wrangling/recut.hpp"
#include "geotrack/wrangling/remux.hpp"
#include "wrangling_common.hpp"

namespace cmd_check_log {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string log, video, recut;
  bool json = false;
  geotrack::wrangling::RecutOptions recut_opt;
  geotrack::wrangling::LogCheckOptions opt;
};

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto& o = args->opt;
  auto* cmd = app.add_subcommand("check-log",
                                 "Check a clip's flight log: hover stability, zoom/ISO/shutter/f-number/colour-"
                                 "temperature changes, timestamp gaps, frame count vs the video. Exit 3 on errors");
  cmd->add_option("LOG", args->log, "Flight-log CSV or DJI .SRT")->required()->check(CLI::ExistingFile);
  cmd->add_option("--video", args->video,
                  "The clip's video, to compare frame counts; default: none (no frame-count check)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--fps", o.fps, "Frame rate (frames/s, default 29.97002997)");
  cmd->add_option("--max-offset", o.max_offset_m, "Hover drift limit from the median position (m, default 5)");
  cmd->add_option("--max-alt-range", o.max_alt_range_m, "Altitude spread limit (m, default 2)");
  cmd->add_option("--max-iso-step", o.max_iso_step, "ISO ratio between consecutive frames (x, default 1.5)");
  cmd->add_option("--max-shutter-step", o.max_shutter_step, "Exposure-time ratio between frames (x, default 1.5)");
  cmd->add_option("--max-ct-step", o.max_ct_step_k, "Colour-temperature step between frames (K, default 500)");
  cmd->add_option("--gap-factor", o.gap_factor,
                  "Timestamp gap when the interval exceeds this many frame periods (default 1.5)");
  cmd->add_flag("--json", args->json, "Print the findings as JSON");
  cmd->add_option("--recut", args->recut,
                  "Write a cut list (for `geotrack cut --cuts`) that splits the clip at every timestamp gap, "
                  "backwards timestamp and frame-counter jump; default: none");
  cmd->add_option("--recut-min-frames", args->recut_opt.min_frames,
                  "With --recut: leave out pieces shorter than this (frames; default 30)");
  cmd->callback([args] {
    const auto log = geotrack::cli::read_any_flight_log(args->log, args->opt.fps);
    if (!args->video.empty()) args->opt.video_frames = geotrack::wrangling::probe_video(args->video).frames;
    const auto findings = geotrack::wrangling::check_flight_log(log, args->opt);
    if (!args->recut.empty())
      geotrack::wrangling::write_recut_list(args->recut,
                                            geotrack::wrangling::recut_at_anomalies(log, findings, args->recut_opt));
    if (geotrack::cli::print_findings(findings, args->json) > 0) throw CLI::RuntimeError(3);
  });
}

GEOTRACK_REGISTER_COMMAND("check-log", setup);

}  // namespace cmd_check_log
