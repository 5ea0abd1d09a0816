// SPDX-License-Identifier: MIT
/// @file The measures' figures, drawn by gnuplot (app/gnuplot.hpp): the queue of every approach
/// over time (back of queue and queued vehicles, the green starts marked) and the discharge
/// headways by queue position (each queued vehicle's, their mean per position and each lane's
/// saturation headway), the OD matrix, the fundamental diagram of Edie's cells and the conflict map
/// (the conflicts over the trajectories and the gates).
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geotrack/app/gnuplot.hpp"
#include "geotrack/measures/conflicts.hpp"
#include "geotrack/measures/edie.hpp"
#include "geotrack/measures/queues.hpp"
#include "geotrack/measures/signals.hpp"
#include "geotrack/measures/tables.hpp"

namespace geotrack::app {

/// The figures' size.
struct MeasuresPlotOptions {
  int width_px = 1600;        ///< PNG width (px)
  int panel_height_px = 260;  ///< PNG height per approach (px)
  bool svg = false;           ///< also write the .svg beside each PNG
};

/// `queues.png`: one panel per approach, the back of queue (m, left axis) and the queued vehicles
/// (right axis) against time, the green starts as vertical lines.
/// @throws Error when gnuplot is missing or fails.
inline void plot_queues(const std::filesystem::path& png, const measures::Queues& q, const measures::SignalTimings& t,
                        const std::vector<measures::Gate>& gates, const MeasuresPlotOptions& o = {}) {
  plot::Script g;
  const auto n = static_cast<int>(q.approaches.size());
  g("set multiplot layout " + std::to_string(std::max(n, 1)) + ",1 title 'Queues per approach'");
  g("set grid")("set key top left")("set ylabel 'back of queue (m)'")("set y2label 'queued vehicles'");
  g("set ytics nomirror")("set y2tics")("set yrange [0:*]")("set y2range [0:*]");
  for (int a = 0; a < n; ++a) {
    const int gate = q.approaches[static_cast<std::size_t>(a)].gate;
    g.begin_block("q" + std::to_string(a));
    for (const auto& s : q.samples)
      if (s.gate == gate) g.row(s.time_s, s.back_m, s.vehicles);
    g.end_block();
    g("unset arrow");
    for (const auto& gs : t.greens)
      if (gs.gate == gate && std::isfinite(gs.start_s))
        g("set arrow from " + std::to_string(gs.start_s) + ", graph 0 to " + std::to_string(gs.start_s) +
          ", graph 1 nohead lc rgb '#2ca02c' dt 2");
    g("set title " + plot::quote("approach " + measures::detail::approach_name(gates, gate)) + " noenhanced");
    if (a + 1 == n) g("set xlabel 'time (s); dashed: green starts'");
    g("plot $q" + std::to_string(a) + " using 1:2 with steps lw 2 lc rgb '#1f77b4' title 'back of queue', $q" +
      std::to_string(a) + " using 1:3 axes x1y2 with steps lc rgb '#d62728' title 'vehicles'");
  }
  g("unset multiplot");
  plot::render(png, g, {.width_px = o.width_px, .height_px = o.panel_height_px * std::max(n, 1) + 60, .svg = o.svg});
}

/// `discharge_headways.png`: per approach the headway of each queued vehicle against its queue
/// position (points), their mean per position (line) and each lane's saturation headway (dashed).
/// @throws Error when gnuplot is missing or fails.
inline void plot_discharge_headways(const std::filesystem::path& png, const measures::SignalTimings& t,
                                    const std::vector<measures::Gate>& gates, const MeasuresPlotOptions& o = {}) {
  std::vector<int> approach;
  for (const auto& x : t.discharges)
    if (std::find(approach.begin(), approach.end(), x.gate) == approach.end()) approach.push_back(x.gate);
  std::sort(approach.begin(), approach.end());
  const auto n = static_cast<int>(approach.size());
  plot::Script g;
  g("set multiplot layout 1," + std::to_string(std::max(n, 1)) + " title 'Discharge headways'");
  g("set grid")("set xtics 1")("set xlabel 'queue position'")("set ylabel 'headway (s)'")("set yrange [0:*]")(
      "set key top right");
  for (int a = 0; a < n; ++a) {
    const int gate = approach[static_cast<std::size_t>(a)];
    std::map<int, std::pair<double, int>> mean;  // position -> (sum, n)
    g.begin_block("h" + std::to_string(a));
    for (const auto& x : t.discharges)
      if (x.gate == gate && std::isfinite(x.headway_s)) {
        g.row(x.position, x.headway_s);
        mean[x.position].first += x.headway_s, ++mean[x.position].second;
      }
    g.end_block();
    g.begin_block("m" + std::to_string(a));
    for (const auto& [p, sn] : mean) g.row(p, sn.first / sn.second);
    g.end_block();
    std::string sat;
    for (const auto& l : t.lanes)
      if (l.gate == gate && std::isfinite(l.saturation_headway_s))
        sat += ", " + std::to_string(l.saturation_headway_s) + " with lines dt 2 title " +
               plot::quote("lane " + std::to_string(l.lane) + " saturation");
    g("set title " + plot::quote("approach " + measures::detail::approach_name(gates, gate)) + " noenhanced");
    g("plot $h" + std::to_string(a) + " using 1:2 with points pt 7 ps 0.5 lc rgb '#7f7f7f' title 'vehicles', $m" +
      std::to_string(a) + " using 1:2 with linespoints lw 2 pt 5 lc rgb '#1f77b4' title 'mean'" + sat);
  }
  g("unset multiplot");
  plot::render(png, g, {.width_px = o.width_px, .height_px = 520, .svg = o.svg});
}

/// `od_matrix.png`: the OD matrix over the whole recording as a heat map, entry gates down,
/// exit gates across, the vehicles written in each cell (the partial row and column included).
/// @throws Error when gnuplot is missing or fails.
inline void plot_od_matrix(const std::filesystem::path& png, const measures::Counts& c,
                           const std::vector<measures::Gate>& gates, const MeasuresPlotOptions& o = {}) {
  const measures::OdTable t = measures::od_table(c, gates);
  const std::size_t n = t.rows.size() - 1, m = t.columns.size() - 1;  // without the totals
  plot::Script g;
  g("set title 'OD matrix (" + std::to_string(c.complete) + " complete journeys)' noenhanced");
  g("set xlabel 'exit'")("set ylabel 'entry'")("set yrange [" + std::to_string(n) + "-0.5:-0.5]");
  g("set xrange [-0.5:" + std::to_string(m) + "-0.5]")("set palette defined (0 '#ffffff', 1 '#6baed6', 2 '#08306b')");
  g("set cblabel 'vehicles'")("set tics scale 0");
  std::string xt = "set xtics (", yt = "set ytics (";
  for (std::size_t k = 0; k < m; ++k) xt += (k ? ", " : "") + plot::quote(t.columns[k]) + " " + std::to_string(k);
  for (std::size_t k = 0; k < n; ++k) yt += (k ? ", " : "") + plot::quote(t.rows[k]) + " " + std::to_string(k);
  g(xt + ") noenhanced")(yt + ") noenhanced");
  g.begin_block("od");
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t k = 0; k < m; ++k) g.row(k, r, t.vehicles[r][k]);
  g.end_block();
  g("plot $od using 1:2:3 with image notitle, $od using 1:2:(sprintf('%d', $3)) with labels notitle");
  const int side = std::min(o.width_px, 300 + 110 * static_cast<int>(std::max(n, m)));
  plot::render(png, g, {.width_px = side + 200, .height_px = side, .svg = o.svg});
}

