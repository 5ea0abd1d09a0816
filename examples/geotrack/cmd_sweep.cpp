// SPDX-License-Identifier: MIT
/// @file `geotrack sweep`: the registration campaign (paper §3.4.3; stabilo-optimize)
/// over a scene folder, resumable, with summary CSV and figure; `--compare` prints a result set
/// next to a stored reference set (such as the authors' stabilo-optimize results).
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "command.hpp"
#include "geotrack/campaign.hpp"
#include "geotrack/app/progress.hpp"
#include "sweep_plot.hpp"

namespace cmd_sweep {  // not anonymous: the program is a unity build (CMakeLists.txt)

using namespace geotrack;
using namespace geotrack::campaign;

struct SweepArgs {
  std::string spec, scenes, out;
  int threads = 1, trials = 0, batch = 10, opencv_threads = -1;
  long long seed = -1;
  std::vector<double> hea_eps = {1.0, 2.0};
  std::string runs, policies = "exact-fast", trial_images = "grey";
  std::vector<std::string> compare, plot;
  bool no_plot = false;
};

/// "9" or "1-10,31" -> a predicate on run numbers.
std::vector<std::pair<int, int>> parse_runs(const std::string& s) {
  std::vector<std::pair<int, int>> out;
  if (s.empty()) return out;
  for (auto part : io::split(s, ',')) {
    part = io::trim(part);
    const auto dash = part.find('-');
    const SourceLocation w{"", 0, "--runs"};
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

/// Run numbers from the file names (`%07d.json`); when a folder has such files, other result
/// files beside them (e.g. a recomputed single run) are left out.
std::vector<std::pair<int, CombinationResult>> numbered(const std::vector<CombinationResult>& set) {
  auto run_of = [](const CombinationResult& r) {
    const std::string stem = r.file.stem().string();
    return stem.size() == 7 && stem.find_first_not_of("0123456789") == std::string::npos ? std::stoi(stem) : 0;
  };
  const bool any_numbered = std::any_of(set.begin(), set.end(), [&](const auto& r) { return run_of(r) > 0; });
  std::vector<std::pair<int, CombinationResult>> out;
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

/// Parameters equal on every key both have.
bool same_params(const Json& a, const Json& b) {
  for (const auto& [k, v] : a.items())
    if (b.contains(k) && b[k] != v) return false;
  return true;
}

/// The reference combination with the same parameters as `r`, or null.
const CombinationResult* find_match(const CombinationResult& r,
                                    const std::vector<std::pair<int, CombinationResult>>& ref) {
  for (const auto& [rrun, rr] : ref)
    if (same_params(r.params, rr.params)) return &rr;
  return nullptr;
}

/// Per-trial agreement where the scene lists line up: trials compared, of them those whose mean
/// corner errors are within 1e-3 px, and those with the same verdict at `eps` px.
struct TrialAgreement {
  std::size_t n = 0, close = 0, verdict = 0;
};

TrialAgreement trial_agreement(const CombinationResult& r, const CombinationResult& match, double eps) {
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

void compare(const std::string& ours_dir, const std::string& ref_dir, const std::vector<double>& eps) {
  const auto ours = numbered(read_result_set(ours_dir));
  const auto ref = numbered(read_result_set(ref_dir));
  if (ours.empty()) throw make_error({ours_dir}, "no result file");
  std::printf("%-4s %-6s %-10s", "run", "det", "varied");
  for (double e : eps) std::printf(" HEA@%-4g ours/ref ", e);
  std::printf(
      " MIoU ours/ref   time ms ours/ref (ratio)  cpu ms (ratio to ref)   trials agreeing (|dCE|<1e-3 px; same "
      "HEA@%g)\n",
      eps[0]);
  const std::string key = geotrack::cli::varied_parameter(ours);
  double sum_ours = 0, sum_ref = 0, sum_cpu = 0;
  for (const auto& [run, r] : ours) {
    const CombinationResult* match = find_match(r, ref);
    const Summary s = summarize(r, eps);
    const std::string det = r.params.contains("detector_name") ? param_text(r.params["detector_name"]) : "";
    const std::string var = key.empty() ? "" : param_text(r.params[key]);
    std::printf("%-4d %-6s %-10s", run, det.c_str(), var.c_str());
    if (!match) {
      for (double h : s.hea) std::printf(" %.3f / -       ", h);
      std::printf(" %.3f / -      %7.1f / -\n", s.miou_mean, s.mean_time_s * 1e3);
      continue;
    }
    const Summary m = summarize(*match, eps);
    for (std::size_t i = 0; i < eps.size(); ++i) std::printf(" %.3f / %.3f   ", s.hea[i], m.hea[i]);
    std::printf(" %.3f / %.3f   %7.1f / %6.1f (%5.2f)  cpu %6.1f (%5.2f)", s.miou_mean, m.miou_mean,
                s.mean_time_s * 1e3, m.mean_time_s * 1e3, s.mean_time_s / m.mean_time_s, s.mean_cpu_s * 1e3,
                s.mean_cpu_s / m.mean_time_s);
    if (std::isfinite(s.mean_cpu_s)) sum_cpu += s.mean_cpu_s * static_cast<double>(s.trials);
    sum_ours += s.mean_time_s * static_cast<double>(s.trials);
    sum_ref += m.mean_time_s * static_cast<double>(s.trials);  // per registration, over our trial count
    const TrialAgreement g = trial_agreement(r, *match, eps[0]);
    std::printf("   %zu/%zu; %zu/%zu\n", g.close, g.n, g.verdict, g.n);
  }
  if (sum_ref > 0)
    std::printf(
        "total registration time of the matched combinations: ours %.1f s wall (%.1f s CPU), reference "
        "%.1f s, ratio %.2f wall, %.2f CPU\n",
        sum_ours, sum_cpu, sum_ref, sum_ours / sum_ref, sum_cpu / sum_ref);
}

/// `--plot RESULT_DIR PNG`: only the figure of a result set.
void plot_only(const SweepArgs& a) {
  const auto results = numbered(read_result_set(a.plot.at(0)));
  if (results.empty()) throw make_error({a.plot.at(0)}, "no result file");
  cli::SweepPlotOptions po;
  po.hea_epsilon_px = a.hea_eps.front();
  if (!cli::plot_sweep(results, a.plot.at(1), po)) throw make_error({a.plot.at(1)}, "gnuplot failed to draw the plot");
}

/// The runner's options of the command line (no progress hook); `ranges` is --runs parsed.
RunnerOptions runner_options(const SweepArgs& a, const std::vector<std::pair<int, int>>& ranges, bool quiet) {
  RunnerOptions o;
  o.threads = a.threads;
  o.trials = a.trials;
  if (a.seed >= 0) o.seed = static_cast<std::uint32_t>(a.seed);
  o.batch_size = a.batch;
  o.hea_epsilons_px = a.hea_eps;
  o.trial_image = a.trial_images == "colour" ? TrialImage::colour : TrialImage::grey;
  o.log = [quiet](const std::string& line) {
    if (!quiet) std::fprintf(stderr, "\n%s\n", line.c_str());
  };
  // --runs: keep the whole sweep's numbering (and its RUNS.json), compute only the selected runs.
  o.select = [ranges](int run) {
    bool keep = ranges.empty();
    for (const auto& [lo, hi] : ranges) keep |= run >= lo && run <= hi;
    return keep;
  };
  return o;
}

/// Runs the sweep (the selected runs of SPEC over the scenes into --out), then its plot and summary.
void run_campaign(const SweepArgs& a) {
  auto combos = load_spec(a.spec);
  const auto ranges = parse_runs(a.runs);
  const auto scenes = load_scenes(a.scenes);
  const bool quiet = cli::global_options().quiet;
  RunnerOptions o = runner_options(a, ranges, quiet);
  const int cv_threads = a.opencv_threads >= 0 ? a.opencv_threads : (a.threads > 1 ? 1 : -1);
  if (cv_threads >= 0) cv::setNumThreads(cv_threads);
  std::size_t n_selected = 0;
  long long total = 0;
  for (const auto& c : combos)
    if (o.select(c.run)) {
      ++n_selected;
      total += static_cast<long long>(o.trials > 0 ? o.trials : c.trials) * static_cast<long long>(scenes.size());
    }
  if (n_selected == 0) throw make_error({"", 0, "--runs"}, "selects no run of the sweep", a.runs);
  cli::Progress bar("sweep", total, "reg");
  o.progress = [&bar](long long done, long long) { bar.update(done); };
  const SweepReport rep = run_sweep(
      combos, scenes,
      opencv_registrar_factory(a.policies == "opencv" ? CampaignPolicies::opencv : CampaignPolicies::exact_fast), a.out,
      o);
  bar.finish();
  const auto results = numbered(read_result_set(a.out));
  if (!a.no_plot && !results.empty()) {
    cli::SweepPlotOptions po;
    po.hea_epsilon_px = a.hea_eps.front();
    if (!cli::plot_sweep(results, std::filesystem::path(a.out) / "sweep.png", po) && !quiet)
      std::fprintf(stderr, "note: gnuplot not available, no plot written\n");
  }
  if (!quiet)
    std::printf(
        "%zu combinations: %zu computed, %zu skipped (finished before); %lld registrations, %zu dropped; "
        "wall %.1f s on %d thread(s)\n",
        n_selected, rep.computed, rep.skipped, rep.registrations, rep.dropped, rep.wall_s, a.threads);
  const std::string csv = io::read_file(std::filesystem::path(a.out) / "summary.csv");
  if (!quiet) std::fputs(csv.c_str(), stdout);
}

void run(const SweepArgs& a) {
  if (!a.compare.empty()) return compare(a.compare.at(0), a.compare.at(1), a.hea_eps);
  if (!a.plot.empty()) return plot_only(a);
  if (a.spec.empty() || a.scenes.empty() || a.out.empty())
    throw Error("sweep needs SPEC.json, --scenes DIR and --out DIR (or --compare OUT_DIR REFERENCE_DIR)");
  run_campaign(a);
}

void setup(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand("sweep",
                                 "Registration parameter sweep (paper 3.4.3): N distorted trials per scene "
                                 "per combination, resumable; or --compare two result sets");
  cmd->add_option("spec", args->spec,
                  "sweep specification (reference JSON format: lists per parameter, "
                  "per-detector values as objects)");
  cmd->add_option("--scenes", args->scenes,
                  "scene folder: images + YOLO .txt boxes, visited in sorted order (required to run a sweep)");
  cmd->add_option("--out", args->out,
                  "output folder (RUNS.json, %07d.json per combination, summary.csv, sweep.png); "
                  "finished combinations there are skipped (required to run a sweep)");
  cmd->add_option("--threads", args->threads, "worker threads over trials (default 1); results do not depend on it")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--trials", args->trials, "trials per scene (default 0 = the spec's N)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", args->seed, "generator seed (default: the spec's seed)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--hea-eps", args->hea_eps,
                  "HEA thresholds in px, comma-separated (default 1,2); the first is plotted")
      ->delimiter(',');
  cmd->add_option("--batch", args->batch, "combinations sharing one distorted image per trial (default 10)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--runs", args->runs, "only these run numbers, e.g. 9 or 1-10,31 (default all)");
  cmd->add_option("--opencv-threads", args->opencv_threads,
                  "OpenCV's internal threads (default: 1 when --threads > 1, else OpenCV's default)");
  cmd->add_option(
         "--policies", args->policies,
         "exact-fast (geotrack's ORB and, for matcher bf, its exact SIMD Hamming or L2 matcher: "
         "the same estimates, faster) or opencv (cv::ORB and the combination's OpenCV matcher); default exact-fast")
      ->check(CLI::IsMember({"exact-fast", "opencv"}));
  cmd->add_option("--trial-images", args->trial_images,
                  "grey (each trial's warp and grey conversion in one exact pass: the registrations see the same "
                  "bytes, faster) or colour (the distorted BGR image through cv::warpPerspective); default grey")
      ->check(CLI::IsMember({"grey", "colour"}));
  cmd->add_flag("--no-plot", args->no_plot, "do not draw sweep.png (default: drawn with gnuplot)");
  cmd->add_option("--compare", args->compare,
                  "OUT_DIR REFERENCE_DIR (or a result file): print per combination our "
                  "HEA/MIoU/time next to the reference; default: run the sweep instead")
      ->expected(2);
  cmd->add_option(
         "--plot", args->plot,
         "RESULT_DIR PNG: only draw the figure of a result set (ours or a stored one); default: run the sweep instead")
      ->expected(2);
  cmd->callback([args] { run(*args); });
}

GEOTRACK_REGISTER_COMMAND("sweep", setup);

}  // namespace cmd_sweep
