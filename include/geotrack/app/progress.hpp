// SPDX-License-Identifier: MIT
/// @file A progress bar for long work: count, rate and ETA on stderr, redrawn at most 10 times a
/// second, silent when stderr is not a terminal or --quiet is given. A host that runs the
/// commands in-process (the Python module) observes every update through a ProgressHook, which
/// may also cancel the work by throwing.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

namespace geotrack::app {

/// How the application layer talks to a terminal, process-wide (the program's --quiet and
/// --verbose; the Python module sets quiet): no progress bars and no warnings on stderr when quiet.
struct GlobalOptions {
  bool quiet = false;    ///< no progress, no summary, no warnings on stderr
  bool verbose = false;  ///< extra diagnostics on stderr
};
/// The process's terminal settings (not synchronised: set them before starting work).
inline GlobalOptions& global_options() {
  static GlobalOptions g;
  return g;
}

/// What a hook throws to cancel long work: work that records a failure and goes on (a batch's
/// video) lets it through.
struct Cancelled : std::exception {
  [[nodiscard]] const char* what() const noexcept override { return "cancelled"; }
};

/// Observer of the progress of long work, installed per thread by a host that embeds the
/// commands (ScopedProgressHook). A Progress created on that thread reports every update to it,
/// from whichever thread updates it; `on_progress` may throw to cancel the work (the exception
/// leaves the command like any error).
struct ProgressHook {
  virtual ~ProgressHook() = default;
  /// @param label what is counted ("extract"); @param done units finished; @param total units (0 = unknown).
  virtual void on_progress(const std::string& label, long long done, long long total) = 0;
  bool draw_bar = true;  ///< draw the terminal bar too (when stderr is a terminal; --quiet is then ignored)
};
/// The hook of the calling thread (nullptr = none).
inline ProgressHook*& current_progress_hook() {
  thread_local ProgressHook* hook = nullptr;
  return hook;
}
/// Installs a hook on the calling thread for its lifetime (the previous one is restored).
class ScopedProgressHook {
 public:
  explicit ScopedProgressHook(ProgressHook* h) : previous_(current_progress_hook()) { current_progress_hook() = h; }
  ScopedProgressHook(const ScopedProgressHook&) = delete;
  ScopedProgressHook& operator=(const ScopedProgressHook&) = delete;
  ~ScopedProgressHook() { current_progress_hook() = previous_; }

 private:
  ProgressHook* previous_;
};

class Progress {
 public:
  /// @param total number of units (0 = unknown); @param unit label such as "frames".
  Progress(std::string label, long long total, std::string unit = "items")
      : label_(std::move(label)),
        unit_(std::move(unit)),
        total_(total),
        hook_(current_progress_hook()),
        enabled_((hook_ ? hook_->draw_bar : !global_options().quiet) && ::isatty(STDERR_FILENO) != 0),
        start_(Clock::now()),
        last_(start_) {}
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  ~Progress() { finish(); }

  void advance(long long n = 1) { update(done_ + n); }
  void update(long long done) {
    done_ = done;
    if (hook_) hook_->on_progress(label_, done_, total_);
    if (!enabled_) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(100) && done_ != total_) return;
    last_ = now;
    draw(now);
  }
  void finish() {
    if (enabled_ && !finished_) {
      draw(Clock::now());
      std::fputc('\n', stderr);
    }
    finished_ = true;
  }
  [[nodiscard]] double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  void draw(Clock::time_point now) {
    const double t = std::chrono::duration<double>(now - start_).count();
    const double rate = t > 0 ? static_cast<double>(done_) / t : 0.0;
    if (total_ > 0) {
      const double frac = static_cast<double>(done_) / static_cast<double>(total_);
      const int width = 30, fill = static_cast<int>(frac * width + 0.5);
      const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
      std::fprintf(stderr, "\r%s [%.*s%*s] %lld/%lld %s  %.1f %s/s  ETA %s ", label_.c_str(), fill,
                   "##############################", width - fill, "", done_, total_, unit_.c_str(), rate,
                   unit_.c_str(), format_time(eta).c_str());
    } else {
      std::fprintf(stderr, "\r%s %lld %s  %.1f %s/s ", label_.c_str(), done_, unit_.c_str(), rate, unit_.c_str());
    }
    std::fflush(stderr);
  }
  static std::string format_time(double s) {
    const long long v = static_cast<long long>(s + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", v / 3600, (v / 60) % 60, v % 60);
    return buf;
  }

  std::string label_, unit_;
  long long total_ = 0, done_ = 0;
  ProgressHook* hook_ = nullptr;
  bool enabled_ = false, finished_ = false;
  Clock::time_point start_, last_;
};

}  // namespace geotrack::app
