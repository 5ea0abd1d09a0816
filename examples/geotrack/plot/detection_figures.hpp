// SPDX-License-Identifier: MIT
/// @file The figures of paper Fig. confusion_matrix_and_PR_curve: the normalised confusion matrix
/// (rows predicted, columns true, background last) and the precision-recall envelopes per class.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

#include "geotrack/metrics/detection.hpp"
#include "plot/gnuplot.hpp"

namespace geotrack::cli::plot {

using ClassNameFn = std::function<std::string(ClassId)>;

/// Heat map of ConfusionMatrix::normalized() with the value printed in every non-zero cell.
inline void confusion_matrix_figure(const std::filesystem::path& png, const metrics::ConfusionMatrix& cm,
                                    const ClassNameFn& name, const Output& out) {
  const auto n = cm.normalized();
  const std::size_t k = n.size();
  std::vector<std::string> labels;
  for (const auto c : cm.classes) labels.push_back(name(c));
  labels.push_back("background");
  Script s;
  s.begin_block("cm");
  char buf[64];
  for (std::size_t r = 0; r < k; ++r)
    for (std::size_t c = 0; c < k; ++c) {
      std::snprintf(buf, sizeof buf, "%zu %zu %.4f", c, r, n[r][c]);
      s.row(buf);
    }
  s.end_block();
  std::string xt = "set xtics (", yt = "set ytics (";
  for (std::size_t i = 0; i < k; ++i) {
    xt += (i ? ", " : "") + quote(labels[i]) + " " + std::to_string(i);
    yt += (i ? ", " : "") + quote(labels[i]) + " " + std::to_string(i);
  }
  s("set title 'Normalised confusion matrix (columns: true class)'")(xt + ") rotate by 30 right")(yt + ")")(
      "set xlabel 'True'")("set ylabel 'Predicted'")("set xrange [-0.5:" + std::to_string(k - 0.5) +
                                                     "]")("set yrange [" + std::to_string(k - 0.5) + ":-0.5]")(
      "set cbrange [0:1]")("set palette defined (0 '#f7fbff', 0.5 '#6baed6', 1 '#08306b')")("set size ratio -1")(
      "unset key")("set tics scale 0")(
      "plot $cm using 1:2:3 with image, "
      "$cm using 1:2:($3 > 0.005 && $3 <= 0.5 ? sprintf('%.2f', $3) : '') with labels tc rgb '#202020' font ',11', "
      "$cm using 1:2:($3 > 0.5 ? sprintf('%.2f', $3) : '') with labels tc rgb '#ffffff' font ',11'");
  render(png, s, out);
}

/// Precision envelopes at IoU 0.5 (the curve whose area is AP@50) of every class and their mean.
inline void pr_curve_figure(const std::filesystem::path& png, const metrics::DetectionReport& rep,
                            const ClassNameFn& name, const Output& out) {
  Script s;
  std::string plot = "plot ";
  for (std::size_t i = 0; i < rep.classes.size(); ++i) {
    const auto& c = rep.classes[i];
    s.begin_block("c" + std::to_string(i));
    for (std::size_t j = 0; j < metrics::kRecallPoints; ++j) s.row(static_cast<double>(j) / 100.0, c.envelope50[j]);
    s.end_block();
    char t[128];
    std::snprintf(t, sizeof t, "%s %.3f", name(c.class_id).c_str(), c.ap50);
    plot += "$c" + std::to_string(i) + " with lines lw 1.5 lc rgb '" + class_color(c.class_id) + "' title " + quote(t) +
            ", ";
  }
  if (!rep.classes.empty()) {
    s.begin_block("all");
    for (std::size_t j = 0; j < metrics::kRecallPoints; ++j)
      s.row(static_cast<double>(j) / 100.0, rep.all.envelope50[j]);
    s.end_block();
    char t[128];
    std::snprintf(t, sizeof t, "all classes %.3f mAP50", rep.all.ap50);
    plot += "$all with lines lw 3 lc rgb '#000000' title " + quote(t);
  } else {
    plot += "NaN notitle";
  }
  s("set title 'Precision-recall (envelope at IoU 0.5)'")("set xlabel 'Recall'")("set ylabel 'Precision'")(
      "set xrange [0:1]")("set yrange [0:1.02]")("set grid")("set key bottom left")("set size ratio -1")(plot);
  render(png, s, out);
}

}  // namespace geotrack::cli::plot
