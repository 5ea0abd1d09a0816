// SPDX-License-Identifier: MIT
/// @file The analysis figures of paper §4.1 from a dataset CSV: trajectories over the orthophoto
/// coloured by class, speed and acceleration distributions per class, the class distribution,
/// length and width distributions per class, space-time diagrams per road section and lane; and
/// the tracker comparison of §3.3 (trajectory-length distributions and their KL divergence).
#pragma once

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "geotrack/core/dataset.hpp"
#include "geotrack/traffic/space_time.hpp"
#include "geotrack/metrics/distribution.hpp"
#include "plot/gnuplot.hpp"

namespace geotrack::cli::plot {

using NameFn = std::function<std::string(ClassId)>;

/// Row indices of each vehicle, in file order (rows of one vehicle keep their order).
[[nodiscard]] inline std::map<TrackId, std::vector<std::size_t>> rows_by_vehicle(const traffic::DatasetTable& t) {
  std::map<TrackId, std::vector<std::size_t>> out;
  for (std::size_t i = 0; i < t.size(); ++i) out[t.vehicle_id[i]].push_back(i);
  return out;
}

using traffic::row_times_s;

/// Trajectories in orthophoto pixels over an optional background image (the orthophoto cut-out
/// whose pixels Ortho_X/Ortho_Y refer to), one colour per class (Fig. tracking_and_trajectory_illustration).
/// The background is downscaled with OpenCV to at most `max_background_px` on its long side.
inline void trajectories_figure(const std::filesystem::path& png, const traffic::DatasetTable& t, const NameFn& name,
                                const std::filesystem::path& background, int max_background_px, const Output& out) {
  const auto vehicles = rows_by_vehicle(t);
  std::map<ClassId, std::size_t> n_per_class;
  Script s;
  std::map<ClassId, bool> started;
  std::map<ClassId, std::string> blocks;
  for (const auto& [id, rows] : vehicles) {
    const ClassId c = t.vehicle_class[rows.front()];
    ++n_per_class[c];
    std::string& b = blocks[c];
    char buf[64];
    for (const auto i : rows) {
      if (!std::isfinite(t.ortho_x[i]) || !std::isfinite(t.ortho_y[i])) continue;
      std::snprintf(buf, sizeof buf, "%.1f %.1f\n", t.ortho_x[i], t.ortho_y[i]);
      b += buf;
    }
    b += "\n";
  }
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (std::isfinite(t.ortho_x[i]) && std::isfinite(t.ortho_y[i]))
      x0 = std::min(x0, t.ortho_x[i]), x1 = std::max(x1, t.ortho_x[i]), y0 = std::min(y0, t.ortho_y[i]),
      y1 = std::max(y1, t.ortho_y[i]);
  const double pad = 0.03 * std::max(x1 - x0, y1 - y0);
  x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;
  std::string plot = "plot ";
  std::filesystem::path bg_tmp;
  if (!background.empty()) {
    const cv::Mat img = cv::imread(background.string(), cv::IMREAD_COLOR);
    if (img.empty()) throw make_error({background.string()}, "cannot read the background image");
    const double f = std::max(1.0, static_cast<double>(std::max(img.cols, img.rows)) / max_background_px);
    cv::Mat small;
    cv::resize(img, small, cv::Size(), 1.0 / f, 1.0 / f, cv::INTER_AREA);
    if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path());
    bg_tmp = std::filesystem::path(png).replace_extension(".background.tmp.png");
    if (!cv::imwrite(bg_tmp.string(), small)) throw make_error({bg_tmp.string()}, "cannot write the scaled background");
    char buf[256];
    // gnuplot puts the first image row at y = origin and grows y upward; with the y axis reversed
    // (image convention) `flipy` keeps the picture upright.
    std::snprintf(buf, sizeof buf, "%s binary filetype=png dx=%.6f dy=%.6f flipy origin=(0,0) with rgbimage notitle, ",
                  quote(bg_tmp.string()).c_str(), f, f);
    plot += buf;
    x0 = std::min(x0, 0.0), y0 = std::min(y0, 0.0);
    x1 = std::max(x1, img.cols * 1.0), y1 = std::max(y1, img.rows * 1.0);
  }
  for (const auto& [c, b] : blocks) {
    s.begin_block("c" + std::to_string(c)).raw(b).end_block();
    plot += "$c" + std::to_string(c) + " with lines lw 1 lc rgb '" + class_color(c) + "' title " +
            quote(name(c) + " (" + std::to_string(n_per_class[c]) + ")") + ", ";
  }
  plot += "NaN notitle";
  char rng[160];
  std::snprintf(rng, sizeof rng, "set xrange [%.1f:%.1f]\nset yrange [%.1f:%.1f]", x0, x1, y1, y0);
  s("set title " + quote(std::to_string(vehicles.size()) + " trajectories (orthophoto px)"))(rng)("set size ratio -1")(
      "set xlabel 'Ortho X (px)'")("set ylabel 'Ortho Y (px)'")("set key outside right top")(plot);
  try {
    render(png, s, out);
  } catch (...) {
    if (!bg_tmp.empty()) std::filesystem::remove(bg_tmp);
    throw;
  }
  if (!bg_tmp.empty()) std::filesystem::remove(bg_tmp);
}

