// SPDX-License-Identifier: MIT
/// @file `geotrack sumo`: a SUMO scenario of a site from its dataset (app::sumo_scenario,
/// docs/layouts.md "A SUMO scenario").
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "geotrack/app/sumo.hpp"

namespace cmd_sumo {  // not anonymous: the program is a unity build (CMakeLists.txt)

using namespace geotrack;

struct SumoArgs {
  app::SumoScenarioConfig config;
  bool no_run = false, left_hand = false, no_calibration = false;
};

void run(SumoArgs& a) {
  auto& c = a.config;
  c.run = !a.no_run, c.calibrate_headway = !a.no_calibration;
  c.lanes.right_hand_traffic = c.sumo.right_hand_traffic = !a.left_hand;
  const app::SumoScenarioResult r = app::sumo_scenario(c);
  if (cli::global_options().quiet) return;
  std::printf("geotrack sumo: %zu lanes in %zu edges, %zu connections; %zu vehicles (%zu on no lane, not simulated)\n",
              r.lanes.lanes.size(), r.network.edges.size(), r.network.connections.size(), r.demand.trips.size(),
              r.demand.without_lane);
  if (r.signals)
    std::printf("  fixed-time signal: cycle %.2f s from %zu green starts (RMS %.2f s, %zu off the plan), %zu phases\n",
                r.signals->cycle_s, r.signals->greens, r.signals->fit_rms_s, r.signals->off_plan.size(),
                r.signals->phases.size());
  else
    std::printf("  unsignalised junction\n");
  if (r.demand.tau_s > 0)
    std::printf("  drivers' time headway %.2f s (from the saturation headways)\n", r.demand.tau_s);
  std::printf("  observed FCD: %zu of %zu rows on the network's lanes (%zu of %zu of the simulated vehicles)\n",
              r.fcd_rows_on_lanes, r.fcd_rows, r.fcd_simulated_rows_on_lanes, r.fcd_simulated_rows);
  if (r.check) {
    const auto& k = *r.check;
    std::printf("  sumo: %zu inserted, %zu arrived, %zu teleports, %zu collisions, %zu emergency stops\n",
                k.statistics.inserted, k.arrived, k.statistics.teleports, k.statistics.collisions,
                k.statistics.emergency_stops);
    for (const auto& g : k.greens)
      std::printf("  approach %s: %zu of %zu green starts within 1 s (%zu off the plan), max error %.2f s\n",
                  g.arm.c_str(), g.within_1s, g.observed - g.off_plan, g.off_plan, g.max_abs_error_s);
    for (const auto& m : k.movements)
      std::printf("  %s -> %s: %zu observed, %zu simulated, stop line crossed %+.1f s from the observed (median)\n",
                  m.from.c_str(), m.to.c_str(), m.observed, m.simulated,
                  std::isfinite(m.median_delay_s) ? m.median_delay_s : 0.0);
  }
  for (const auto& n : r.notes) std::printf("  note: %s\n", n.c_str());
  std::printf("  -> %s (sumo-gui -c %s)\n", c.out_dir.string().c_str(), r.files.config.string().c_str());
}

void setup(CLI::App& app) {
  auto args = std::make_shared<SumoArgs>();
  auto& c = args->config;
  auto* cmd = app.add_subcommand(
      "sumo",
      "A SUMO scenario of a site from its dataset: the lanes derived from the trajectories as a network "
      "(netconvert), a fixed-time signal programme from the observed green starts, the observed vehicles as the "
      "demand; runs sumo and compares it with the observation (docs/layouts.md)");
  cmd->add_option("dataset", c.dataset, "The dataset CSV (one site)")->required();
  cmd->add_option("--out,-o", c.out_dir,
                  "Folder of the scenario: <stem>.nod/edg/con/tll.xml (plain network), <stem>.net.xml, <stem>.rou.xml, "
                  "<stem>.add.xml, <stem>.sumocfg, <stem>.observed.fcd.xml, <stem>.summary.json and, with the run, "
                  "SUMO's statistics, TLS switch times and vehicle routes")
      ->required();
  cmd->add_option("--stem", c.stem, "File name stem; default site");
  cmd->add_option("--fps", c.sumo.fps, "Frame rate of the dataset (frames/s); default 29.97");
  static const char* const signals[] = {"auto", "fixed", "none"};
  cli::add_enum_option(cmd, "--signals", c.sumo.signals, signals,
                       "Signal control: fixed (a fixed-time programme fitted to the measured green starts), none (a "
                       "priority junction) or auto (fixed where two approaches have measured greens); default auto");
  cmd->add_option("--yellow", c.sumo.yellow_s, "Yellow at the end of each green (s); default 3");
  cmd->add_option("--all-red", c.sumo.all_red_s, "All red after each yellow (s); default 2");
  cmd->add_option("--phase-group", c.sumo.phase_group_s,
                  "Approaches whose greens start within this share a phase (s); default 3");
  cmd->add_option("--speed-quantile", c.sumo.speed_quantile,
                  "A section's speed limit: this quantile of its moving rows' speeds; default 0.95");
  cmd->add_option("--tau", c.sumo.tau_s,
                  "The drivers' time headway (SUMO's tau, s); default 0 = from the measured saturation headways "
                  "(SUMO's 1 s without them)");
  cmd->add_flag("--no-headway-calibration", args->no_calibration,
                "Keep --tau (or SUMO's default) instead of the one from the saturation headways; default off");
  cmd->add_option("--min-gap", c.sumo.min_gap_m, "Gap to the leader at standstill (SUMO's minGap, m); default 2");
  cmd->add_option("--drain", c.sumo.drain_s, "Simulated time after the recording's end (s); default 120");
  cmd->add_option("--min-vehicles", c.lanes.min_vehicles,
                  "Distinct vehicles a derived lane needs; default 10 (lower it for a recording of seconds)");
  cmd->add_flag("--left-hand-traffic", args->left_hand,
                "Left-hand traffic (lane numbering and netconvert --lefthand); default off");
  cmd->add_flag("--no-run", args->no_run, "Write and compile the scenario only, do not run sumo; default off");
  cmd->add_option("--netconvert", c.netconvert, "The netconvert program; default netconvert (on PATH)");
  cmd->add_option("--sumo", c.sumo_binary, "The sumo program; default sumo (on PATH)");
  cmd->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("sumo", setup);

}  // namespace cmd_sumo
