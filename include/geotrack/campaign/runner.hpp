// SPDX-License-Identifier: MIT
/// @file The grid runner of the registration campaign (paper §3.4.3; stabilo-optimize):
/// for every combination of a sweep, N trials per scene over a scene folder in sorted order,
/// one seeded stream across scenes and trials, parallel over trials with results independent of
/// the thread count, resumable (a finished combination is skipped), outputs written atomically.
#pragma once

#include <opencv2/core.hpp>

#include <atomic>
#include <chrono>
#include <ctime>
#include <exception>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <utility>
#include <vector>

#include "geotrack/campaign/distortion.hpp"
#include "geotrack/campaign/results.hpp"
#include "geotrack/campaign/scenes.hpp"
#include "geotrack/campaign/spec.hpp"
#include "geotrack/core/rng.hpp"
#include "geotrack/metrics/registration.hpp"
#include "geotrack/registration/registrar.hpp"
#include "geotrack/version.hpp"

namespace geotrack::campaign {

/// What one registration returns to the runner: the estimate original <- distorted.
struct Estimate {
  Status status = Status::failed;
  Homography ref_from_cur = Homography::Identity();  ///< the benchmark-mode estimate (identity on failure)
};

/// The minimal registrar the runner drives: a reference frame with its boxes, then frames with
/// their boxes. Any registration::Registrar fits through a small adaptor (see cmd_sweep.cpp).
template <class T>
concept TrialRegistrar = requires(T& r, const cv::Mat& f, std::span<const Box> b) {
  r.set_reference(f, b);
  { r.register_frame(f, b) } -> std::convertible_to<Estimate>;
};

/// A TrialRegistrar that can also split a registration into detection and matching, so that
/// combinations with the same detection settings share one trial's features
/// (RunnerOptions::share_features).
template <class T>
concept FeatureTrialRegistrar = TrialRegistrar<T> &&
    requires(T& r, const cv::Mat& f, std::span<const Box> b, const registration::FrameFeatures& ff) {
  { r.detect_frame(f, b) } -> std::same_as<registration::FrameFeatures>;
  { r.register_features(ff) } -> std::convertible_to<Estimate>;
};

/// A TrialRegistrar whose reference features can be computed once and handed to others (the
/// threads' and the batch's registrars with the same reference settings, `same_reference`).
template <class T>
concept ReferenceSharingRegistrar = TrialRegistrar<T> &&
    requires(T& r, const T& cr, registration::SharedReference ref) {
  { cr.reference() } -> std::convertible_to<registration::SharedReference>;
  r.set_reference(ref);
};

/// A type-erased TrialRegistrar (one per worker thread and combination).
class AnyRegistrar {
 public:
  AnyRegistrar() = default;
  template <TrialRegistrar T>
  explicit AnyRegistrar(T r) {
    auto p = std::make_shared<T>(std::move(r));
    set_ref_ = [p](const cv::Mat& f, std::span<const Box> b) { p->set_reference(f, b); };
    reg_ = [p](const cv::Mat& f, std::span<const Box> b) -> Estimate { return p->register_frame(f, b); };
    if constexpr (FeatureTrialRegistrar<T>) {
      detect_ = [p](const cv::Mat& f, std::span<const Box> b) { return p->detect_frame(f, b); };
      reg_features_ = [p](const registration::FrameFeatures& ff) -> Estimate { return p->register_features(ff); };
    }
    if constexpr (ReferenceSharingRegistrar<T>) {
      get_ref_ = [p] { return registration::SharedReference(p->reference()); };
      adopt_ref_ = [p](registration::SharedReference ref) { p->set_reference(std::move(ref)); };
    }
  }
  void set_reference(const cv::Mat& f, std::span<const Box> b) { set_ref_(f, b); }
  [[nodiscard]] Estimate register_frame(const cv::Mat& f, std::span<const Box> b) { return reg_(f, b); }
  /// Whether detect_frame / register_features are available (a FeatureTrialRegistrar).
  [[nodiscard]] bool splits() const noexcept { return static_cast<bool>(detect_); }
  /// @pre splits()
  [[nodiscard]] registration::FrameFeatures detect_frame(const cv::Mat& f, std::span<const Box> b) {
    return detect_(f, b);
  }
  /// @pre splits()
  [[nodiscard]] Estimate register_features(const registration::FrameFeatures& ff) { return reg_features_(ff); }
  /// Whether reference / adopt_reference are available (a ReferenceSharingRegistrar).
  [[nodiscard]] bool shares_reference() const noexcept { return static_cast<bool>(get_ref_); }
  /// @pre shares_reference() and set_reference was called
  [[nodiscard]] registration::SharedReference reference() const { return get_ref_(); }
  /// @pre shares_reference()
  void adopt_reference(registration::SharedReference ref) { adopt_ref_(std::move(ref)); }
  [[nodiscard]] explicit operator bool() const noexcept { return static_cast<bool>(reg_); }

