// SPDX-License-Identifier: MIT
/// @file `geotrack merge`: concatenate the per-file videos and SRT logs of one flight session.
#include <cstdio>

#include "command.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/wrangling/clips.hpp"
#include "geotrack/wrangling/remux.hpp"

namespace cmd_merge {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::vector<std::string> videos;
  std::string out;
  double fps = 30000.0 / 1001.0;
};

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("merge",
                                 "Merge the video files of one flight session (no re-encoding) and their DJI SRT logs "
                                 "(frame counters continue across files)");
  cmd->add_option("VIDEOS", args->videos,
                  "Video files in recording order; each VIDEO's log is VIDEO with .SRT or .srt when present")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", args->out, "Output video (its flight-log CSV is written beside it with .csv)")
      ->required();
  cmd->add_option("--fps", args->fps, "Frame rate in frames/s for logs without frame counters (default 29.97002997)");
  cmd->callback([args] {
    std::vector<std::filesystem::path> paths(args->videos.begin(), args->videos.end());
    const auto frames = geotrack::wrangling::concat_videos(paths, args->out);
    std::vector<geotrack::io::FlightLog> logs;
    std::vector<std::int64_t> counts;
    for (const auto& p : paths) {
      counts.push_back(geotrack::wrangling::probe_video(p).frames);
      std::filesystem::path srt = p;
      srt.replace_extension(".SRT");
      if (!std::filesystem::exists(srt)) srt.replace_extension(".srt");
      if (std::filesystem::exists(srt))
        logs.push_back(geotrack::io::read_dji_srt(srt, {.fps = args->fps}));
      else
        logs.emplace_back();
    }
    const auto log = geotrack::wrangling::merge_flight_logs(logs, counts);
    const auto csv = std::filesystem::path(args->out).replace_extension(".csv");
    geotrack::io::write_flight_log(csv, log);
    std::printf("%lld frames from %zu files -> %s (flight log %s, %zu records)\n", static_cast<long long>(frames),
                paths.size(), args->out.c_str(), csv.c_str(), log.size());
  });
}

GEOTRACK_REGISTER_COMMAND("merge", setup);

}  // namespace cmd_merge
