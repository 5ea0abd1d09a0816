// SPDX-License-Identifier: MIT
/// @file Frame sources for the pipeline: a video file through cv::VideoCapture (FFmpeg) with the
/// reference's frame range (`cut_frame_left` / `cut_frame_right`), in-memory frames, and a
/// prefetching wrapper that decodes on a second thread while the caller processes.
#pragma once

#include <algorithm>
#include <chrono>
#include <concepts>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::pipeline {

/// A frame a source did not yield, and why (FfmpegVideoSource: damaged or not decodable).
struct FrameIssue {
  FrameIndex frame = 0;  ///< 0-based display index
  std::string what;      ///< e.g. "decoded with errors (concealed)", "not decodable (no picture)"
};

/// The decoder's picture behind a frame delivered as its luma plane only (FfmpegVideoSource with
/// FrameDecode::grey): owns the pixels the frame's image points into and makes the BGR image on
/// demand, for a consumer that needs colour (a detector model), on that consumer's thread.
class ColourPicture {
 public:
  virtual ~ColourPicture() = default;
  /// The frame's BGR image (CV_8UC3): the same pixels the source gives in BGR mode. Thread-safe.
  virtual void bgr(cv::Mat& out) const = 0;
};

/// One decoded frame: its 0-based index in the video and the BGR image; sources that know more
/// (FfmpegVideoSource) add its timestamp and the frames they skipped since the previous one.
/// Decoded to grey (FfmpegVideoSource, FrameDecode::grey), `image` is the decoder's luma plane
/// (CV_8UC1, full size, pointing into `colour`'s picture) and `colour` makes the BGR image.
struct VideoFrame {
  FrameIndex index = 0;
  cv::Mat image;
  std::int64_t pts =
      std::numeric_limits<std::int64_t>::min();  ///< presentation timestamp, stream time base (min = unknown)
  std::vector<FrameIssue> skipped;               ///< frames skipped between the previous frame and this one
  /// Owner of `image`'s pixels and maker of the colour image when `image` is a luma plane; null
  /// for a BGR frame.
  std::shared_ptr<const ColourPicture> colour;
};

/// What is known about a source before reading it.
struct VideoInfo {
  int width = 0, height = 0;    ///< frame size, px (from the container)
  double fps = 0;               ///< frames per second (from the container; 0 = unknown)
  FrameIndex first_frame = 0;   ///< index of the first frame the source yields
  FrameIndex frame_count = -1;  ///< frames the source will yield (-1 = unknown)
};

/// A source of frames in increasing index order: `next(f)` fills f and returns true, or returns
/// false at the end. `info()` describes the stream.
template <class T>
concept FrameSource = requires(T& s, VideoFrame& f) {
  { s.next(f) } -> std::same_as<bool>;
  { s.info() } -> std::convertible_to<VideoInfo>;
};

/// Frame range of the reference configuration (`processing:` section).
struct FrameRange {
  FrameIndex cut_frame_left = 0;    ///< skip this many frames at the start; [0, inf); default 0
  FrameIndex cut_frame_right = -1;  ///< last frame processed, inclusive (-1 = to the end); default -1 (null)
};

/// @throws Error for a negative start or an end before the start.
inline void validate(const FrameRange& r) {
  if (r.cut_frame_left < 0) throw make_error({"", 0, "cut_frame_left"}, "must be >= 0", value_text(r.cut_frame_left));
  if (r.cut_frame_right >= 0 && r.cut_frame_right < r.cut_frame_left)
    throw make_error({"", 0, "cut_frame_right"}, "must be >= cut_frame_left or null", value_text(r.cut_frame_right));
}

/// A video file decoded with cv::VideoCapture (FFmpeg backend). Frames before `cut_frame_left`
/// are grabbed and dropped (exact, unlike seeking by timestamp). Not thread-safe.
class VideoFileSource {
 public:
  /// Opens the file. @throws Error when it cannot be opened or the range is invalid.
  explicit VideoFileSource(const std::filesystem::path& path, FrameRange range = {}) : path_(path), range_(range) {
    validate(range_);
    if (!std::filesystem::exists(path)) throw make_error({path.string()}, "video file not found");
    if (!cap_.open(path.string(), cv::CAP_FFMPEG) && !cap_.open(path.string(), cv::CAP_ANY))
      throw make_error({path.string()}, "cannot open video (OpenCV/FFmpeg)");
    info_.width = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
    info_.height = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
    info_.fps = cap_.get(cv::CAP_PROP_FPS);
    info_.first_frame = range_.cut_frame_left;
    const auto total = static_cast<FrameIndex>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    if (total > 0) {
      FrameIndex last = total - 1;
      if (range_.cut_frame_right >= 0) last = std::min(last, range_.cut_frame_right);
      info_.frame_count = std::max<FrameIndex>(0, last - range_.cut_frame_left + 1);
    } else if (range_.cut_frame_right >= 0) {
      info_.frame_count = range_.cut_frame_right - range_.cut_frame_left + 1;
    }
  }