 private:
  std::function<void(const cv::Mat&, std::span<const Box>)> set_ref_;
  std::function<Estimate(const cv::Mat&, std::span<const Box>)> reg_;
  std::function<registration::FrameFeatures(const cv::Mat&, std::span<const Box>)> detect_;
  std::function<Estimate(const registration::FrameFeatures&)> reg_features_;
  std::function<registration::SharedReference()> get_ref_;
  std::function<void(registration::SharedReference)> adopt_ref_;
};

/// Builds a registrar for one combination's parameters. @throws Error for parameters the
/// registration does not support (the runner lets it propagate before any work starts).
using RegistrarFactory = std::function<AnyRegistrar(const RegistrationParams&)>;

struct RunnerOptions {
  int threads = 1;                    ///< worker threads over trials (>= 1); results do not depend on it
  int trials = 0;                     ///< N per scene; 0 = the spec's `N`
  std::optional<std::uint32_t> seed;  ///< overrides the spec's `seed`
  int batch_size = 10;                ///< combinations sharing one distorted image per trial (>= 1)
  /// Combinations of a batch with the same detection settings (same_detection) detect a trial's
  /// features once and match them each with their own settings: same estimates, ~10x less work
  /// for a sweep over ratios; each combination's time is the shared detection time plus its own
  /// matching and fit. Needs registrars that split (FeatureTrialRegistrar) and a factory whose
  /// detection depends only on the parameters same_detection compares.
  bool share_features = true;
  /// What the registrars get of each trial: `grey` makes the grey image with the warp in one
  /// pass (same bytes as converting the colour image, half the cost of a trial image), for
  /// registrars that convert frames to grey first (all of geotrack's; `geotrack sweep` uses it);
  /// `colour` (the default, for any registrar) the distorted BGR image.
  TrialImage trial_image = TrialImage::colour;
  DistortionOptions distortion{};
  std::vector<double> hea_epsilons_px = {1.0, 2.0};  ///< HEA thresholds of the summary CSV
  /// Computes only the runs it accepts (default: all); RUNS.json always indexes the whole sweep,
  /// so a sweep can be computed in parts into the same folder.
  std::function<bool(int run)> select;
  /// Called after each registration with (done, total) registrations of this call (serialised).
  std::function<void(long long, long long)> progress;
  /// Called with one line of text for notable events (skipped runs, dropped trials).
  std::function<void(const std::string&)> log;
};

inline void validate(const RunnerOptions& o) {
  if (o.threads < 1) throw make_error({"", 0, "threads"}, "must be >= 1", value_text(o.threads));
  if (o.trials < 0) throw make_error({"", 0, "trials"}, "must be >= 0", value_text(o.trials));
  if (o.batch_size < 1) throw make_error({"", 0, "batch_size"}, "must be >= 1", value_text(o.batch_size));
  for (double e : o.hea_epsilons_px)
    if (!(e > 0)) throw make_error({"", 0, "hea_epsilons_px"}, "must be > 0", value_text(e));
  validate(o.distortion);
}

/// What a run did.
struct [[nodiscard]] SweepReport {
  Status status = Status::ok;
  std::size_t combinations = 0;  ///< in the spec
  std::size_t skipped = 0;       ///< already finished in the output folder
  std::size_t computed = 0;
  long long registrations = 0;  ///< computed in this call
  std::size_t dropped = 0;      ///< trials whose registration threw
  double wall_s = 0;
};

namespace detail {

struct Slot {
  bool done = false, dropped = false;
  double iou = 0, poly = 0, herr = 0, ce = 0, time_s = 0, cpu_s = 0;
  Status status = Status::failed;
};

/// CPU time of the calling thread (s): with OpenCV's internal threads off (--threads > 1), the
/// cost of a registration that does not depend on how loaded the machine is.
inline double thread_cpu_s() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline Json runs_index(const std::vector<Combination>& combos, int threads) {
  Json meta = Json::object();
  const std::time_t now = std::time(nullptr);
  char date[32], tim[32];
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(date, sizeof date, "%d/%m/%Y", &tm);
  std::strftime(tim, sizeof tim, "%H:%M:%S", &tm);
  meta["start_date"] = date;
  meta["start_time"] = tim;
  meta["software"] = {{"geotrack", GEOTRACK_VERSION_STRING}, {"opencv", CV_VERSION}};
  meta["hardware"] = {{"cpu_cores", std::to_string(std::thread::hardware_concurrency()) + " core(s)"},
                      {"worker_threads", threads}};
  Json runs = Json::object();
  for (const auto& c : combos) {
    Json e = Json::object();
    e["N"] = c.trials;
    e["seed"] = c.seed;
    for (const auto& [k, v] : c.params.items()) e[k] = v;
    runs[std::to_string(c.run)] = std::move(e);
  }
  return Json{{"metadata", meta}, {"run_number", runs}};
}

/// True when `file` holds this combination finished; throws when it holds a different one.
inline bool already_done(const std::filesystem::path& file, const Combination& c, const std::vector<Scene>& scenes,
                         CombinationResult& out) {
  if (!std::filesystem::exists(file)) return false;
  out = read_combination(file);
  if (out.params != c.params)
    throw make_error({file.string()}, "the output folder holds a different run " + value_text(c.run) +
                                          " (other parameters); use another --out folder");
  if (out.scenes.size() != scenes.size()) return false;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    if (out.scenes[i].name != scenes[i].name) return false;
    kept += out.scenes[i].size();
  }
  return kept + out.dropped == scenes.size() * static_cast<std::size_t>(c.trials);
}

}  // namespace detail