/// Appends data block `$name` with the density histogram (bin centre, density per class) of
/// values[c]; returns the plot clause list for it (one `histeps` line per class).
inline std::string density_block(Script& s, const std::string& block,
                                 const std::map<ClassId, std::vector<double>>& values, double lo, double hi, double bin,
                                 const NameFn& name, const std::string& title_suffix) {
  const auto nb = static_cast<std::size_t>(std::max(1.0, std::ceil((hi - lo) / bin)));
  const metrics::Bins bins{lo, lo + static_cast<double>(nb) * bin, nb};
  std::vector<std::vector<double>> cols;
  std::vector<ClassId> classes;
  for (const auto& [c, v] : values) {
    auto h = metrics::histogram(v, bins);
    const double n = std::accumulate(h.begin(), h.end(), 0.0);
    for (auto& x : h) x = n > 0 ? x / (n * bin) : 0.0;
    cols.push_back(std::move(h));
    classes.push_back(c);
  }
  s.begin_block(block);
  for (std::size_t i = 0; i < nb; ++i) {
    std::string r = std::to_string(bins.center(i));
    for (const auto& c : cols) r += " " + std::to_string(c[i]);
    s.row(r);
  }
  s.end_block();
  std::string plot;
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const auto& v = values.at(classes[k]);
    plot += (k ? ", " : "") + std::string("$") + block + " using 1:" + std::to_string(k + 2) +
            " with histeps lw 2 lc rgb '" + class_color(classes[k]) + "' title " +
            quote(name(classes[k]) + " (n=" + std::to_string(v.size()) + title_suffix + ")");
  }
  return plot.empty() ? "NaN notitle" : plot;
}

[[nodiscard]] inline double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/// Speed (km/h, values < 1 km/h left out as in the paper) and acceleration (m/s^2) distributions
/// per class over all trajectory points (Fig. speed_acc_distributions, left).
inline void speed_acc_figure(const std::filesystem::path& png, const traffic::DatasetTable& t, const NameFn& name,
                             const Output& out) {
  std::map<ClassId, std::vector<double>> v, a;
  double vmax = 10, amin = -1, amax = 1;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const ClassId c = t.vehicle_class[i];
    if (std::isfinite(t.speed_kmh[i]) && t.speed_kmh[i] >= 1)
      v[c].push_back(t.speed_kmh[i]), vmax = std::max(vmax, t.speed_kmh[i]);
    if (std::isfinite(t.accel_mps2[i]))
      a[c].push_back(t.accel_mps2[i]), amin = std::min(amin, t.accel_mps2[i]), amax = std::max(amax, t.accel_mps2[i]);
  }
  Script s;
  const std::string pv = density_block(s, "speed", v, 0, std::ceil(vmax / 2) * 2, 2.0, name, " pts");
  const double alim = std::ceil(std::max(-amin, amax) * 2) / 2;
  const std::string pa = density_block(s, "acc", a, -alim, alim, 0.1, name, " pts");
  s("set multiplot layout 1,2 title 'Speed and acceleration per class (all trajectory points)'")("set grid")(
      "set key top right")("set xlabel 'Speed (km/h), >= 1 km/h'")("set ylabel 'Density'")("plot " + pv)(
      "set xlabel 'Acceleration (m/s^2)'")("plot " + pa)("unset multiplot");
  render(png, s, out);
}

