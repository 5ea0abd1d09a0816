// SPDX-License-Identifier: MIT
/// @file `geotrack hover-segments`: propose stable hovering segments from a flight log.
#include <cstdio>

#include "command.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/wrangling/clips.hpp"
#include "geotrack/wrangling/hover.hpp"
#include "wrangling_common.hpp"

namespace cmd_hover_segments {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string log, out;
  geotrack::wrangling::HoverOptions opt;
};

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto& o = args->opt;
  auto* cmd = app.add_subcommand("hover-segments",
                                 "Propose stable hovering segments (position, altitude and zoom steady) from a "
                                 "flight log, written as a cut list to review");
  cmd->add_option("LOG", args->log, "Flight-log CSV or DJI .SRT")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", args->out, "Cut list to write (default: print only)");
  cmd->add_option("--fps", o.fps, "Video frame rate (frames/s, default 29.97002997)");
  cmd->add_option("--window", o.window_s, "Speed estimation window (s, default 3)");
  cmd->add_option("--max-speed", o.max_speed_mps, "Horizontal speed limit of a hover (m/s, default 1)");
  cmd->add_option("--max-vspeed", o.max_vspeed_mps, "Vertical speed limit of a hover (m/s, default 0.5)");
  cmd->add_option("--radius", o.radius_m, "All positions within this distance of the hover's median (m, default 10)");
  cmd->add_option("--max-alt-range", o.max_alt_range_m, "Altitude spread allowed (m, default 3)");
  cmd->add_option("--min-duration", o.min_duration_s, "Shortest hover kept (s, default 10)");
  cmd->callback([args] {
    const auto log = geotrack::cli::read_any_flight_log(args->log, args->opt.fps);
    const auto segs = geotrack::wrangling::find_hover_segments(log, args->opt);
    for (const auto& s : segs)
      std::printf("frames %lld-%lld (1-based %lld-%lld)  %.1f s  max offset %.1f m  altitude range %.1f m\n",
                  static_cast<long long>(s.first_frame), static_cast<long long>(s.last_frame),
                  static_cast<long long>(s.first_frame + 1), static_cast<long long>(s.last_frame + 1), s.duration_s,
                  s.max_offset_m, s.alt_range_m);
    std::printf("%zu hover segment(s)\n", segs.size());
    if (!args->out.empty()) geotrack::wrangling::write_hover_cut_list(args->out, segs);
  });
}

GEOTRACK_REGISTER_COMMAND("hover-segments", setup);

}  // namespace cmd_hover_segments
