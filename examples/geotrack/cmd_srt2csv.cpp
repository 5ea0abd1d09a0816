// SPDX-License-Identifier: MIT
/// @file `geotrack srt2csv`: DJI subtitle flight log -> the geo-trax flight-log CSV.
#include <cstdio>

#include "command.hpp"
#include "geotrack/io/dji_srt.hpp"

namespace cmd_srt2csv {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string srt, out;
  double fps = 30000.0 / 1001.0;
  bool interpolate = false;
};

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("srt2csv",
                                 "Convert a DJI SRT flight log (Mavic 3 or older layout) to the flight-log CSV "
                                 "(frame,timestamp,iso,...; frames 0-based)");
  cmd->add_option("SRT", args->srt, "DJI subtitle file (.SRT)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", args->out, "Output CSV (default: the SRT path with .csv)");
  cmd->add_option("--fps", args->fps,
                  "Video frame rate in frames/s, to place blocks without a frame counter (default 29.97002997)");
  cmd->add_flag("--interpolate-timestamps", args->interpolate,
                "Fill missing timestamps from the frame rate (default off)");
  cmd->callback([args] {
    auto log = geotrack::io::read_dji_srt(args->srt, {.fps = args->fps});
    std::size_t filled = args->interpolate ? geotrack::io::interpolate_timestamps(log, args->fps) : 0;
    const std::string out =
        args->out.empty() ? std::filesystem::path(args->srt).replace_extension(".csv").string() : args->out;
    geotrack::io::write_flight_log(out, log);
    std::printf("%zu records -> %s%s\n", log.size(), out.c_str(),
                filled ? (" (" + std::to_string(filled) + " timestamps interpolated)").c_str() : "");
  });
}

GEOTRACK_REGISTER_COMMAND("srt2csv", setup);

}  // namespace cmd_srt2csv