/// Number of vehicles (unique IDs) per class, with percentages (Fig. speed_acc_distributions, right).
inline void class_distribution_figure(const std::filesystem::path& png, const traffic::DatasetTable& t,
                                      const NameFn& name, const Output& out) {
  std::map<ClassId, std::size_t> n;
  const auto vehicles = rows_by_vehicle(t);
  for (const auto& [id, rows] : vehicles) ++n[t.vehicle_class[rows.front()]];
  Script s;
  s.begin_block("cls");
  std::size_t k = 0;
  std::string xt = "set xtics (";
  for (const auto& [c, cnt] : n) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%zu %zu 0x%s \"%zu (%.1f %%)\"", k, cnt, class_color(c).substr(1).c_str(), cnt,
                  100.0 * static_cast<double>(cnt) / static_cast<double>(vehicles.size()));
    s.row(buf);
    xt += (k ? ", " : "") + quote(name(c)) + " " + std::to_string(k);
    ++k;
  }
  s.end_block();
  s("set title " + quote("Vehicle classes (" + std::to_string(vehicles.size()) + " vehicles)"))(xt + ")")(
      "set style fill solid 0.85 border -1")("set boxwidth 0.6")("set yrange [0:*]")("set offsets 0.5, 0.5, 0, 0")(
      "set ylabel 'Vehicles'")("set grid ytics")("unset key")("set logscale y")("set yrange [0.8:*]")(
      "plot $cls using 1:2:3 with boxes lc rgb variable, $cls using 1:2:4 with labels offset 0,0.8");
  render(png, s, out);
}

/// Length and width distributions per class over vehicles (Fig. dimension_distributions).
inline void dimensions_figure(const std::filesystem::path& png, const traffic::DatasetTable& t, const NameFn& name,
                              const Output& out) {
  std::map<ClassId, std::vector<double>> len, wid;
  double lmax = 5, wmax = 2;
  for (const auto& [id, rows] : rows_by_vehicle(t)) {
    const auto i = rows.front();
    const ClassId c = t.vehicle_class[i];
    if (std::isfinite(t.length_m[i])) len[c].push_back(t.length_m[i]), lmax = std::max(lmax, t.length_m[i]);
    if (std::isfinite(t.width_m[i])) wid[c].push_back(t.width_m[i]), wmax = std::max(wmax, t.width_m[i]);
  }
  auto with_median = [&](const std::map<ClassId, std::vector<double>>& m) {
    return [&m, &name](ClassId c) {
      char b[96];
      std::snprintf(b, sizeof b, "%s, median %.2f m", name(c).c_str(), median(m.at(c)));
      return std::string(b);
    };
  };
  Script s;
  const std::string pl = density_block(s, "len", len, 0, std::ceil(lmax + 0.5), 0.25, with_median(len), " vehicles");
  const std::string pw = density_block(s, "wid", wid, 0, std::ceil(wmax + 0.25), 0.1, with_median(wid), " vehicles");
  s("set multiplot layout 1,2 title 'Estimated vehicle dimensions per class'")("set grid")("set key top right")(
      "set xlabel 'Length (m)'")("set ylabel 'Density'")("plot " + pl)("set xlabel 'Width (m)'")("plot " +
                                                                                                 pw)("unset multiplot");
  render(png, s, out);
}

using traffic::principal_direction;

