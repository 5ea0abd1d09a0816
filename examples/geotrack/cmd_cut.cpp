// SPDX-License-Identifier: MIT
/// @file `geotrack cut`: cut hovering clips from a session video at key frames (no re-encoding).
#include <cstdio>

#include "command.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/clips.hpp"
#include "wrangling_common.hpp"

namespace cmd_cut {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string video, cut_list, flight_log, locations, out_dir;
};

void setup(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd =
      app.add_subcommand("cut",
                         "Cut clips from a session video at key frames (no re-encoding), each with its flight-log CSV "
                         "and a name <label><N> from the nearest location; writes cut_list_adjusted.csv");
  cmd->add_option("VIDEO", args->video, "Session video")->required()->check(CLI::ExistingFile);
  cmd->add_option("--cuts", args->cut_list,
                  "Cut list: start,end[,rotation] per line, frames 1-based inclusive, end -1 = to the end")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--flight-log", args->flight_log, "Session flight-log CSV (default: VIDEO with .csv when present)");
  cmd->add_option("--locations", args->locations,
                  "Location map JSON {\"label\": [lat, lon]} (songdo_intersections.json format); "
                  "default: none, clips are named clip<N>")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out-dir", args->out_dir, "Output folder")->required();
  cmd->callback([args] {
    std::filesystem::path logp = args->flight_log.empty() ? std::filesystem::path(args->video).replace_extension(".csv")
                                                          : std::filesystem::path(args->flight_log);
    const auto log = std::filesystem::exists(logp) ? geotrack::io::read_flight_log(logp) : geotrack::io::FlightLog{};
    const auto locs = args->locations.empty() ? std::vector<geotrack::wrangling::Location>{}
                                              : geotrack::cli::read_location_map(args->locations);
    const auto clips = geotrack::wrangling::cut_clips(
        args->video, log, geotrack::wrangling::read_cut_list(args->cut_list), locs, args->out_dir);
    for (const auto& c : clips) {
      if (c.status != geotrack::Status::ok) {
        std::printf("skipped: no key frame inside the cut\n");
        continue;
      }
      std::printf("%-6s frames %lld-%lld (0-based)  %s  %.0f m from its location\n", c.name.c_str(),
                  static_cast<long long>(c.first_frame), static_cast<long long>(c.last_frame), c.video.c_str(),
                  c.distance_m);
    }
  });
}

GEOTRACK_REGISTER_COMMAND("cut", setup);

}  // namespace cmd_cut
