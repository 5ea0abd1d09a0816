// SPDX-License-Identifier: MIT
/// @file The registration campaign (paper §3.4.3; stabilo-optimize) as typed library calls:
/// `run_sweep` runs the selected combinations of a sweep specification over a scene folder into
/// a result folder (resumable: finished combinations are skipped), with summary.csv and the
/// figure sweep.png; `plot_sweep_results` draws the figure of any result set; `compare_sweeps`
/// tabulates a result set next to a reference set (such as the authors' stabilo-optimize
/// results). Composes campaign::load_spec, load_scenes, run_sweep and read_result_set.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "geotrack/app/progress.hpp"
#include "geotrack/app/sweep_plot.hpp"
#include "geotrack/app/yaml_values.hpp"
#include "geotrack/campaign.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::app {

namespace detail {
inline constexpr const char* kCampaignPoliciesNames[] = {"exact-fast", "opencv"};
inline constexpr const char* kTrialImageNames[] = {"colour", "grey"};
}  // namespace detail

/// @throws Error naming `where` and the value.
[[nodiscard]] inline campaign::CampaignPolicies parse_campaign_policies(std::string_view s,
                                                                        const SourceLocation& where = {"", 0,
                                                                                                       "policies"}) {
  return detail::parse_enum<campaign::CampaignPolicies>(detail::kCampaignPoliciesNames, s, where,
                                                        "expected exact-fast or opencv");
}
/// @throws Error naming `where` and the value.
[[nodiscard]] inline campaign::TrialImage parse_trial_image(std::string_view s,
                                                            const SourceLocation& where = {"", 0, "trial_images"}) {
  return detail::parse_enum<campaign::TrialImage>(detail::kTrialImageNames, s, where, "expected grey or colour");
}

/// The options of a sweep. The field names are the program's option names (`hea_eps` is
/// `--hea-eps`), which are also the Python keyword names; the defaults are the program's.
struct SweepConfig {
  int threads = 1;                           ///< worker threads over trials, >= 1; results do not depend on it
  int trials = 0;                            ///< trials per scene, >= 0; 0 = the spec's N
  std::optional<std::uint32_t> seed;         ///< generator seed; unset = the spec's seed
  std::vector<double> hea_eps = {1.0, 2.0};  ///< HEA thresholds (px) of the summary; the first is plotted
  int batch = 10;                            ///< combinations sharing one distorted image per trial, >= 1
  std::string runs;                          ///< run numbers to compute, "9" or "1-10,31"; '' = all
  int opencv_threads = -1;  ///< OpenCV's internal threads; -1 = 1 when threads > 1, else OpenCV's default
  campaign::CampaignPolicies policies = campaign::CampaignPolicies::exact_fast;  ///< the registrars' policies
  campaign::TrialImage trial_images = campaign::TrialImage::grey;  ///< what the registrars get of each trial
  bool no_plot = false;                                            ///< do not draw sweep.png
};

/// "9" or "1-10,31" -> inclusive ranges of run numbers (empty: all runs).
/// @throws Error naming `runs` and the text.
[[nodiscard]] inline std::vector<std::pair<int, int>> parse_run_ranges(std::string_view s) {
  std::vector<std::pair<int, int>> out;
  if (s.empty()) return out;
  const SourceLocation w{"", 0, "runs"};
  for (auto part : io::split(s, ',')) {
    part = io::trim(part);
    const auto dash = part.find('-');
    if (dash == std::string_view::npos) {
      const int v = static_cast<int>(io::parse_int(part, w));
      out.emplace_back(v, v);
    } else {
      out.emplace_back(static_cast<int>(io::parse_int(part.substr(0, dash), w)),
                       static_cast<int>(io::parse_int(part.substr(dash + 1), w)));
    }
  }
  return out;
}

/// Checks the configuration's values. @throws Error naming the key and the value.
inline void validate(const SweepConfig& c) {
  const auto key = [](const char* k) { return SourceLocation{"", 0, k}; };
  if (c.threads < 1) throw make_error(key("threads"), "must be >= 1", value_text(c.threads));
  if (c.trials < 0) throw make_error(key("trials"), "must be >= 0", value_text(c.trials));
  if (c.batch < 1) throw make_error(key("batch"), "must be >= 1", value_text(c.batch));
  if (c.opencv_threads < -1) throw make_error(key("opencv_threads"), "must be >= -1", value_text(c.opencv_threads));
  if (c.hea_eps.empty()) throw make_error(key("hea_eps"), "needs at least one threshold");
  for (const double e : c.hea_eps)
    if (!(e > 0)) throw make_error(key("hea_eps"), "each threshold must be > 0 px", value_text(e));
  (void)parse_run_ranges(c.runs);
}

