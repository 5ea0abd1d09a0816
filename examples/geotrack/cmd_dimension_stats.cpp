// SPDX-License-Identifier: MIT
/// @file `geotrack dimension-stats`: per-class statistics (count, mean, sd, quantiles) of the
/// vehicles' estimated length, width and length/width ratio in a dataset CSV, as a CSV table
/// (and JSON), with histograms per class drawn by gnuplot like the figures of `geotrack plot`
/// (geo-trax 1.1's length/width ratio tool; metrics/dimension_stats.hpp).
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <iostream>
#include <utility>

#include "command.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "geotrack/metrics/dimension_stats.hpp"
#include "plot/dataset_figures.hpp"

namespace cmd_dimension_stats {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

struct Args {
  std::string csv, out = "dimension_stats", names;
  bool svg = false, no_plots = false, json = false;
  double ratio_bin = 0.1, length_bin = 0.25, width_bin = 0.1;
};

/// The table: one line per class (and "all") and quantity.
std::string table_csv(const metrics::DimensionStats& s, const cli::plot::NameFn& name) {
  std::string out = "class,class_name,quantity,count,mean,sd,min,q05,q25,median,q75,q95,max\n";
  auto line = [&](const metrics::ClassDimensionStats& c) {
    const std::pair<const char*, const metrics::SampleSummary*> q[3] = {
        {"length_m", &c.length_m}, {"width_m", &c.width_m}, {"ratio", &c.ratio}};
    for (const auto& [label, v] : q) {
      char b[512];
      std::snprintf(b, sizeof b, "%s,%s,%s,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
                    c.cls < 0 ? "all" : std::to_string(c.cls).c_str(), c.cls < 0 ? "all" : name(c.cls).c_str(), label,
                    v->count, v->mean, v->sd, v->min, v->q05, v->q25, v->median, v->q75, v->q95, v->max);
      out += b;
    }
  };
  for (const auto& c : s.classes) line(c);
  line(s.all);
  return out;
}

nlohmann::json summary_json(const metrics::SampleSummary& v) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"count", v.count},  {"mean", num(v.mean)}, {"sd", num(v.sd)},         {"min", num(v.min)},
          {"q05", num(v.q05)}, {"q25", num(v.q25)},   {"median", num(v.median)}, {"q75", num(v.q75)},
          {"q95", num(v.q95)}, {"max", num(v.max)}};
}

/// Histograms (density per class) of the ratio, the length and the width.
void figure(const fs::path& png, const metrics::DimensionStats& s, const cli::plot::NameFn& name, const Args& a) {
  std::map<ClassId, std::vector<double>> r, l, w;
  double rmax = 3, lmax = 5, wmax = 2;
  for (const auto& v : s.vehicles) {
    r[v.cls].push_back(v.ratio()), l[v.cls].push_back(v.length_m), w[v.cls].push_back(v.width_m);
    rmax = std::max(rmax, v.ratio()), lmax = std::max(lmax, v.length_m), wmax = std::max(wmax, v.width_m);
  }
  auto titled = [&](const std::map<ClassId, std::vector<double>>& m, const char* unit) {
    return [&m, &name, unit](ClassId c) {
      const auto q = metrics::summarize(m.at(c));
      char b[160];
      std::snprintf(b, sizeof b, "%s, mean %.2f%s, sd %.2f", name(c).c_str(), q.mean, unit,
                    std::isfinite(q.sd) ? q.sd : 0.0);
      return std::string(b);
    };
  };
  cli::plot::Script sc;
  const std::string pr = cli::plot::density_block(sc, "ratio", r, 0, std::ceil(rmax + a.ratio_bin), a.ratio_bin,
                                                  titled(r, ""), " vehicles");
  const std::string pl = cli::plot::density_block(sc, "len", l, 0, std::ceil(lmax + a.length_bin), a.length_bin,
                                                  titled(l, " m"), " vehicles");
  const std::string pw = cli::plot::density_block(sc, "wid", w, 0, std::ceil(wmax + a.width_bin), a.width_bin,
                                                  titled(w, " m"), " vehicles");
  sc("set multiplot layout 1,3 title " +
     cli::plot::quote("Vehicle dimensions per class (" + std::to_string(s.vehicles.size()) +
                      " vehicles, one estimate each)"))("set grid")("set key top right")("set ylabel 'Density'")(
      "set xlabel 'Length / width ratio'")("plot " + pr)("set xlabel 'Length (m)'")("plot " + pl)(
      "set xlabel 'Width (m)'")("plot " + pw)("unset multiplot");
  cli::plot::render(png, sc, {.width_px = 1800, .height_px = 600, .font_scale = 1, .svg = a.svg});
}

