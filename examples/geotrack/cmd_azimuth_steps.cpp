// SPDX-License-Identifier: MIT
/// @file `geotrack azimuth-steps`: the azimuth-filter dimension estimate of one vehicle step by
/// step (paper Appendix A; traffic/dimension_steps.hpp) in one figure: the stabilised trajectory
/// with the rows accepted and rejected, the azimuth of every stretch of the walk against the
/// theta_bar bands around the cardinal directions (or the length/width ratio against kappa_c for a
/// stationary vehicle), and the box sides per frame with the resulting length and width.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "geotrack/io/detection_sets.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/traffic/dimension_steps.hpp"
#include "georeference.hpp"
#include "plot/gnuplot.hpp"

namespace cmd_azimuth_steps {  // not anonymous: the program is a unity build (CMakeLists.txt)

namespace fs = std::filesystem;
using namespace geotrack;

struct Args {
  std::string tracks, config, out, frame_size = "3840x2160";
  long long vehicle = -1;
  bool svg = false, json = false;
};

nlohmann::json steps_json(const traffic::DimensionSteps& s, const traffic::TrackView& v, long long id, double gsd) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json st = nlohmann::json::array();
  for (const auto& x : s.stretches)
    st.push_back({{"from_frame", v.frame[s.visible[x.from]]},
                  {"to_frame", v.frame[s.visible[x.to]]},
                  {"azimuth_deg", x.azimuth_deg},
                  {"distance_px", x.distance_px},
                  {"accepted", x.accepted}});
  nlohmann::json acc = nlohmann::json::array(), rej = nlohmann::json::array();
  for (std::size_t k = 0; k < s.visible.size(); ++k) (s.accepted[k] ? acc : rej).push_back(v.frame[s.visible[k]]);
  return {{"vehicle_id", id},
          {"class", v.class_id},
          {"rows", v.size()},
          {"visible_rows", s.visible.size()},
          {"filter", s.any_azimuth ? "azimuth" : "kappa"},
          {"r_px", s.r_px},
          {"kappa", s.kappa},
          {"stretches", st},
          {"accepted_frames", acc},
          {"rejected_frames", rej},
          {"length_px", num(s.result.length_px)},
          {"width_px", num(s.result.width_px)},
          {"length_m_gsd", num(s.result.length_px * gsd)},
          {"width_m_gsd", num(s.result.width_px * gsd)}};
}