/// Space-time diagrams: one figure per road section, one panel per lane; distance (m) along the
/// section's principal direction (PCA of the section's Local_X/Y points, oriented in the mean
/// direction of travel, 0 at the section's first point) against time (s), coloured by speed
/// (Fig. st_diagram). Without Road_Section/Lane_Number: one figure, each trajectory's distance
/// along its own principal direction from its first point. Returns the files written.
inline std::vector<std::filesystem::path> st_figures(const std::filesystem::path& dir, const traffic::DatasetTable& t,
                                                     double fps, const Output& out) {
  const auto time = row_times_s(t, fps);
  const auto vehicles = rows_by_vehicle(t);
  std::vector<std::filesystem::path> written;
  auto finite = [&](std::size_t i) { return std::isfinite(t.local_x[i]) && std::isfinite(t.local_y[i]); };
  const std::string palette =
      "set palette defined (0 '#d7191c', 10 '#fdae61', 25 '#ffffbf', 40 '#abd9e9', 60 '#2c7bb6')";
  if (!t.has_road) {
    Script s;
    s.begin_block("st");
    char buf[96];
    for (const auto& [id, rows] : vehicles) {
      std::vector<std::array<double, 2>> pts;
      for (const auto i : rows)
        if (finite(i)) pts.push_back({t.local_x[i], t.local_y[i]});
      if (pts.size() < 2) continue;
      const auto u = principal_direction(pts, {pts.back()[0] - pts.front()[0], pts.back()[1] - pts.front()[1]});
      for (const auto i : rows) {
        if (!finite(i)) continue;
        const double d = (t.local_x[i] - pts.front()[0]) * u[0] + (t.local_y[i] - pts.front()[1]) * u[1];
        std::snprintf(buf, sizeof buf, "%.3f %.2f %.1f", time[i], d,
                      std::isfinite(t.speed_kmh[i]) ? t.speed_kmh[i] : 0.0);
        s.row(buf);
      }
      s.row("");
    }
    s.end_block();
    s("set title 'Space-time diagram (no road sections: distance along each trajectory''s principal direction)'")(
        "set xlabel 'Time (s)'")("set ylabel 'Distance (m)'")("set cblabel 'Speed (km/h)'")(
        palette)("set cbrange [0:60]")("set grid")("unset key")("plot $st using 1:2:3 with lines lw 1.2 lc palette z");
    const auto p = dir / "st_diagram.png";
    render(p, s, out);
    written.push_back(p);
    return written;
  }
  std::map<std::string, std::vector<std::size_t>> by_section;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (!t.road_section[i].empty() && t.lane[i] != traffic::kNoLane && finite(i))
      by_section[t.road_section[i]].push_back(i);
  for (const auto& [sec, rows] : by_section) {
    std::vector<std::array<double, 2>> pts;
    for (const auto i : rows) pts.push_back({t.local_x[i], t.local_y[i]});
    // Mean displacement of the vehicles in the section.
    std::map<TrackId, std::pair<std::size_t, std::size_t>> span;
    for (const auto i : rows) {
      auto [it, fresh] = span.try_emplace(t.vehicle_id[i], i, i);
      if (!fresh) it->second.second = i;
    }
    std::array<double, 2> travel{0, 0};
    for (const auto& [id, ab] : span)
      travel[0] += t.local_x[ab.second] - t.local_x[ab.first], travel[1] += t.local_y[ab.second] - t.local_y[ab.first];
    const auto u = principal_direction(pts, travel);
    double dmin = 1e300;
    for (const auto& p : pts) dmin = std::min(dmin, p[0] * u[0] + p[1] * u[1]);
    std::map<std::int64_t, std::vector<std::size_t>> by_lane;
    for (const auto i : rows) by_lane[t.lane[i]].push_back(i);
    Script s;
    std::size_t k = 0;
    for (const auto& [lane, lr] : by_lane) {
      s.begin_block("l" + std::to_string(k++));
      // Rows are in file order; group by vehicle so each trajectory is one line, broken at gaps.
      std::map<TrackId, std::vector<std::size_t>> per;
      for (const auto i : lr) per[t.vehicle_id[i]].push_back(i);
      char buf[96];
      for (const auto& [id, vr] : per) {
        for (std::size_t j = 0; j < vr.size(); ++j) {
          const auto i = vr[j];
          if (j > 0 && t.frame[i] - t.frame[vr[j - 1]] > 1) s.row("");
          std::snprintf(buf, sizeof buf, "%.3f %.2f %.1f", time[i], t.local_x[i] * u[0] + t.local_y[i] * u[1] - dmin,
                        std::isfinite(t.speed_kmh[i]) ? t.speed_kmh[i] : 0.0);
          s.row(buf);
        }
        s.row("");
      }
      s.end_block();
    }
    s("set multiplot layout " + std::to_string(by_lane.size()) + ",1 title " +
      quote("Space-time diagram, road section " + sec + " (distance along the section's principal direction)") +
      " noenhanced")(palette)("set cbrange [0:60]")("set cblabel 'Speed (km/h)'")("set grid")("unset key")(
        "set ylabel 'm'")("set lmargin 10")("set rmargin 14");
    k = 0;
    for (const auto& [lane, lr] : by_lane) {
      if (k + 1 == by_lane.size()) s("set xlabel 'Time (s)'");
      s("set label 1 " + quote("Lane " + std::to_string(lane)) + " at graph 0.01, graph 0.85 front")(
          "plot $l" + std::to_string(k) + " using 1:2:3 with lines lw 1.2 lc palette z");
      ++k;
    }
    s("unset multiplot");
    Output o = out;
    o.height_px =
        std::max(out.height_px, static_cast<int>((160.0 * static_cast<double>(by_lane.size()) + 80) * out.font_scale));
    std::string safe = sec;
    for (auto& ch : safe)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-') ch = '_';
    const auto p = dir / ("st_diagram_" + safe + ".png");
    render(p, s, o);
    written.push_back(p);
  }
  return written;
}

