// SPDX-License-Identifier: MIT
/// @file The JSON of `geotrack mot-eval --json` (CLEAR-MOT, Identity and HOTA scores by their
/// py-motmetrics / TrackEval names), shared by the program and the Python module
/// (`geotrack.metrics.mot`).
#pragma once

#include <nlohmann/json.hpp>

#include "geotrack/metrics/mot.hpp"

namespace geotrack::cli {

/// The scores of a MOT evaluation by their usual names (MOTA, MOTP, IDF1, HOTA, ...).
[[nodiscard]] inline nlohmann::ordered_json mot_eval_json(const metrics::MotEvaluation& e) {
  const auto& c = e.clear;
  const auto& i = e.identity;
  const auto& h = e.hota;
  return {{"IDF1", i.idf1},
          {"IDP", i.idp},
          {"IDR", i.idr},
          {"Recall", c.recall},
          {"Precision", c.precision},
          {"GT", c.num_unique_objects},
          {"MT", c.mostly_tracked},
          {"PT", c.partially_tracked},
          {"ML", c.mostly_lost},
          {"FP", c.false_positives},
          {"FN", c.misses},
          {"IDSW", c.id_switches},
          {"FM", c.fragmentations},
          {"MOTA", c.mota},
          {"MOTP", c.motp},
          {"HOTA", h.hota},
          {"DetA", h.det_a},
          {"AssA", h.ass_a_mean},
          {"LocA", h.loc_a_mean},
          {"DetRe", h.det_re},
          {"DetPr", h.det_pr},
          {"AssRe", h.ass_re_mean},
          {"AssPr", h.ass_pr_mean},
          {"frames", c.num_frames},
          {"gt_boxes", c.num_objects},
          {"tracker_boxes", c.num_predictions}};
}

}  // namespace geotrack::cli
