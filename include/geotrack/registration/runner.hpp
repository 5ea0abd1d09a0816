// SPDX-License-Identifier: MIT
/// @file StabilizationRunner: registers a batch of frames concurrently on N threads (one
/// Registrar per thread, all sharing the cached reference read-only) and applies the failure
/// policy in frame order afterwards, so the output is the same for 1 and N threads.
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "geotrack/core/box.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/registration/concepts.hpp"
#include "geotrack/registration/reference_frame.hpp"
#include "geotrack/registration/report.hpp"

namespace geotrack::registration {

/// A FrameRegistrar whose reference can be taken from one instance and shared with others
/// (every `Registrar<F, M, R>`).
template <class T>
concept SharedReferenceRegistrar = FrameRegistrar<T> && requires(T& r, SharedReference ref) {
  { r.reference() } -> std::convertible_to<SharedReference>;
  r.set_reference(ref);
};

/// Frame-level parallel registration with a deterministic result.
///
/// Each frame's estimate depends only on that frame and the shared reference (the policies are
/// deterministic: OpenCV's ORB, the exact matchers, seeded robust fitters), so frames can be
/// registered in any order on any thread. The failure policy (stabilo's:
/// benchmark mode -> identity; else the last good homography *in frame order*; else
/// unchanged) is applied afterwards, sequentially, and carries over between batches.
///
/// Thread safety: the runner itself is not thread-safe (call it from one thread); it owns one
/// registrar per worker, created by the factory on the calling thread.
/// @tparam TRegistrar e.g. PaperRegistrar or FastRegistrar
template <SharedReferenceRegistrar TRegistrar>
class StabilizationRunner {
 public:
  struct Options {
    int threads = 1;  ///< worker threads (frames registered concurrently), >= 1
  };
  using Factory = std::function<TRegistrar()>;

  /// @throws Error when threads < 1; whatever the factory throws.
  explicit StabilizationRunner(
      Options o = {}, Factory factory = [] { return TRegistrar(); })
      : options_(o) {
    if (o.threads < 1) throw make_error({"", 0, "threads"}, "must be >= 1", value_text(o.threads));
    registrars_.reserve(static_cast<std::size_t>(o.threads));
    for (int i = 0; i < o.threads; ++i) registrars_.push_back(factory());
  }

  [[nodiscard]] const Options& options() const noexcept { return options_; }
  [[nodiscard]] TRegistrar& registrar(std::size_t i = 0) { return registrars_.at(i); }

  /// Computes the reference once (on the calling thread) and shares it with every worker;
  /// clears the failure policy's history.
  RegistrationReport set_reference(const cv::Mat& frame, std::span<const Box> boxes) {
    RegistrationReport rep = registrars_[0].set_reference(frame, boxes);
    for (std::size_t i = 1; i < registrars_.size(); ++i) registrars_[i].set_reference(registrars_[0].reference());
    failure_.reset();
    return rep;
  }

  /// Registers frames[i] with boxes[i] (boxes may be empty: no masks) and returns one report per
  /// frame, in frame order, after the failure policy.
  /// @pre a reference is set (asserted). @throws Error for mismatched spans; the first exception a worker
  /// throws (after all workers stopped).
  std::vector<RegistrationReport> register_frames(std::span<const cv::Mat> frames,
                                                  std::span<const std::vector<Box>> boxes = {}) {
    if (!boxes.empty() && boxes.size() != frames.size())
      throw make_error({"", 0, "boxes"}, "one box list per frame expected",
                       std::to_string(boxes.size()) + " lists for " + std::to_string(frames.size()) + " frames");
    std::vector<RegistrationReport> out(frames.size());
    std::atomic<std::size_t> next{0};
    std::atomic<bool> abort{false};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    const auto work = [&](std::size_t w) {
      try {
        for (std::size_t i; !abort && (i = next++) < frames.size();) {
          const std::span<const Box> b = boxes.empty() ? std::span<const Box>() : std::span<const Box>(boxes[i]);
          out[i] = registrars_[w].register_frame(frames[i], b);
        }
      } catch (...) {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        abort = true;
      }
    };
    const std::size_t nthreads = std::min(registrars_.size(), std::max<std::size_t>(1, frames.size()));
    if (nthreads <= 1) {
      work(0);
    } else {
      std::vector<std::thread> pool;
      for (std::size_t w = 1; w < nthreads; ++w) pool.emplace_back(work, w);
      work(0);
      for (auto& t : pool) t.join();
    }
    if (failure) std::rethrow_exception(failure);
    apply_failure_policy(out);
    return out;
  }

  /// Forgets the last good homography (e.g. at a cut).
  void reset_history() noexcept { failure_.reset(); }
  /// Shares a reference built elsewhere (a checkpoint's) with every worker, keeping the failure
  /// policy's state; the policy's state itself, and its restoration.
  void adopt_reference(const SharedReference& ref) {
    for (auto& r : registrars_) r.set_reference(ref);
  }
  [[nodiscard]] const FailurePolicy& failure_policy() const noexcept { return failure_; }
  void set_failure_policy(const FailurePolicy& f) noexcept { failure_ = f; }

 private:
  void apply_failure_policy(std::vector<RegistrationReport>& reps) {
    bool benchmark = false;
    if constexpr (requires(TRegistrar & r) { r.options().benchmark_mode; })
      benchmark = registrars_[0].options().benchmark_mode;
    for (RegistrationReport& r : reps) failure_.apply(r, benchmark);
  }

  Options options_;
  std::vector<TRegistrar> registrars_;
  FailurePolicy failure_;
};

}  // namespace geotrack::registration