void run(const Args& a) {
  const std::array<std::pair<double, const char*>, 3> bins{
      {{a.ratio_bin, "--ratio-bin"}, {a.length_bin, "--length-bin"}, {a.width_bin, "--width-bin"}}};
  for (const auto& [v, n] : bins)
    if (!(v > 0)) throw make_error({"", 0, n}, "must be > 0", value_text(v));
  std::vector<std::string> names = io::paper_class_names();
  if (!a.names.empty()) {
    names.clear();
    for (const auto f : io::split(a.names, ',')) names.emplace_back(f);
  }
  const cli::plot::NameFn name = [&](ClassId c) {
    return c >= 0 && static_cast<std::size_t>(c) < names.size() ? names[static_cast<std::size_t>(c)]
                                                                : std::to_string(c);
  };
  const auto t = io::read_dataset(a.csv);
  const auto s = metrics::dimension_stats(t);
  if (s.status != Status::ok)
    throw make_error({a.csv, 0, "Vehicle_Length"}, "no vehicle has a finite, positive length and width");
  const fs::path dir(a.out);
  fs::create_directories(dir);
  const std::string table = table_csv(s, name);
  io::write_file_atomic(dir / "dimension_stats.csv", table);
  nlohmann::json j = {
      {"dataset", a.csv}, {"vehicles", s.vehicles.size()}, {"vehicles_without_estimate", s.vehicles_without_estimate}};
  for (const auto* c : [&] {
         std::vector<const metrics::ClassDimensionStats*> v;
         for (const auto& x : s.classes) v.push_back(&x);
         v.push_back(&s.all);
         return v;
       }())
    j["classes"][c->cls < 0 ? "all" : std::to_string(c->cls)] = {{"name", c->cls < 0 ? "all" : name(c->cls)},
                                                                 {"length_m", summary_json(c->length_m)},
                                                                 {"width_m", summary_json(c->width_m)},
                                                                 {"ratio", summary_json(c->ratio)}};
  io::write_file_atomic(dir / "dimension_stats.json", j.dump(2) + "\n");
  if (!a.no_plots) figure(dir / "dimension_stats.png", s, name, a);
  if (a.json)
    std::cout << j.dump(2) << "\n";
  else if (!cli::global_options().quiet) {
    std::printf("%zu vehicles (%zu without an estimate) in %s\n", s.vehicles.size(), s.vehicles_without_estimate,
                a.csv.c_str());
    std::printf("%-12s %-9s %6s %8s %8s %8s %8s %8s\n", "class", "quantity", "count", "mean", "sd", "q25", "median",
                "q75");
    auto line = [&](const metrics::ClassDimensionStats& c) {
      const std::pair<const char*, const metrics::SampleSummary*> q[3] = {
          {"length_m", &c.length_m}, {"width_m", &c.width_m}, {"ratio", &c.ratio}};
      for (const auto& [label, v] : q)
        std::printf("%-12s %-9s %6zu %8.3f %8.3f %8.3f %8.3f %8.3f\n", c.cls < 0 ? "all" : name(c.cls).c_str(), label,
                    v->count, v->mean, v->sd, v->q25, v->median, v->q75);
    };
    for (const auto& c : s.classes) line(c);
    line(s.all);
    std::printf("%s\n", (dir / "dimension_stats.csv").string().c_str());
    if (!a.no_plots) std::printf("%s\n", (dir / "dimension_stats.png").string().c_str());
  }
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "dimension-stats",
      "Per-class statistics and histograms of the vehicles' length, width and length/width ratio in a dataset CSV");
  c->add_option("CSV", a->csv,
                "Dataset CSV (geotrack or geo-trax output; Vehicle_Length, Vehicle_Width, Vehicle_Class)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--out,-o", a->out, "Output folder: dimension_stats.csv, .json and .png (default dimension_stats)");
  c->add_option("--names", a->names,
                "Class names by id, comma-separated (default car,bus,truck,motorcycle,pedestrian,bicycle)");
  c->add_option("--ratio-bin", a->ratio_bin, "Histogram bin of the length/width ratio (default 0.1)");
  c->add_option("--length-bin", a->length_bin, "Histogram bin of the length (m; default 0.25)");
  c->add_option("--width-bin", a->width_bin, "Histogram bin of the width (m; default 0.1)");
  c->add_flag("--svg", a->svg, "Also write dimension_stats.svg (default off)");
  c->add_flag("--no-plots", a->no_plots, "Write the table only, no figure (default off: the figure needs gnuplot)");
  c->add_flag("--json", a->json, "Print the statistics as JSON on stdout instead of the table (default off)");
  c->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("dimension-stats", setup);

}  // namespace cmd_dimension_stats
