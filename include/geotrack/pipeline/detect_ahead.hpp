// SPDX-License-Identifier: MIT
/// @file `DetectAhead`: the queue of frames read ahead of the pipeline's run loop and detected, in
/// order, on a detection thread of their own (or inline), so that a slow detector (a model on the
/// CPU) runs beside the registration, tracking and sink of the frames before.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <span>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "geotrack/core/tables.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/pipeline/sink.hpp"
#include "geotrack/pipeline/video.hpp"

namespace geotrack::pipeline {

/// One frame read from the source, and once detected its detections.
struct PendingFrame {
  VideoFrame frame;
  FrameResult result;      ///< ms.decode_wait_ms on reading, ms.detect_ms once detected
  Detections detections;   ///< the detector's output for the frame
  std::vector<Box> boxes;  ///< their boxes (the registration's exclusion masks)
};

/// A FIFO of frames that are detected in groups of `group` frames (one detector call per group:
/// a batch detector's `detect_batch`, else `detect` frame by frame), in the order they were
/// pushed, either on a thread of its own (`threaded`) or on the caller's thread when `front`
/// needs a frame that is not detected yet.
///
/// Threads: push, close, size, front and pop_front belong to one thread (the run loop); the
/// detect function runs on the detection thread only (threaded) and is the only code there, so
/// the detector is used by one thread at a time. A group's frames stay in place (std::deque keeps
/// references on push_back / pop_front) until the run loop pops them, which it does only once
/// they are detected.
///
/// Errors: an exception thrown by the detect function is kept for the group's first frame;
/// `front` rethrows it when that frame comes up, after every frame before it was taken. The
/// detection thread then detects nothing more.
class DetectAhead {
 public:
  /// Fills the frames' detections, boxes and result.ms.detect_ms; may throw.
  using DetectFn = std::function<void(std::span<PendingFrame* const>)>;

  /// @param group frames per detector call (>= 1). @param threaded detect on a thread of its own.
  DetectAhead(std::size_t group, bool threaded, DetectFn fn)
      : group_(std::max<std::size_t>(1, group)), fn_(std::move(fn)) {
    if (threaded) worker_ = std::thread([this] { work(); });
  }
  DetectAhead(const DetectAhead&) = delete;
  DetectAhead& operator=(const DetectAhead&) = delete;
  /// Stops the detection thread after the group it is detecting (a detector call is not cut short).
  ~DetectAhead() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  /// Queues a frame for detection.
  void push(VideoFrame f, double decode_wait_ms) {
    {
      std::lock_guard lock(mutex_);
      PendingFrame& p = queue_.emplace_back();
      p.frame = std::move(f);
      p.result.frame = p.frame.index;
      p.result.ms.decode_wait_ms = decode_wait_ms;
      ++pushed_;
    }
    cv_.notify_all();
  }
  /// No more frames will come: the last group may be shorter.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  /// Frames pushed and not popped yet.
  [[nodiscard]] std::size_t size() const {
    std::lock_guard lock(mutex_);
    return queue_.size();
  }
  /// The oldest frame, once detected (waits for the detection thread, or detects its group here).
  /// @throws the detector's exception when the frame's group failed; std::logic_error when empty.
  [[nodiscard]] PendingFrame& front() {
    std::unique_lock lock(mutex_);
    if (queue_.empty()) throw std::logic_error("DetectAhead::front: no frame queued");
    if (!worker_.joinable()) {
      if (done_ == popped_ && !error_) {  // detect the front's group on this thread
        const std::size_t n = std::min(group_, pushed_ - claimed_);
        if (n == 0) throw std::logic_error("DetectAhead::front: the queued frames' detection failed before");
        std::vector<PendingFrame*> g = claim(n);
        lock.unlock();
        fn_(g);  // an exception propagates from here; the queue is then abandoned
        lock.lock();
        done_ += n;
      }
    } else {
      cv_.wait(lock, [this] { return done_ > popped_ || error_; });
    }
    if (done_ == popped_) std::rethrow_exception(error_);
    return queue_.front();
  }
  /// Drops the oldest frame (after `front`).
  void pop_front() {
    std::lock_guard lock(mutex_);
    queue_.pop_front();
    ++popped_;
  }

 private:
  /// The next `n` unclaimed frames (under the lock).
  std::vector<PendingFrame*> claim(std::size_t n) {
    std::vector<PendingFrame*> g;
    for (std::size_t i = 0; i < n; ++i) g.push_back(&queue_[claimed_ - popped_ + i]);
    claimed_ += n;
    return g;
  }
  void work() {
    std::unique_lock lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || pushed_ - claimed_ >= group_ || (closed_ && pushed_ > claimed_); });
      if (stop_) return;
      const std::size_t n = std::min(group_, pushed_ - claimed_);
      std::vector<PendingFrame*> g = claim(n);
      lock.unlock();
      std::exception_ptr e;
      try {
        fn_(g);
      } catch (...) {
        e = std::current_exception();
      }
      lock.lock();
      if (e) {
        error_ = e;
        cv_.notify_all();
        return;
      }
      done_ += n;
      cv_.notify_all();
    }
  }

  std::size_t group_;
  DetectFn fn_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<PendingFrame> queue_;
  // Frames counted from the start: pushed, taken by a detector call, detected, popped.
  std::size_t pushed_ = 0, claimed_ = 0, done_ = 0, popped_ = 0;
  bool closed_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread worker_;  // last: starts after every other member is initialised
};

}  // namespace geotrack::pipeline