/// `fundamental_diagram.png`: Edie's flow against density (left) and speed against density
/// (right) of every section and interval with vehicles, a colour per section.
/// @throws Error when gnuplot is missing or fails.
inline void plot_fundamental_diagram(const std::filesystem::path& png, const std::vector<measures::EdieCell>& cells,
                                     double bin_s, const MeasuresPlotOptions& o = {}) {
  std::vector<std::string> names;
  for (const auto& e : cells)
    if (std::find(names.begin(), names.end(), e.name) == names.end()) names.push_back(e.name);
  plot::Script g;
  g("set multiplot layout 1,2 title 'Fundamental diagram: Edie cells of " + value_text(bin_s) +
    " s per section' noenhanced");
  g("set grid")("set key top right noenhanced")("set xlabel 'density (veh/km)'")("set xrange [0:*]")(
      "set yrange [0:*]");
  for (std::size_t k = 0; k < names.size(); ++k) {
    g.begin_block("s" + std::to_string(k));
    for (const auto& e : cells)
      if (e.name == names[k] && e.time_s > 0) g.row(e.density_veh_km(), e.flow_veh_h(), e.speed_kmh());
    g.end_block();
  }
  for (const int col : {2, 3}) {
    g(col == 2 ? "set ylabel 'flow (veh/h)'" : "set ylabel 'space-mean speed (km/h)'");
    std::string plot = "plot";
    for (std::size_t k = 0; k < names.size(); ++k)
      plot += std::string(k ? "," : "") + " $s" + std::to_string(k) + " using 1:" + std::to_string(col) +
              " with points pt 7 ps 0.6 title " + plot::quote(names[k]);
    g(names.empty() ? "plot 0 notitle" : plot);
  }
  g("unset multiplot");
  plot::render(png, g, {.width_px = o.width_px, .height_px = 620, .svg = o.svg});
}

