// SPDX-License-Identifier: MIT
/// @file `geotrack mot-eval`: CLEAR-MOT, Identity and HOTA of a tracker output against ground truth
/// (MOTChallenge text files; py-motmetrics / TrackEval semantics).
#include <cstdio>
#include <iostream>
#include <string>

#include "command.hpp"
#include "geotrack/app/evaluate.hpp"

namespace cmd_mot_eval {  // not anonymous: the program is a unity build (CMakeLists.txt)
using namespace geotrack;

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("mot-eval", "MOT metrics (MOTA, MOTP, IDF1, HOTA, ...) of TRACKS.txt against GT.txt");
  auto gt = std::make_shared<std::string>(), trk = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto iou = std::make_shared<double>(0.5);
  cmd->add_option("GT", *gt, "Ground truth, MOT rows frame,id,x,y,w,h,... (1-based frames, px)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("TRACKS", *trk, "Tracker output, same format")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", *json, "Print JSON instead of a table (default off)");
  cmd->add_option("--iou", *iou,
                  "IoU threshold of CLEAR-MOT and Identity matches (default 0.5; HOTA averages 0.05..0.95)");
  cmd->callback([=] {
    const io::MotTable gt_table = io::read_mot(*gt), trk_table = io::read_mot(*trk);
    const auto e = [&] {
      try {
        return metrics::evaluate_mot(gt_table, trk_table, {.iou_threshold = *iou});
      } catch (const Error& x) {  // a repeated id: name both files (the message says which one)
        throw Error(*gt + ", " + *trk + ": " + x.what());
      }
    }();
    const auto& c = e.clear;
    const auto& i = e.identity;
    const auto& h = e.hota;
    if (*json) {
      std::cout << cli::mot_eval_json(e).dump(2) << "\n";
      return;
    }
    std::printf("IDF1 %.6f  IDP %.6f  IDR %.6f\n", i.idf1, i.idp, i.idr);
    std::printf("Recall %.6f  Precision %.6f\n", c.recall, c.precision);
    std::printf("GT %lld  MT %lld  PT %lld  ML %lld\n", static_cast<long long>(c.num_unique_objects),
                static_cast<long long>(c.mostly_tracked), static_cast<long long>(c.partially_tracked),
                static_cast<long long>(c.mostly_lost));
    std::printf("FP %lld  FN %lld  IDSW %lld  FM %lld\n", static_cast<long long>(c.false_positives),
                static_cast<long long>(c.misses), static_cast<long long>(c.id_switches),
                static_cast<long long>(c.fragmentations));
    std::printf("MOTA %.6f  MOTP %.6f (mean 1 - IoU)\n", c.mota, c.motp);
    std::printf("HOTA %.6f  DetA %.6f  AssA %.6f  LocA %.6f\n", h.hota, h.det_a, h.ass_a_mean, h.loc_a_mean);
  });
}

GEOTRACK_REGISTER_COMMAND("mot-eval", setup);

}  // namespace cmd_mot_eval