/// Overlaid trajectory-length distributions of N >= 2 tracker outputs on shared bins (paper §3.3
/// compares two). Returns KL(output i || output 0) for every i (0 for the first); with two
/// outputs the title carries KL(A || B) as before.
inline std::vector<double> compare_figure(const std::filesystem::path& png,
                                          const std::vector<std::vector<double>>& lengths,
                                          const std::vector<std::string>& labels, const std::string& unit,
                                          std::size_t bins_count, double pseudo_count, const Output& out) {
  std::vector<double> all;
  for (const auto& v : lengths) all.insert(all.end(), v.begin(), v.end());
  const auto bins = metrics::shared_bins(all, all, bins_count);
  std::vector<std::vector<double>> h;
  for (const auto& v : lengths) h.push_back(metrics::histogram(v, bins));
  std::vector<double> kl(lengths.size(), 0.0);
  for (std::size_t i = 1; i < lengths.size(); ++i) kl[i] = metrics::kl_divergence(h[i], h[0], pseudo_count);
  static const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                  "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  Script s;
  s.begin_block("h");
  for (std::size_t b = 0; b < bins.count; ++b) {
    std::string row = std::to_string(bins.center(b));
    for (std::size_t i = 0; i < lengths.size(); ++i)
      row += " " + std::to_string(h[i][b] / std::max(1.0, static_cast<double>(lengths[i].size())));
    s.row(row);
  }
  s.end_block();
  char title[512];
  if (lengths.size() == 2)
    std::snprintf(title, sizeof title, "Trajectory lengths: KL(%s || %s) = %.4g nats, %zu vs %zu trajectories",
                  labels[0].c_str(), labels[1].c_str(), metrics::kl_divergence(h[0], h[1], pseudo_count),
                  lengths[0].size(), lengths[1].size());
  else
    std::snprintf(title, sizeof title, "Trajectory lengths of %zu tracker outputs (KL of each vs %s in the key)",
                  lengths.size(), labels[0].c_str());
  s("set title " + quote(title) + " noenhanced")("set xlabel " + quote("Trajectory length (" + unit + ")"))(
      "set ylabel 'Fraction of trajectories'")("set grid")("set key top right noenhanced")(
      "set style fill transparent solid 0.25 noborder")("set boxwidth " + std::to_string(bins.width()));
  std::string plot = "plot ";
  for (std::size_t i = 0; i < lengths.size(); ++i) {
    const std::string c = colours[i % 8], col = std::to_string(i + 2);
    char key[256];
    if (lengths.size() == 2 || i == 0)
      std::snprintf(key, sizeof key, "%s (%zu)", labels[i].c_str(), lengths[i].size());
    else
      std::snprintf(key, sizeof key, "%s (%zu, KL %.3g)", labels[i].c_str(), lengths[i].size(), kl[i]);
    if (i > 0) plot += ", ";
    plot += "$h using 1:" + col + " with boxes lc rgb '" + c + "' notitle, $h using 1:" + col +
            " with histeps lw 2 lc rgb '" + c + "' title " + quote(key);
  }
  s(plot);
  render(png, s, out);
  return kl;
}

}  // namespace geotrack::cli::plot