void figure(const fs::path& png, const traffic::DimensionSteps& s, const traffic::TrackView& v, long long id,
            const traffic::AzimuthFilterEstimator::Options& o, const std::string& cls_name, bool svg) {
  using cli::plot::quote;
  cli::plot::Script sc;
  std::vector<char> vis(v.size(), 0);
  for (auto i : s.visible) vis[i] = 1;
  sc.begin_block("hidden");
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!vis[i]) sc.row(v.cx_s[i], v.cy_s[i], v.frame[i]);
  sc.end_block().begin_block("acc");
  for (std::size_t k = 0; k < s.visible.size(); ++k)
    if (s.accepted[k])
      sc.row(v.cx_s[s.visible[k]], v.cy_s[s.visible[k]], v.frame[s.visible[k]], s.long_px[k], s.short_px[k],
             s.long_px[k] / s.short_px[k]);
  sc.end_block().begin_block("rej");
  for (std::size_t k = 0; k < s.visible.size(); ++k)
    if (!s.accepted[k])
      sc.row(v.cx_s[s.visible[k]], v.cy_s[s.visible[k]], v.frame[s.visible[k]], s.long_px[k], s.short_px[k],
             s.long_px[k] / s.short_px[k]);
  sc.end_block().begin_block("st");  // x0 y0 dx dy frame_mid azimuth accepted
  for (const auto& x : s.stretches) {
    const auto a = s.visible[x.from], b = s.visible[x.to];
    sc.row(v.cx_s[a], v.cy_s[a], v.cx_s[b] - v.cx_s[a], v.cy_s[b] - v.cy_s[a],
           0.5 * static_cast<double>(v.frame[a] + v.frame[b]), x.azimuth_deg, x.accepted ? 1 : 0);
  }
  sc.end_block();
  // NaN rows keep gnuplot's plots valid when a block is empty.
  char title[512];
  const double gsd = o.gsd_m_per_px;
  std::snprintf(title, sizeof title,
                "Vehicle %lld (%s): %s filter, %zu of %zu visible rows accepted (%zu rows); length %.1f px (%.2f m), "
                "width %.1f px (%.2f m) "
                "= percentile %g of the accepted sides",
                id, cls_name.c_str(), s.any_azimuth ? "azimuth" : "kappa ratio", s.accepted_count(), s.visible.size(),
                v.size(), s.result.length_px, s.result.length_px * gsd, s.result.width_px, s.result.width_px * gsd,
                o.quantile_percent);
  const std::string green = "lc rgb '#2ca02c'", red = "lc rgb '#d62728'", grey = "lc rgb '#b0b0b0'";
  sc("set multiplot layout 1,3 title " + quote(title))("set grid")("set key top left opaque box");
  // (a) the stabilised trajectory
  // Equal scales on a square window around the trajectory (image y down), so that a straight
  // track is not squashed to a line.
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  for (std::size_t i = 0; i < v.size(); ++i)
    x_lo = std::min(x_lo, v.cx_s[i]), x_hi = std::max(x_hi, v.cx_s[i]), y_lo = std::min(y_lo, v.cy_s[i]),
    y_hi = std::max(y_hi, v.cy_s[i]);
  const double span = std::max(x_hi - x_lo, y_hi - y_lo) * 1.1 + 2 * s.r_px, mx = 0.5 * (x_lo + x_hi),
               my = 0.5 * (y_lo + y_hi);
  char ranges[160];
  std::snprintf(ranges, sizeof ranges, "set xrange [%.3f:%.3f]\nset yrange [%.3f:%.3f]", mx - span / 2, mx + span / 2,
                my + span / 2, my - span / 2);
  // Plot clauses only for data that exist: gnuplot warns on stderr about an empty block.
  const std::size_t n_acc = s.accepted_count(), n_rej = s.visible.size() - n_acc,
                    n_hidden = v.size() - s.visible.size();
  std::size_t st_acc = 0;
  for (const auto& x : s.stretches) st_acc += x.accepted ? 1 : 0;
  const std::size_t st_rej = s.stretches.size() - st_acc;
  const auto when = [](std::size_t n, const std::string& clause) { return n > 0 ? clause + ", " : std::string(); };
  sc("set title '1. Stabilised centres (reference frame), the azimuth walk'")("set xlabel 'x (px)'")(
      "set ylabel 'y (px)'")(ranges)("set size ratio -1")(
      "plot " + when(n_hidden, "$hidden using 1:2 with points pt 6 ps 0.6 " + grey + " title 'not visible'") +
      when(s.stretches.size(),
           "$st using 1:2:3:4:($7 > 0.5 ? 0x2ca02c : 0xd62728) with vectors head filled lw 1.5 lc rgb variable title " +
               quote("stretches >= r = " + std::to_string(static_cast<int>(std::lround(s.r_px))) + " px")) +
      when(n_acc, "$acc using 1:2 with points pt 7 ps 0.6 " + green + " title 'accepted'") +
      when(n_rej, "$rej using 1:2 with points pt 7 ps 0.6 " + red + " title 'rejected'") + "NaN notitle");
  sc("set size noratio")("set xrange [*:*]")("set yrange [*:*]");
  // (b) the azimuths or the ratio
  if (s.any_azimuth) {
    char bands[64];
    std::snprintf(bands, sizeof bands, "%g", o.theta_bar_deg);
    sc("set title " +
       quote(std::string("2. Azimuth of each stretch, bands +-") + bands + " deg around 0, +-90, +-180"))(
        "set xlabel 'frame'")("set ylabel 'azimuth (deg)'")("set yrange [-200:200]")("set ytics 45");
    int n = 1;
    for (const double phi : {-180.0, -90.0, 0.0, 90.0, 180.0})
      sc("set object " + std::to_string(n++) + " rect from graph 0, first " + std::to_string(phi - o.theta_bar_deg) +
         " to graph 1, first " + std::to_string(phi + o.theta_bar_deg) +
         " fc rgb '#2ca02c' fs solid 0.15 noborder behind");
    sc("plot " +
       when(st_acc, "$st using 5:($7 > 0.5 ? $6 : NaN) with points pt 7 ps 1 " + green + " title 'accepted stretch'") +
       when(st_rej, "$st using 5:($7 > 0.5 ? NaN : $6) with points pt 7 ps 1 " + red + " title 'rejected stretch'") +
       "NaN notitle");
    sc("unset object")("set ytics autofreq")("set yrange [*:*]");
  } else {
    char k[64];
    std::snprintf(k, sizeof k, "%.2f", s.kappa);
    sc("set title " + quote(std::string("2. No azimuth (stationary): length/width ratio >= kappa = ") + k))(
        "set xlabel 'frame'")("set ylabel 'long / short side'")(
        "plot " + when(n_acc, "$acc using 3:6 with points pt 7 ps 0.7 " + green + " title 'accepted'") +
        when(n_rej, "$rej using 3:6 with points pt 7 ps 0.7 " + red + " title 'rejected'") + std::string(k) +
        " with lines dt 2 lc rgb 'black' title 'kappa', NaN notitle");
  }
  // (c) the sides and the result
  sc("set title '3. Box sides of the visible rows and the estimate'")("set xlabel 'frame'")("set ylabel 'px'")(
      "set key top left opaque box")(
      "plot " + when(n_acc, "$acc using 3:4 with points pt 7 ps 0.6 lc rgb '#1f77b4' title 'long side (accepted)'") +
      when(n_rej, "$rej using 3:4 with points pt 6 ps 0.6 lc rgb '#1f77b4' title 'long side (rejected)'") +
      when(n_acc, "$acc using 3:5 with points pt 7 ps 0.6 lc rgb '#ff7f0e' title 'short side (accepted)'") +
      when(n_rej, "$rej using 3:5 with points pt 6 ps 0.6 lc rgb '#ff7f0e' title 'short side (rejected)'") +
      (s.result.valid() ? std::to_string(s.result.length_px) + " with lines lw 2 lc rgb '#1f77b4' title 'length', " +
                              std::to_string(s.result.width_px) + " with lines lw 2 lc rgb '#ff7f0e' title 'width', "
                        : std::string()) +
      "NaN notitle")("unset multiplot");
  cli::plot::render(png, sc, {.width_px = 2100, .height_px = 700, .font_scale = 1, .svg = svg});
}

