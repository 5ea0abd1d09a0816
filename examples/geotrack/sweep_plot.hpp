// SPDX-License-Identifier: MIT
/// @file The campaign's figure (paper §3.4.3): HEA and MIoU (top) and mean registration time
/// (bottom) against the varied parameter, one curve per detector, drawn by gnuplot through a
/// pipe into a PNG (written to a temporary name and renamed into place).
#pragma once

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geotrack/campaign/results.hpp"

namespace geotrack::cli {

struct SweepPlotOptions {
  double hea_epsilon_px = 1.0;   ///< HEA threshold of the top-left panel
  std::string title;             ///< figure title ("" = none)
  int width_px = 1400, height_px = 900;
};

/// The parameter that varies across the results (other than the detector): its key, or "" when
/// none varies (then the run number is the x axis).
[[nodiscard]] inline std::string varied_parameter(const std::vector<std::pair<int, campaign::CombinationResult>>& runs) {
  if (runs.empty()) return "";
  for (const auto& [k, v] : runs.front().second.params.items()) {
    if (k == "detector_name") continue;
    for (const auto& [run, r] : runs)
      if (r.params.contains(k) && r.params[k] != v && r.params[k].is_number()) return k;
  }
  return "";
}

/// Draws the figure. @return false (and writes nothing) when gnuplot is not available or fails.
inline bool plot_sweep(const std::vector<std::pair<int, campaign::CombinationResult>>& runs,
                       const std::filesystem::path& png, const SweepPlotOptions& o = {}) {
  if (runs.empty()) return false;
  const std::string key = varied_parameter(runs);
  std::map<std::string, std::vector<std::array<double, 5>>> curves;  // detector -> (x, hea, miou, miou_min, time_ms)
  std::vector<std::string> order;
  for (const auto& [run, r] : runs) {
    const std::string det = r.params.contains("detector_name") ? campaign::param_text(r.params["detector_name"]) : "all";
    if (!curves.count(det)) order.push_back(det);
    const campaign::Summary s = campaign::summarize(r, {o.hea_epsilon_px});
    const double x = key.empty() ? run : r.params[key].get<double>();
    curves[det].push_back({x, s.hea[0], s.miou_mean, s.miou_min, s.mean_time_s * 1e3});
  }
  std::filesystem::path tmp = png;
  tmp += ".tmp.png";
  FILE* g = ::popen("gnuplot 2>/dev/null", "w");
  if (!g) return false;
  const std::string xl = key.empty() ? "run" : key;
  std::fprintf(g, "set terminal pngcairo noenhanced size %d,%d font 'Sans,11'\nset output '%s'\n", o.width_px, o.height_px,
               tmp.string().c_str());
  for (const auto& det : order) {
    std::fprintf(g, "$%s << EOD\n", det.c_str());
    for (const auto& p : curves[det]) std::fprintf(g, "%.10g %.10g %.10g %.10g %.10g\n", p[0], p[1], p[2], p[3], p[4]);
    std::fprintf(g, "EOD\n");
  }
  auto plot_cmd = [&](int col, const char* extra) {
    std::string s = "plot ";
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (i) s += ", ";
      s += "$" + order[i] + " using 1:" + std::to_string(col) + " with linespoints lw 2 pt 7 lc " +
           std::to_string(i + 1) + " title '" + order[i] + "'" + extra;
    }
    return s + "\n";
  };
  std::fprintf(g, "set multiplot%s%s%s\nset grid\nset key bottom right\n",
               o.title.empty() ? "" : " title '", o.title.c_str(), o.title.empty() ? "" : "'");
  std::fprintf(g, "set size 0.5,0.5\nset origin 0,0.47\nset xlabel '%s' noenhanced\nset ylabel 'HEA (eps = %g px)'\nset yrange [0:1.02]\n",
               xl.c_str(), o.hea_epsilon_px);
  std::fputs(plot_cmd(2, "").c_str(), g);
  std::fprintf(g, "set origin 0.5,0.47\nset ylabel 'MIoU (mean; dashed: min)'\n");
  std::string miou = plot_cmd(3, "");
  miou.pop_back();
  for (std::size_t i = 0; i < order.size(); ++i)
    miou += ", $" + order[i] + " using 1:4 with lines dt 2 lc " + std::to_string(i + 1) + " notitle";
  std::fputs((miou + "\n").c_str(), g);
  std::fprintf(g, "set size 1,0.47\nset origin 0,0\nset ylabel 'mean time per registration (ms)'\nset logscale y\n"
                  "set autoscale y\nset key outside right\n");
  std::fputs(plot_cmd(5, "").c_str(), g);
  std::fprintf(g, "unset multiplot\nset output\n");
  const int rc = ::pclose(g);
  std::error_code ec;
  if (rc != 0 || !std::filesystem::exists(tmp) || std::filesystem::file_size(tmp, ec) == 0) {
    std::filesystem::remove(tmp, ec);
    return false;
  }
  std::filesystem::rename(tmp, png, ec);
  return !ec;
}

}  // namespace geotrack::cli