/// Runs (or resumes) a sweep into `out_dir`: `RUNS.json`, one `%07d.json` per combination,
/// `summary.csv`. Combinations whose file already holds all trials are skipped.
/// @throws Error for invalid options, a registrar the factory refuses, an output folder holding a
/// different sweep, or I/O failures; files written before the error stay valid (atomic writes).
/// Thread safety: the factory is called on the calling thread; each worker owns its registrars.
inline SweepReport run_sweep(std::vector<Combination> combos, const std::vector<Scene>& scenes,
                             const RegistrarFactory& factory, const std::filesystem::path& out_dir,
                             const RunnerOptions& opt = {}) {
  validate(opt);
  if (scenes.empty()) throw make_error({"", 0, "scenes"}, "no scene to run on");
  const auto t_start = std::chrono::steady_clock::now();
  for (auto& c : combos) {
    if (opt.trials > 0) c.trials = opt.trials;
    if (opt.seed) c.seed = *opt.seed;
  }
  std::filesystem::create_directories(out_dir);
  SweepReport rep;
  rep.combinations = combos.size();

  // RUNS.json: the index of the whole sweep; a folder holding another sweep is refused.
  const Json index = detail::runs_index(combos, opt.threads);
  const auto runs_path = out_dir / "RUNS.json";
  if (std::filesystem::exists(runs_path)) {
    Json old;
    try {
      old = Json::parse(io::read_file(runs_path));
    } catch (const Json::exception& e) {  // parse_error, and out_of_range for numbers such as 1e999
      throw make_error({runs_path.string()}, std::string("malformed JSON: ") + e.what());
    }
    if (!old.contains("run_number") || old["run_number"] != index["run_number"])
      throw make_error({runs_path.string()}, "the output folder holds a different sweep; use another --out folder");
  } else {
    io::write_file_atomic(runs_path, index.dump(4) + "\n");
  }

  std::vector<std::pair<int, CombinationResult>> finished;
  std::vector<const Combination*> pending;
  for (const auto& c : combos) {
    if (opt.select && !opt.select(c.run)) continue;
    CombinationResult r;
    if (detail::already_done(out_dir / run_file_name(c.run), c, scenes, r)) {
      finished.emplace_back(c.run, std::move(r));
      ++rep.skipped;
      if (opt.log) opt.log("run " + std::to_string(c.run) + ": already finished, skipped");
    } else {
      pending.push_back(&c);
    }
  }
  long long total = 0;
  for (const auto* c : pending) total += static_cast<long long>(c->trials) * static_cast<long long>(scenes.size());
  std::atomic<long long> done{0};
  std::mutex progress_mutex;

  auto write_summary = [&] {
    std::sort(finished.begin(), finished.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    io::write_file_atomic(out_dir / "summary.csv", summary_csv(finished, opt.hea_epsilons_px));
  };

  for (std::size_t b0 = 0; b0 < pending.size();) {
    // A batch: consecutive pending combinations with the same N and seed (same distortions).
    std::vector<const Combination*> batch{pending[b0]};
    std::size_t b1 = b0 + 1;
    while (b1 < pending.size() && batch.size() < static_cast<std::size_t>(opt.batch_size) &&
           pending[b1]->trials == batch[0]->trials && pending[b1]->seed == batch[0]->seed)
      batch.push_back(pending[b1++]);
    b0 = b1;
    const int n_trials = batch[0]->trials;
    const std::size_t nc = batch.size();

    // All draws first, sequentially: one stream across scenes and trials.
    Rng rng(batch[0]->seed);
    std::vector<std::vector<DistortionDraw>> draws(scenes.size());
    for (std::size_t s = 0; s < scenes.size(); ++s)
      for (int t = 0; t < n_trials; ++t)
        draws[s].push_back(draw_distortion(rng, scenes[s].image.cols, scenes[s].image.rows, opt.distortion));

    const int nthreads = std::max(1, std::min(opt.threads, n_trials));
    std::vector<std::vector<AnyRegistrar>> regs(static_cast<std::size_t>(nthreads));
    for (auto& per_thread : regs)
      for (const auto* c : batch) per_thread.push_back(factory(c->reg));

    // Feature sharing: group[c] = the first combination of the batch with c's detection settings;
    // leads[c] = c has followers (it detects and keeps the features of the trial).
    std::vector<std::size_t> group(nc);
    std::vector<bool> leads(nc, false);
    const bool can_share = opt.share_features && regs[0][0].splits();
    for (std::size_t c = 0; c < nc; ++c) {
      group[c] = c;
      for (std::size_t g = 0; can_share && g < c; ++g)
        if (group[g] == g && same_detection(batch[g]->reg, batch[c]->reg)) {
          group[c] = g;
          leads[g] = true;
          break;
        }
    }

    // slots[c][s][t]
    std::vector<std::vector<std::vector<detail::Slot>>> slots(
        nc, std::vector<std::vector<detail::Slot>>(scenes.size(),
                                                   std::vector<detail::Slot>(static_cast<std::size_t>(n_trials))));
    std::mutex log_mutex;
    // One pool over all (scene, trial) items in scene order, so that no thread waits at a scene's
    // end. A scene's reference features are computed once per reference setting (not per
    // thread and combination) where the registrars can share them, by the first thread that
    // reaches the scene; the others adopt them.
    struct SceneReferences {
      std::once_flag once;
      std::vector<registration::SharedReference> ref;  ///< per combination; null: not shared
    };
    const auto scene_references = std::make_unique<SceneReferences[]>(scenes.size());
    auto prepare_scene = [&](std::size_t tid, std::size_t s) {
      const Scene& scene = scenes[s];
      SceneReferences& sr = scene_references[s];
      std::call_once(sr.once, [&] {
        std::vector<registration::SharedReference> ref(nc);
        for (std::size_t c = 0; c < nc; ++c) {
          if (!regs[tid][c].shares_reference()) continue;
          for (std::size_t g = 0; g < c && !ref[c]; ++g)
            if (ref[g] && same_reference(batch[g]->reg, batch[c]->reg)) ref[c] = ref[g];
          if (!ref[c]) {
            regs[tid][c].set_reference(scene.image, scene.boxes);
            ref[c] = regs[tid][c].reference();
          }
        }
        sr.ref = std::move(ref);
      });
      for (std::size_t c = 0; c < nc; ++c) {
        if (sr.ref[c])
          regs[tid][c].adopt_reference(sr.ref[c]);
        else
          regs[tid][c].set_reference(scene.image, scene.boxes);
      }
    };
    const long long n_items = static_cast<long long>(scenes.size()) * n_trials;
    {
      std::atomic<long long> next{0};
      std::exception_ptr failure;
      std::mutex failure_mutex;
      std::atomic<bool> abort{false};
      auto work = [&](std::size_t tid) {
        struct SharedFeatures {
          registration::FrameFeatures features;
          double time_s = 0, cpu_s = 0;
        };
        std::vector<std::optional<SharedFeatures>> shared(nc);
        TrialScratch trial_scratch;
        std::size_t current = scenes.size();  // the scene this thread's registrars are set up for
        try {
          for (long long item; !abort && (item = next++) < n_items;) {
            const auto s = static_cast<std::size_t>(item / n_trials);
            const auto t = static_cast<int>(item % n_trials);
            if (s != current) prepare_scene(tid, current = s);
            const Scene& scene = scenes[s];
            const DistortionDraw& d = draws[s][static_cast<std::size_t>(t)];
            const Homography h = true_homography(d, scene.image.cols, scene.image.rows);
            const cv::Mat& img = make_trial_image(scene.image, d, opt.trial_image, trial_scratch);
            const std::vector<Box> wb = warp_boxes(scene.boxes, h, scene.image.cols, scene.image.rows);
            for (auto& f : shared) f.reset();
            for (std::size_t c = 0; c < nc; ++c) {
              detail::Slot& slot = slots[c][s][static_cast<std::size_t>(t)];
              AnyRegistrar& reg = regs[tid][c];
              Estimate est;
              const double c0 = detail::thread_cpu_s();
              const auto t0 = std::chrono::steady_clock::now();
              double extra_s = 0, extra_cpu_s = 0;  // the shared detection's cost, for members of a group
              try {
                const std::size_t g = group[c];
                if (g != c && shared[g]) {
                  est = reg.register_features(shared[g]->features);
                  extra_s = shared[g]->time_s, extra_cpu_s = shared[g]->cpu_s;
                } else if (g == c && leads[c]) {
                  auto& sh = shared[c].emplace();
                  sh.features = reg.detect_frame(img, wb);
                  sh.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                  sh.cpu_s = detail::thread_cpu_s() - c0;
                  est = reg.register_features(sh.features);
                } else {
                  est = reg.register_frame(img, wb);
                }
              } catch (const std::exception& e) {
                slot.dropped = true;
                if (opt.log) {
                  std::lock_guard lock(log_mutex);
                  opt.log("run " + std::to_string(batch[c]->run) + ", " + scene.name + ", trial " + std::to_string(t) +
                          ": registration threw, trial dropped: " + e.what());
                }
              }
              const auto t1 = std::chrono::steady_clock::now();
              const double c1 = detail::thread_cpu_s();
              if (!slot.dropped) {
                slot.time_s = std::chrono::duration<double>(t1 - t0).count() + extra_s;
                slot.cpu_s = c1 - c0 + extra_cpu_s;
                slot.status = est.status;
                slot.ce = metrics::mean_corner_error(h, est.ref_from_cur, scene.image.cols, scene.image.rows);
                slot.herr = metrics::homography_error_norm(h, est.ref_from_cur);
                slot.iou = metrics::miou_aabb(scene.boxes, wb, est.ref_from_cur);
                slot.poly = metrics::miou_polygon(scene.boxes, h, est.ref_from_cur);
              }
              slot.done = true;
              const long long k = ++done;
              if (opt.progress) {
                std::lock_guard lock(progress_mutex);
                opt.progress(k, total);
              }
            }
          }
        } catch (...) {
          std::lock_guard lock(failure_mutex);
          if (!failure) failure = std::current_exception();
          abort = true;
        }
      };
      if (nthreads == 1) {
        work(0);
      } else {
        std::vector<std::jthread> pool;
        for (int i = 0; i < nthreads; ++i) pool.emplace_back(work, static_cast<std::size_t>(i));
      }
      if (failure) std::rethrow_exception(failure);
    }

    for (std::size_t c = 0; c < nc; ++c) {
      CombinationResult r;
      r.params = batch[c]->params;
      for (std::size_t s = 0; s < scenes.size(); ++s) {
        SceneResult sr;
        sr.name = scenes[s].name;
        for (const auto& slot : slots[c][s]) {
          if (slot.dropped) {
            ++r.dropped;
            continue;
          }
          sr.mean_iou.push_back(slot.iou);
          sr.mean_iou_polygon.push_back(slot.poly);
          sr.homography_error_norm.push_back(slot.herr);
          sr.mean_corner_error.push_back(slot.ce);
          sr.computation_time.push_back(slot.time_s);
          sr.cpu_time.push_back(slot.cpu_s);
          sr.status.emplace_back(to_string(slot.status));
        }
        r.scenes.push_back(std::move(sr));
      }
      r.file = out_dir / run_file_name(batch[c]->run);
      io::write_file_atomic(r.file, to_json(r).dump(1) + "\n");
      rep.dropped += r.dropped;
      ++rep.computed;
      finished.emplace_back(batch[c]->run, std::move(r));
    }
    write_summary();
  }
  if (pending.empty()) write_summary();
  rep.registrations = done;
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return rep;
}

}  // namespace geotrack::campaign
