// SPDX-License-Identifier: MIT
/// @file `geotrack plot`: the paper's analysis figures (§4.1) from a dataset CSV, and the tracker
/// comparison of §3.3 from two tracker outputs (trajectory-length distributions, KL divergence).
/// Figures are drawn by gnuplot (pngcairo, optional SVG) through a pipe.
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "command.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "plot/dataset_figures.hpp"

namespace cmd_plot {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

struct PlotArgs {
  std::string csv;
  std::string background;
  std::string out = "figures";
  bool svg = false;
  double fps = 29.97002997;
  std::vector<std::string> only;
  std::vector<std::string> compare;
  std::string labels;
  std::string length_unit = "points";
  std::size_t bins = 40;
  int max_background_px = 2400;
  std::string names;
  double scale = 1.0;
  double pseudo_count = 0.5;
  double min_length = 0;
};

/// Trajectory lengths per ID of a dataset CSV (header with Vehicle_ID), or of a text track file
/// whose first two comma/blank-separated columns are frame and ID (geo-trax track file, MOT output).
std::vector<double> trajectory_lengths(const fs::path& path, const std::string& unit, double fps) {
  std::vector<double> out;
  {
    io::LineReader r(path);
    std::string_view first;
    if (r.next(first) && first.find("Vehicle_ID") != std::string_view::npos) {
      const auto t = io::read_dataset(path);
      for (const auto& [id, rows] : cli::plot::rows_by_vehicle(t)) {
        if (unit == "points")
          out.push_back(static_cast<double>(rows.size()));
        else if (unit == "s")
          out.push_back(static_cast<double>(t.frame[rows.back()] - t.frame[rows.front()] + 1) / fps);
        else {
          double d = 0;
          for (std::size_t j = 1; j < rows.size(); ++j) {
            const double step =
                std::hypot(t.local_x[rows[j]] - t.local_x[rows[j - 1]], t.local_y[rows[j]] - t.local_y[rows[j - 1]]);
            if (std::isfinite(step)) d += step;
          }
          out.push_back(d);
        }
      }
      return out;
    }
  }
  if (unit == "m")
    throw make_error({path.string()}, "--length-unit m needs a dataset CSV (a track file has no metric coordinates)");
  io::LineReader r(path);
  std::string_view line;
  std::map<std::int64_t, std::pair<std::int64_t, std::int64_t>> span;  // id -> (first, last frame)
  std::map<std::int64_t, std::size_t> count;
  while (r.next(line)) {
    if (io::trim(line).empty()) continue;
    const auto f = io::split_fields(line);
    if (f.size() < 2) throw make_error(r.where(), "expected at least two fields (frame, id)");
    const auto frame = io::parse_int(f[0], r.where("frame"));
    const auto id = io::parse_int(f[1], r.where("id"));
    auto [it, fresh] = span.try_emplace(id, frame, frame);
    if (!fresh)
      it->second.first = std::min(it->second.first, frame), it->second.second = std::max(it->second.second, frame);
    ++count[id];
  }
  for (const auto& [id, n] : count)
    out.push_back(unit == "points" ? static_cast<double>(n)
                                   : static_cast<double>(span[id].second - span[id].first + 1) / fps);
  return out;
}

bool wanted(const PlotArgs& a, const char* name) {
  return a.only.empty() || std::find(a.only.begin(), a.only.end(), name) != a.only.end();
}

void run(const PlotArgs& a) {
  if (a.csv.empty() && a.compare.empty()) throw Error("nothing to plot: give a dataset CSV and/or --compare A B");
  if (!(a.fps > 0)) throw make_error({"", 0, "--fps"}, "must be > 0", value_text(a.fps));
  const fs::path dir(a.out);
  std::vector<std::string> names = io::paper_class_names();
  if (!a.names.empty()) {
    names.clear();
    for (const auto f : io::split(a.names, ',')) names.emplace_back(f);
  }
  const auto name = [&](ClassId c) {
    return c >= 0 && static_cast<std::size_t>(c) < names.size() ? names[static_cast<std::size_t>(c)]
                                                                : std::to_string(c);
  };
  const bool quiet = cli::global_options().quiet;
  auto done = [&](const fs::path& p) {
    if (!quiet) std::printf("%s\n", p.string().c_str());
  };
  const auto size = [&](int w, int h) {
    return cli::plot::Output{.width_px = static_cast<int>(w * a.scale),
                             .height_px = static_cast<int>(h * a.scale),
                             .font_scale = a.scale,
                             .svg = a.svg};
  };
  const cli::plot::Output wide = size(1400, 600);
  if (!a.csv.empty()) {
    const auto t = io::read_dataset(a.csv);
    if (t.empty()) throw make_error({a.csv}, "the dataset CSV has no rows");
    if (wanted(a, "trajectories")) {
      const auto p = dir / "trajectories.png";
      cli::plot::trajectories_figure(p, t, name, a.background, a.max_background_px, size(1100, 1000));
      done(p);
    }
    if (wanted(a, "speed_acc")) {
      const auto p = dir / "speed_acc.png";
      cli::plot::speed_acc_figure(p, t, name, wide);
      done(p);
    }
    if (wanted(a, "classes")) {
      const auto p = dir / "classes.png";
      cli::plot::class_distribution_figure(p, t, name, size(700, 550));
      done(p);
    }
    if (wanted(a, "dimensions")) {
      const auto p = dir / "dimensions.png";
      cli::plot::dimensions_figure(p, t, name, wide);
      done(p);
    }
    if (wanted(a, "st")) {
      for (const auto& p : cli::plot::st_figures(dir, t, a.fps, size(1300, 500))) done(p);
    }
  }
  if (!a.compare.empty()) {
    if (a.compare.size() < 2) throw make_error({"", 0, "--compare"}, "expects at least two files");
    std::vector<std::string> labels;
    for (const auto& f : a.compare) labels.push_back(fs::path(f).stem().string());
    if (!a.labels.empty()) {
      const auto f = io::split(a.labels, ',');
      if (f.size() != a.compare.size())
        throw make_error(
            {"", 0, "--labels"},
            "expects one comma-separated label per compared file (" + std::to_string(a.compare.size()) + ")", a.labels);
      for (std::size_t i = 0; i < f.size(); ++i) labels[i] = std::string(f[i]);
    }
    std::vector<std::vector<double>> lengths;
    for (const auto& f : a.compare) {
      lengths.push_back(trajectory_lengths(f, a.length_unit, a.fps));
      std::erase_if(lengths.back(), [&](double v) { return v < a.min_length; });
    }
    const auto p = dir / "tracker_comparison.png";
    (void)cli::plot::compare_figure(p, lengths, labels, a.length_unit, a.bins, a.pseudo_count, size(1100, 600));
    done(p);
    std::vector<double> all;
    for (const auto& v : lengths) all.insert(all.end(), v.begin(), v.end());
    const auto bins = metrics::shared_bins(all, all, a.bins);
    std::vector<std::vector<double>> h;
    for (const auto& v : lengths) h.push_back(metrics::histogram(v, bins));
    if (lengths.size() == 2)  // the two-output summary line of earlier versions
      std::printf(
          "trajectories: %s %zu, %s %zu; KL(%s || %s) = %.6g nats, KL(%s || %s) = %.6g nats (%zu bins of %.4g %s, "
          "pseudo-count %g)\n",
          labels[0].c_str(), lengths[0].size(), labels[1].c_str(), lengths[1].size(), labels[0].c_str(),
          labels[1].c_str(), metrics::kl_divergence(h[0], h[1], a.pseudo_count), labels[1].c_str(), labels[0].c_str(),
          metrics::kl_divergence(h[1], h[0], a.pseudo_count), bins.count, bins.width(), a.length_unit.c_str(),
          a.pseudo_count);
    std::printf("trajectories:");
    for (std::size_t i = 0; i < lengths.size(); ++i)
      std::printf(" %s %zu%s", labels[i].c_str(), lengths[i].size(), i + 1 < lengths.size() ? "," : "");
    std::printf(" (%zu bins of %.4g %s, pseudo-count %g)\nKL(row || column) in nats:\n%-16s", bins.count, bins.width(),
                a.length_unit.c_str(), a.pseudo_count, "");
    for (const auto& l : labels) std::printf(" %14s", l.c_str());
    std::printf("\n");
    for (std::size_t i = 0; i < lengths.size(); ++i) {
      std::printf("%-16s", labels[i].c_str());
      for (std::size_t j = 0; j < lengths.size(); ++j)
        std::printf(" %14.6g", metrics::kl_divergence(h[i], h[j], a.pseudo_count));
      std::printf("\n");
    }
  }
}

void setup(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand(
      "plot",
      "Figures of the paper from a dataset CSV (trajectories, speed/acceleration, classes, "
      "dimensions, space-time diagrams) and the comparison of N tracker outputs (--compare A B ...)");
  cmd->add_option("CSV", args->csv, "Dataset CSV (geotrack or geo-trax output; optional with --compare)");
  cmd->add_option(
      "--background", args->background,
      "Orthophoto (cut-out) image whose pixels Ortho_X/Ortho_Y refer to, drawn under the trajectories (default none)");
  cmd->add_option("--out", args->out, "Output folder (default figures)");
  cmd->add_flag("--svg", args->svg, "Also write SVG files (default off)");
  cmd->add_option("--fps", args->fps, "Frame rate in frames/s for time axes and lengths in s (default 29.97002997)");
  cmd->add_option("--only", args->only,
                  "Only these figures: trajectories speed_acc classes dimensions st (default all)")
      ->check(CLI::IsMember({"trajectories", "speed_acc", "classes", "dimensions", "st"}));
  cmd->add_option("--compare", args->compare,
                  "Two or more tracker outputs to compare: dataset CSVs or track files "
                  "(first columns frame, id: geo-trax .txt, MOT); default: none (draw the dataset figures)")
      ->expected(2, 16);
  cmd->add_option("--labels", args->labels,
                  "Labels of the compared outputs, comma-separated, one per file (default: file stems)");
  cmd->add_option("--length-unit", args->length_unit,
                  "Trajectory length for --compare: points (rows), s (frame span) or "
                  "m (path length, CSV only) (default points)")
      ->check(CLI::IsMember({"points", "s", "m"}));
  cmd->add_option("--bins", args->bins,
                  "Number of shared histogram bins for --compare and its KL divergence (default 40)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--pseudo-count", args->pseudo_count,
                  "Count added to every histogram bin before the KL divergence, "
                  "so that empty bins stay finite (default 0.5, Jeffreys prior)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--min-length", args->min_length,
                  "With --compare: leave out trajectories shorter than this, in "
                  "--length-unit (default 0 = keep all; 15 points = the dataset filter)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-background-px", args->max_background_px,
                  "Long side in px to which the background is downscaled before plotting (default 2400)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--names", args->names,
                  "Class names by id, comma-separated (default car,bus,truck,motorcycle,pedestrian,bicycle)");
  cmd->add_option("--scale", args->scale, "Size factor of every figure: pixels and fonts (default 1)")
      ->check(CLI::Range(0.2, 5.0));
  cmd->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("plot", setup);

}  // namespace cmd_plot