void run(const Args& a) {
  const auto cfg = cli::load_pipeline_config(a.config);
  const auto [W, H] = cli::parse_frame_size(a.frame_size);
  const auto opt = cli::dimension_options(cfg, W, H);
  const traffic::AzimuthFilterEstimator e(opt);
  const auto t = io::read_tracks(a.tracks);
  bool found = false;
  // for_each_track gives views in id order; find the vehicle's view.
  traffic::for_each_track(t, [&](const traffic::TrackView& v, std::span<const std::size_t> rows) {
    if (found || t.id[rows.front()] != a.vehicle) return;
    found = true;
    const auto s = traffic::azimuth_filter_steps(e, v);
    const auto names = io::paper_class_names();
    const std::string cls = v.class_id >= 0 && static_cast<std::size_t>(v.class_id) < names.size()
                                ? names[static_cast<std::size_t>(v.class_id)]
                                : std::to_string(v.class_id);
    const fs::path png =
        a.out.empty() ? fs::path("azimuth_steps_" + std::to_string(a.vehicle) + ".png") : fs::path(a.out);
    figure(png, s, v, a.vehicle, opt, cls, a.svg);
    const auto j = steps_json(s, v, a.vehicle, opt.gsd_m_per_px);
    if (a.json)
      std::cout << j.dump(2) << "\n";
    else if (!cli::global_options().quiet)
      std::printf(
          "vehicle %lld (%s): %s filter, %zu of %zu visible rows accepted, %zu stretches; length %.2f px, width %.2f "
          "px\n%s\n",
          a.vehicle, cls.c_str(), s.any_azimuth ? "azimuth" : "kappa", s.accepted_count(), s.visible.size(),
          s.stretches.size(), s.result.length_px, s.result.width_px, png.string().c_str());
  });
  if (!found) throw make_error({a.tracks, 0, "id"}, "no track with this vehicle ID", value_text(a.vehicle));
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "azimuth-steps",
      "Draw the azimuth-filter dimension estimate of one vehicle step by step (accepted/rejected rows, "
      "azimuth stretches, resulting length and width)");
  c->add_option("TRACKS", a->tracks, "Track file (geo-trax layout: frame, id, raw and stabilised boxes)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--vehicle-id", a->vehicle, "Vehicle (track) ID to draw (required)")->required();
  c->add_option("-c,--config", a->config,
                "YAML configuration (extraction.dimensions: gsd, eps, r0, theta_bar, tau_c) or preset name; default: "
                "built-in defaults");
  c->add_option("--frame-size", a->frame_size,
                "Video frame size WxH for the visibility filter (px; default 3840x2160)");
  c->add_option("--out,-o", a->out, "Figure (PNG; default azimuth_steps_<ID>.png)");
  c->add_flag("--svg", a->svg, "Also write the SVG beside the PNG (default off)");
  c->add_flag("--json", a->json,
              "Print the steps (stretches, accepted and rejected frames, result) as JSON on stdout (default off)");
  c->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("azimuth-steps", setup);

}  // namespace cmd_azimuth_steps