/// `conflicts.png`: the site in the local CRS, the trajectories in grey (every `stride`-th row),
/// the gates, and each conflict as a point coloured by type, larger the more severe.
/// @throws Error when gnuplot is missing or fails.
inline void plot_conflict_map(const std::filesystem::path& png, const DatasetTable& d, const measures::Conflicts& cs,
                              const std::vector<measures::Gate>& gates, const MeasuresPlotOptions& o = {},
                              std::size_t stride = 10) {
  plot::Script g;
  g("set title 'Conflicts (" + std::to_string(cs.list.size()) + "): TTC <= " + value_text(cs.options.ttc_s) +
    " s or PET <= " + value_text(cs.options.pet_s) + " s' noenhanced");
  g("set size ratio -1")("set grid")("set key top left opaque box")("set xlabel 'x (m, local CRS)'")(
      "set ylabel 'y (m)'");
  g.begin_block("t");
  for (std::size_t i = 0; i < d.size(); i += std::max<std::size_t>(stride, 1))
    if (std::isfinite(d.local_x[i]) && std::isfinite(d.local_y[i])) g.row(d.local_x[i], d.local_y[i]);
  g.end_block();
  g.begin_block("g");
  for (const auto& gate : gates) {
    for (const Vec2& p : gate.points) g.row(p.x(), p.y());
    if (gate.kind == measures::GateKind::zone) g.row(gate.points.front().x(), gate.points.front().y());
    g.raw("\n");
  }
  g.end_block();
  std::string plot =
      "plot $t using 1:2 with points pt 7 ps 0.15 lc rgb '#c0c0c0' notitle, "
      "$g using 1:2 with lines lw 2 lc rgb '#555555' title 'gates'";
  const std::pair<measures::ConflictType, const char*> types[] = {{measures::ConflictType::rear_end, "#1f77b4"},
                                                                  {measures::ConflictType::lane_change, "#ff7f0e"},
                                                                  {measures::ConflictType::crossing, "#d62728"}};
  for (const auto& [type, colour] : types) {
    const std::string name = std::string("c") + measures::to_string(type);
    std::string label = measures::to_string(type);
    std::replace(label.begin(), label.end(), '_', ' ');
    g.begin_block(name);
    for (const auto& c : cs.list)
      if (c.type == type) g.row(c.position_m.x(), c.position_m.y(), 0.8 + 0.6 * static_cast<int>(c.severity));
    g.end_block();
    plot += ", $" + name + " using 1:2:3 with points pt 7 ps variable lc rgb '" + colour + "' title " +
            plot::quote(label + " (" + std::to_string(cs.count(type)) + ")");
  }
  g(plot);
  plot::render(png, g, {.width_px = o.width_px, .height_px = o.width_px * 3 / 4, .svg = o.svg});
}

}  // namespace geotrack::app