/// The result files of a set with their run numbers (from the file names, `%07d.json`, else the
/// order), sorted by run; when a folder has numbered files, other result files beside them (e.g.
/// a recomputed single run) are left out.
[[nodiscard]] inline std::vector<std::pair<int, campaign::CombinationResult>> numbered_results(
    const std::vector<campaign::CombinationResult>& set) {
  auto run_of = [](const campaign::CombinationResult& r) {
    const std::string stem = r.file.stem().string();
    return stem.size() == 7 && stem.find_first_not_of("0123456789") == std::string::npos ? std::stoi(stem) : 0;
  };
  const bool any_numbered = std::any_of(set.begin(), set.end(), [&](const auto& r) { return run_of(r) > 0; });
  std::vector<std::pair<int, campaign::CombinationResult>> out;
  int i = 0;
  for (const auto& r : set) {
    ++i;
    const int run = run_of(r);
    if (any_numbered && run == 0) continue;
    out.emplace_back(run > 0 ? run : i, r);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

/// Draws the figure of the result set at `results` (a folder or a result file) into `png`, with
/// the HEA threshold `hea_eps_px`. @throws Error when the set has no result or gnuplot fails.
inline void plot_sweep_results(const std::filesystem::path& results, const std::filesystem::path& png,
                               double hea_eps_px = 1.0) {
  const auto runs = numbered_results(campaign::read_result_set(results));
  if (runs.empty()) throw make_error({results.string()}, "no result file");
  SweepPlotOptions po;
  po.hea_epsilon_px = hea_eps_px;
  if (!plot_sweep(runs, png, po)) throw make_error({png.string()}, "gnuplot failed to draw the plot");
}

/// What a sweep did.
struct SweepResult {
  std::size_t selected = 0;           ///< combinations the run selection kept
  campaign::SweepReport report{};     ///< computed, skipped, registrations, dropped, wall time
  std::filesystem::path summary_csv;  ///< `out`/summary.csv
  bool plotted = false;               ///< sweep.png was drawn (false: no_plot, or gnuplot unavailable)
};

namespace detail {

/// The runner's selection of runs: those in `ranges` (all when empty).
[[nodiscard]] inline std::function<bool(int)> run_selector(std::vector<std::pair<int, int>> ranges) {
  return [ranges = std::move(ranges)](int run) {
    bool keep = ranges.empty();
    for (const auto& [lo, hi] : ranges) keep |= run >= lo && run <= hi;
    return keep;
  };
}

/// The runner's options of a configuration (no progress callback); the log goes to stderr unless quiet.
[[nodiscard]] inline campaign::RunnerOptions runner_options(const SweepConfig& c) {
  campaign::RunnerOptions o;
  o.threads = c.threads;
  o.trials = c.trials;
  o.seed = c.seed;
  o.batch_size = c.batch;
  o.hea_epsilons_px = c.hea_eps;
  o.trial_image = c.trial_images;
  o.log = [](const std::string& line) {
    if (!global_options().quiet) std::fprintf(stderr, "\n%s\n", line.c_str());
  };
  // keep the whole sweep's numbering (and its RUNS.json), compute only the selected runs
  o.select = run_selector(parse_run_ranges(c.runs));
  return o;
}

/// The combinations `o` selects and the registrations they make over `n_scenes` scenes.
struct SweepSelection {
  std::size_t combinations = 0;
  long long registrations = 0;
};
[[nodiscard]] inline SweepSelection count_selected(const std::vector<campaign::Combination>& combos,
                                                   const campaign::RunnerOptions& o, std::size_t n_scenes) {
  SweepSelection s;
  for (const auto& c : combos)
    if (o.select(c.run)) {
      ++s.combinations;
      s.registrations += static_cast<long long>(o.trials > 0 ? o.trials : c.trials) * static_cast<long long>(n_scenes);
    }
  return s;
}

/// OpenCV's internal threads for the sweep: the configured number, else 1 beside worker threads.
inline void set_opencv_threads(const SweepConfig& c) {
  const int n = c.opencv_threads >= 0 ? c.opencv_threads : (c.threads > 1 ? 1 : -1);
  if (n >= 0) cv::setNumThreads(n);
}

/// `out`/sweep.png of the results in `out`; false when there is none or gnuplot is not available.
[[nodiscard]] inline bool draw_sweep_png(const std::filesystem::path& out, double hea_eps_px) {
  const auto runs = numbered_results(campaign::read_result_set(out));
  if (runs.empty()) return false;
  SweepPlotOptions po;
  po.hea_epsilon_px = hea_eps_px;
  return plot_sweep(runs, out / "sweep.png", po);
}

}  // namespace detail

/// Runs the combinations of the sweep specification `spec` that `config.runs` selects over the
/// scenes of folder `scenes` into folder `out`: one `%07d.json` per combination, RUNS.json,
/// summary.csv and (unless config.no_plot) sweep.png, each written atomically. Combinations
/// finished in `out` before are skipped. Progress "sweep", in registrations, goes through the
/// calling thread's ProgressHook (called from the worker threads, serialised), which may cancel
/// the sweep; finished combinations stay.
/// @throws Error for a bad configuration (naming the key and the value), an unreadable spec or
/// scene folder, a selection of no run, or a folder holding another sweep.
inline SweepResult run_sweep(const std::filesystem::path& spec, const std::filesystem::path& scenes,
                             const std::filesystem::path& out, const SweepConfig& config) {
  validate(config);
  auto combos = campaign::load_spec(spec);
  const auto scene_set = campaign::load_scenes(scenes);
  campaign::RunnerOptions o = detail::runner_options(config);
  detail::set_opencv_threads(config);
  const detail::SweepSelection sel = detail::count_selected(combos, o, scene_set.size());
  if (sel.combinations == 0) throw make_error({"", 0, "runs"}, "selects no run of the sweep", config.runs);
  SweepResult r;
  r.selected = sel.combinations;
  {
    Progress bar("sweep", sel.registrations, "reg");
    o.progress = [&bar](long long done, long long) { bar.update(done); };
    r.report =
        campaign::run_sweep(std::move(combos), scene_set, campaign::opencv_registrar_factory(config.policies), out, o);
    bar.finish();
  }
  r.summary_csv = out / "summary.csv";
  if (!config.no_plot) {
    r.plotted = detail::draw_sweep_png(out, config.hea_eps.front());
    if (!r.plotted && !global_options().quiet) std::fprintf(stderr, "note: gnuplot not available, no plot written\n");
  }
  return r;
}

namespace detail {

/// printf into the end of `s`.
[[gnu::format(printf, 2, 3)]] inline void appendf(std::string& s, const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (n > 0) s.append(buf, std::min<std::size_t>(static_cast<std::size_t>(n), sizeof buf - 1));
}

/// Parameters equal on every key both have.
[[nodiscard]] inline bool same_params(const campaign::Json& a, const campaign::Json& b) {
  for (const auto& [k, v] : a.items())
    if (b.contains(k) && b[k] != v) return false;
  return true;
}

/// The reference combination with the same parameters as `r`, or null.
[[nodiscard]] inline const campaign::CombinationResult* find_match(
    const campaign::CombinationResult& r, const std::vector<std::pair<int, campaign::CombinationResult>>& ref) {
  for (const auto& [rrun, rr] : ref)
    if (same_params(r.params, rr.params)) return &rr;
  return nullptr;
}

/// Per-trial agreement where the scene lists line up: trials compared, of them those whose mean
/// corner errors are within 1e-3 px, and those with the same verdict at `eps` px.
struct TrialAgreement {
  std::size_t n = 0, close = 0, verdict = 0;
};
[[nodiscard]] inline TrialAgreement trial_agreement(const campaign::CombinationResult& r,
                                                    const campaign::CombinationResult& match, double eps) {
  TrialAgreement g;
  for (const auto& sc : r.scenes)
    for (const auto& rs : match.scenes)
      if (rs.name == sc.name && rs.size() == sc.size())
        for (std::size_t t = 0; t < sc.size(); ++t) {
          const double a = sc.mean_corner_error[t], b = rs.mean_corner_error[t];
          ++g.n;
          g.close += std::abs(a - b) < 1e-3 || (std::isinf(a) && std::isinf(b));
          g.verdict += (a < eps) == (b < eps);
        }
  return g;
}

/// Registration time summed over the matched combinations (s).
struct ComparisonTotals {
  double ours = 0, ref = 0, cpu = 0;
};

/// The comparison's header line.
[[nodiscard]] inline std::string comparison_header(const std::vector<double>& eps) {
  std::string s;
  appendf(s, "%-4s %-6s %-10s", "run", "det", "varied");
  for (const double e : eps) appendf(s, " HEA@%-4g ours/ref ", e);
  appendf(s,
          " MIoU ours/ref   time ms ours/ref (ratio)  cpu ms (ratio to ref)   trials agreeing (|dCE|<1e-3 px; same "
          "HEA@%g)\n",
          eps[0]);
  return s;
}

/// The comparison's line of combination `r` (run `run`) against its reference `match` (or none).
[[nodiscard]] inline std::string comparison_row(int run, const campaign::CombinationResult& r,
                                                const campaign::CombinationResult* match, const std::string& key,
                                                const std::vector<double>& eps, ComparisonTotals& totals) {
  using campaign::param_text;
  std::string line;
  const campaign::Summary s = campaign::summarize(r, eps);
  const std::string det = r.params.contains("detector_name") ? param_text(r.params["detector_name"]) : "";
  const std::string var = key.empty() ? "" : param_text(r.params[key]);
  appendf(line, "%-4d %-6s %-10s", run, det.c_str(), var.c_str());
  if (!match) {
    for (const double h : s.hea) appendf(line, " %.3f / -       ", h);
    appendf(line, " %.3f / -      %7.1f / -\n", s.miou_mean, s.mean_time_s * 1e3);
    return line;
  }
  const campaign::Summary m = campaign::summarize(*match, eps);
  for (std::size_t i = 0; i < eps.size(); ++i) appendf(line, " %.3f / %.3f   ", s.hea[i], m.hea[i]);
  appendf(line, " %.3f / %.3f   %7.1f / %6.1f (%5.2f)  cpu %6.1f (%5.2f)", s.miou_mean, m.miou_mean,
          s.mean_time_s * 1e3, m.mean_time_s * 1e3, s.mean_time_s / m.mean_time_s, s.mean_cpu_s * 1e3,
          s.mean_cpu_s / m.mean_time_s);
  const auto trials = static_cast<double>(s.trials);
  if (std::isfinite(s.mean_cpu_s)) totals.cpu += s.mean_cpu_s * trials;
  totals.ours += s.mean_time_s * trials;
  totals.ref += m.mean_time_s * trials;  // per registration, over our trial count
  const TrialAgreement g = trial_agreement(r, *match, eps[0]);
  appendf(line, "   %zu/%zu; %zu/%zu\n", g.close, g.n, g.verdict, g.n);
  return line;
}

}  // namespace detail

/// The result set at `ours` next to the reference set at `reference` (folders or result files),
/// as a text table: per combination, HEA at each of `hea_eps` px, MIoU and registration time,
/// ours / the reference's combination with the same parameters, and the trials that agree; then
/// the total time of the matched combinations. @throws Error when `ours` has no result file.
[[nodiscard]] inline std::string compare_sweeps(const std::filesystem::path& ours_dir,
                                                const std::filesystem::path& reference,
                                                const std::vector<double>& hea_eps = {1.0, 2.0}) {
  if (hea_eps.empty()) throw make_error({"", 0, "hea_eps"}, "needs at least one threshold");
  const auto ours = numbered_results(campaign::read_result_set(ours_dir));
  const auto ref = numbered_results(campaign::read_result_set(reference));
  if (ours.empty()) throw make_error({ours_dir.string()}, "no result file");
  std::string text = detail::comparison_header(hea_eps);
  const std::string key = varied_parameter(ours);
  detail::ComparisonTotals t;
  for (const auto& [run, r] : ours) text += detail::comparison_row(run, r, detail::find_match(r, ref), key, hea_eps, t);
  if (t.ref > 0)
    detail::appendf(text,
                    "total registration time of the matched combinations: ours %.1f s wall (%.1f s CPU), reference "
                    "%.1f s, ratio %.2f wall, %.2f CPU\n",
                    t.ours, t.cpu, t.ref, t.ours / t.ref, t.cpu / t.ref);
  return text;
}

}  // namespace geotrack::app
