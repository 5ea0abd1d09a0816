// SPDX-License-Identifier: MIT
/// @file The campaign's figure (paper §3.4.3): HEA and MIoU (top) and mean registration time
/// (bottom) against the varied parameter, one curve per detector, drawn by gnuplot into a PNG.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geotrack/campaign/results.hpp"
#include "geotrack/app/gnuplot.hpp"

namespace geotrack::app {

/// The figure's settings.
struct SweepPlotOptions {
  double hea_epsilon_px = 1.0;  ///< HEA threshold of the top-left panel
  std::string title;            ///< figure title ("" = none)
  int width_px = 1400;          ///< PNG width (px)
  int height_px = 900;          ///< PNG height (px)
};

/// The parameter that varies across the results (other than the detector): its key, or "" when
/// none varies (then the run number is the x axis).
[[nodiscard]] inline std::string varied_parameter(
    const std::vector<std::pair<int, campaign::CombinationResult>>& runs) {
  if (runs.empty()) return "";
  for (const auto& [k, v] : runs.front().second.params.items()) {
    if (k == "detector_name") continue;
    for (const auto& [run, r] : runs)
      if (r.params.contains(k) && r.params[k] != v && r.params[k].is_number()) return k;
  }
  return "";
}

/// Draws the figure (through the shared gnuplot driver, plot/gnuplot.hpp).
/// @return false (and writes nothing) when gnuplot is not available or fails.
inline bool plot_sweep(const std::vector<std::pair<int, campaign::CombinationResult>>& runs,
                       const std::filesystem::path& png, const SweepPlotOptions& o = {}) {
  if (runs.empty()) return false;
  const std::string key = varied_parameter(runs);
  std::map<std::string, std::vector<std::array<double, 5>>> curves;  // detector -> (x, hea, miou, miou_min, time_ms)
  std::vector<std::string> order;
  for (const auto& [run, r] : runs) {
    const std::string det =
        r.params.contains("detector_name") ? campaign::param_text(r.params["detector_name"]) : "all";
    if (!curves.count(det)) order.push_back(det);
    const campaign::Summary s = campaign::summarize(r, {o.hea_epsilon_px});
    const double x = key.empty() ? run : r.params[key].get<double>();
    curves[det].push_back({x, s.hea[0], s.miou_mean, s.miou_min, s.mean_time_s * 1e3});
  }
  plot::Script g;
  for (std::size_t i = 0; i < order.size(); ++i) {
    g.begin_block("d" + std::to_string(i));
    for (const auto& p : curves[order[i]]) g.row(p[0], p[1], p[2], p[3], p[4]);
    g.end_block();
  }
  const auto curves_of = [&](int col, const std::string& style, bool titled) {
    std::string s;
    for (std::size_t i = 0; i < order.size(); ++i)
      s += std::string(i ? ", " : "") + "$d" + std::to_string(i) + " using 1:" + std::to_string(col) + " with " +
           style + " lc " + std::to_string(i + 1) +
           (titled ? " title " + plot::quote(order[i]) + " noenhanced" : " notitle");
    return s;
  };
  const std::string xl = plot::quote(key.empty() ? "run" : key);
  g(o.title.empty() ? "set multiplot" : "set multiplot title " + plot::quote(o.title) + " noenhanced");
  g("set grid")("set key bottom right");
  g("set size 0.5,0.5")("set origin 0,0.47")("set xlabel " + xl + " noenhanced");
  g("set ylabel " + plot::quote("HEA (eps = " + campaign::param_text(o.hea_epsilon_px) + " px)") + " noenhanced");
  g("set yrange [0:1.02]")("plot " + curves_of(2, "linespoints lw 2 pt 7", true));
  g("set origin 0.5,0.47")("set ylabel 'MIoU (mean; dashed: min)'");
  g("plot " + curves_of(3, "linespoints lw 2 pt 7", true) + ", " + curves_of(4, "lines dt 2", false));
  g("set size 1,0.47")("set origin 0,0")("set ylabel 'mean time per registration (ms)'")("set logscale y");
  g("set autoscale y")("set key outside right")("plot " + curves_of(5, "linespoints lw 2 pt 7", true));
  g("unset multiplot");
  try {
    plot::render(png, g, {.width_px = o.width_px, .height_px = o.height_px});
  } catch (const std::exception&) {  // gnuplot missing or failing, unwritable folder
    return false;
  }
  return true;
}

}  // namespace geotrack::app