  [[nodiscard]] bool next(VideoFrame& f) {
    while (next_index_ < range_.cut_frame_left) {
      if (!cap_.grab()) return false;
      ++next_index_;
    }
    if (range_.cut_frame_right >= 0 && next_index_ > range_.cut_frame_right) return false;
    if (!cap_.read(f.image) || f.image.empty()) return false;
    f.index = next_index_++;
    return true;
  }
  [[nodiscard]] VideoInfo info() const { return info_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
  FrameRange range_;
  cv::VideoCapture cap_;
  VideoInfo info_;
  FrameIndex next_index_ = 0;
};

/// Frames held in memory (tests, image sequences), indexed from `first_frame`.
class MatSequenceSource {
 public:
  explicit MatSequenceSource(std::vector<cv::Mat> frames, double fps = 30, FrameIndex first_frame = 0)
      : frames_(std::move(frames)) {
    info_.fps = fps, info_.first_frame = first_frame, info_.frame_count = static_cast<FrameIndex>(frames_.size());
    if (!frames_.empty()) info_.width = frames_.front().cols, info_.height = frames_.front().rows;
  }
  [[nodiscard]] bool next(VideoFrame& f) {
    if (pos_ >= frames_.size()) return false;
    f.index = info_.first_frame + static_cast<FrameIndex>(pos_);
    f.image = frames_[pos_++];
    return true;
  }
  [[nodiscard]] VideoInfo info() const { return info_; }

 private:
  std::vector<cv::Mat> frames_;
  std::size_t pos_ = 0;
  VideoInfo info_;
};

/// Wraps a source and decodes ahead on a second thread into a bounded queue, so decoding overlaps
/// the caller's processing. Frames come out in the same order; an exception thrown by the
/// wrapped source is rethrown from `next`. The wrapped source is used only by the worker thread.
template <FrameSource TSource>
class PrefetchSource {
 public:
  /// @param capacity frames decoded ahead (>= 1); default 3 (a 4K BGR frame is 25 MB).
  explicit PrefetchSource(TSource source, std::size_t capacity = 3)
      : source_(std::move(source)), info_(source_.info()), capacity_(std::max<std::size_t>(1, capacity)) {
    worker_ = std::thread([this] { run(); });
  }
  PrefetchSource(const PrefetchSource&) = delete;
  PrefetchSource& operator=(const PrefetchSource&) = delete;
  ~PrefetchSource() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

  [[nodiscard]] bool next(VideoFrame& f) {
    std::unique_lock lock(mutex_);
    const auto t0 = std::chrono::steady_clock::now();
    cv_.wait(lock, [this] { return !queue_.empty() || done_; });
    wait_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (queue_.empty()) {
      if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
      return false;
    }
    f = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    cv_.notify_all();
    return true;
  }
  [[nodiscard]] VideoInfo info() const { return info_; }
  /// Total time `next` waited for the decoder (ms): ~0 when decoding keeps up.
  [[nodiscard]] double wait_ms() const {
    std::lock_guard lock(mutex_);
    return wait_ms_;
  }
  /// Total time the worker spent decoding (ms).
  [[nodiscard]] double decode_ms() const {
    std::lock_guard lock(mutex_);
    return decode_ms_;
  }
  /// The wrapped source, for what it reports at the end of the stream (FfmpegVideoSource's
  /// issues and stop reason). Only once `next` has returned false: the worker has then stopped.
  [[nodiscard]] const TSource& source() const {
    std::lock_guard lock(mutex_);
    if (!done_) throw make_error({"", 0, "PrefetchSource"}, "source() is only available at the end of the stream");
    return source_;
  }

 private:
  void run() {
    try {
      while (true) {
        {
          std::unique_lock lock(mutex_);
          cv_.wait(lock, [this] { return queue_.size() < capacity_ || stop_; });
          if (stop_) break;
        }
        VideoFrame f;
        const auto t0 = std::chrono::steady_clock::now();
        const bool ok = source_.next(f);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard lock(mutex_);
        decode_ms_ += ms;
        if (!ok) break;
        queue_.push_back(std::move(f));
        cv_.notify_all();
      }
    } catch (...) {
      std::lock_guard lock(mutex_);
      error_ = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
  }

  TSource source_;
  VideoInfo info_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<VideoFrame> queue_;
  bool stop_ = false, done_ = false;
  std::exception_ptr error_;
  double wait_ms_ = 0, decode_ms_ = 0;
  std::thread worker_;  // last: starts after every other member is initialised
};

}  // namespace geotrack::pipeline
