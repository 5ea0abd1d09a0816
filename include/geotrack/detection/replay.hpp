// SPDX-License-Identifier: MIT
/// @file `ReplayDetector`: detections read from files, so the output of any external detector can
/// drive the pipeline: per-frame YOLO label files, one MOTChallenge file, or a geo-trax track file.
#pragma once

#include <cctype>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "geotrack/core/error.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/detection/concepts.hpp"
#include "geotrack/io/yolo.hpp"

namespace geotrack::detection {

/// The file layouts a `ReplayDetector` reads.
enum class ReplayFormat {
  yolo_folder,  ///< one YOLO label file per frame: `class xc yc w h [conf]`, normalised (conf 1 when absent)
  mot,          ///< one MOTChallenge file: `frame,id,x,y,w,h,score[,class,...]`, 1-based frames, x,y top-left px
  track_file,   ///< a geo-trax track file: `frame,id,xc,yc,w,h,...,class,conf,...`, 0-based frames (unstabilised box)
};

/// Options of `ReplayDetector` (declared outside the class so `= {}` default arguments work).
struct ReplayOptions {
  /// YOLO folder: file name pattern with one printf integer conversion for the file number,
  /// e.g. "%06d.txt" or "video_%d.txt"; default "%d.txt".
  std::string pattern = "%d.txt";
  /// YOLO folder: file number = frame index + this; default 1 (detectors number frames from 1).
  FrameIndex file_number_offset = 1;
  /// MOT: class of rows without a class column or with a negative one; default 0 (car).
  ClassId default_class = 0;
  /// Image size used to de-normalise YOLO boxes when `detect` gets an empty frame, px; default 0
  /// (then the frame's own size is used and an empty frame is an error).
  int image_w = 0, image_h = 0;
};

/// Detections replayed from files; satisfies `ObjectDetector`.
/// Thread safety: `detect` of the YOLO-folder form reads files and is const-safe only per object;
/// use one object per thread.
class ReplayDetector {
 public:
  using Options = ReplayOptions;

  /// Per-frame YOLO label files in `folder` (missing file = no detection in that frame: YOLO
  /// writers leave frames without detections out). The folder is indexed here: the file numbers
  /// that match the pattern are remembered (`coverage()` says how many frames found a file).
  /// @throws Error when the folder does not exist, the pattern has no integer conversion, or no
  /// file in the folder matches the pattern (the message names the pattern, what the folder
  /// holds and a pattern that would match it).
  [[nodiscard]] static ReplayDetector from_yolo_folder(std::filesystem::path folder, Options o = {}) {
    if (!std::filesystem::is_directory(folder)) throw make_error({folder.string()}, "not a folder of YOLO label files");
    if (o.pattern.find('%') == std::string::npos)
      throw make_error({"", 0, "pattern"}, "needs one printf integer conversion such as %d or %06d", o.pattern);
    ReplayDetector r(ReplayFormat::yolo_folder, std::move(o));
    r.folder_ = std::move(folder);
    r.index_folder();
    return r;
  }
  /// All detections from one MOTChallenge file (1-based frame numbers become 0-based).
  /// @throws Error naming file, line and field for a malformed row.
  [[nodiscard]] static ReplayDetector from_mot_file(const std::filesystem::path& path, Options o = {}) {
    ReplayDetector r(ReplayFormat::mot, std::move(o));
    io::LineReader lr(path);
    std::string_view line;
    while (lr.next(line)) {
      if (io::trim(line).empty() || line.front() == '#') continue;
      const auto f = io::split_fields(line);
      if (f.size() < 7)
        throw make_error(lr.where(),
                         "expected at least 7 fields (frame,id,x,y,w,h,score[,class]), found " + value_text(f.size()));
      const FrameIndex frame = io::parse_int(f[0], lr.where("frame"));
      if (frame < 1) throw make_error(lr.where("frame"), "MOT frame numbers start at 1", f[0]);
      const double x = io::parse_double(f[2], lr.where("x")), y = io::parse_double(f[3], lr.where("y"));
      const double w = io::parse_double(f[4], lr.where("w")), h = io::parse_double(f[5], lr.where("h"));
      const double s = io::parse_double(f[6], lr.where("score"));
      ClassId c = r.options_.default_class;
      if (f.size() >= 8) {
        const auto v = io::parse_int(f[7], lr.where("class"));
        if (v >= 0) c = static_cast<ClassId>(v);
      }
      r.table_[frame - 1].push_back({Box::from_tlwh({x, y, w, h}), c, s});
    }
    return r;
  }
  /// The unstabilised boxes, classes and confidences of a geo-trax track file (14 or 15 columns).
  /// @throws Error naming file, line and field for a malformed row.
  [[nodiscard]] static ReplayDetector from_track_file(const std::filesystem::path& path, Options o = {}) {
    ReplayDetector r(ReplayFormat::track_file, std::move(o));
    io::LineReader lr(path);
    std::string_view line;
    while (lr.next(line)) {
      if (io::trim(line).empty()) continue;
      const auto f = io::split(line, ',');
      if (f.size() < 12)
        throw make_error(lr.where(),
                         "expected at least 12 comma-separated fields of a track file, found " + value_text(f.size()));
      const FrameIndex frame = io::parse_int(f[0], lr.where("frame"));
      const Box b{io::parse_double(f[2], lr.where("xc")), io::parse_double(f[3], lr.where("yc")),
                  io::parse_double(f[4], lr.where("w")), io::parse_double(f[5], lr.where("h"))};
      const auto c = io::parse_int(f[10], lr.where("class"));
      const double s = io::parse_double(f[11], lr.where("conf"));
      r.table_[frame].push_back({b, static_cast<ClassId>(c), s});
    }
    return r;
  }
  /// Detections held in memory, by 0-based frame.
  [[nodiscard]] static ReplayDetector from_table(std::map<FrameIndex, Detections> table, Options o = {}) {
    ReplayDetector r(ReplayFormat::mot, std::move(o));
    r.table_ = std::move(table);
    return r;
  }

  /// The detections of frame k (empty when the source has none for it). The frame is used only
  /// for its size (to de-normalise YOLO boxes).
  /// @throws Error for a malformed YOLO file, or an empty frame without Options::image_w/h.
  [[nodiscard]] Detections detect(const cv::Mat& frame, FrameIndex k) {
    if (format_ != ReplayFormat::yolo_folder) {
      const auto it = table_.find(k);
      return it == table_.end() ? Detections{} : it->second;
    }
    ++coverage_.frames;
    const auto p = yolo_path(k);
    // Indexed at construction; a file written since then is read too.
    if (!numbers_.contains(static_cast<long long>(k + options_.file_number_offset)) && !std::filesystem::exists(p))
      return {};
    ++coverage_.labelled;
    const int w = frame.empty() ? options_.image_w : frame.cols, h = frame.empty() ? options_.image_h : frame.rows;
    if (w <= 0 || h <= 0)
      throw make_error({p.string()}, "YOLO boxes need the image size: give a frame or Options::image_w/h");
    return io::read_yolo_labels(p, w, h);
  }

  /// Path of the YOLO label file of frame k.
  [[nodiscard]] std::filesystem::path yolo_path(FrameIndex k) const {
    char buf[256];
    std::snprintf(buf, sizeof buf, options_.pattern.c_str(), static_cast<long long>(k + options_.file_number_offset));
    return folder_ / buf;
  }
  [[nodiscard]] ReplayFormat format() const noexcept { return format_; }
  [[nodiscard]] const Options& options() const noexcept { return options_; }
  /// Frames with at least one detection (not for the YOLO-folder form, which reads lazily).
  [[nodiscard]] std::size_t frames_in_memory() const noexcept { return table_.size(); }

  /// YOLO folder: how many of the frames asked for so far had a label file, and the file numbers
  /// the folder holds (for the caller's warning when few or none of the frames found one).
  struct Coverage {
    std::size_t frames = 0;      ///< detect() calls
    std::size_t labelled = 0;    ///< ... that found a label file
    std::size_t files = 0;       ///< label files in the folder that match the pattern
    long long first_number = 0;  ///< smallest and largest file number found
    long long last_number = 0;
  };
  [[nodiscard]] const Coverage& coverage() const noexcept { return coverage_; }

 private:
  /// The pattern's fixed text around its integer conversion.
  [[nodiscard]] std::pair<std::string, std::string> pattern_parts() const {
    const auto pos = options_.pattern.find('%');
    const auto end = options_.pattern.find_first_of("di", pos);
    return {options_.pattern.substr(0, pos), end == std::string::npos ? "" : options_.pattern.substr(end + 1)};
  }

  /// Remembers the file numbers that match the pattern. @throws Error when none does.
  void index_folder() {
    const auto [prefix, suffix] = pattern_parts();
    std::vector<std::string> others;
    for (const auto& e : std::filesystem::directory_iterator(folder_)) {
      if (!e.is_regular_file()) continue;
      const std::string name = e.path().filename().string();
      const bool fits =
          name.size() > prefix.size() + suffix.size() && name.starts_with(prefix) && name.ends_with(suffix);
      const std::string_view digits =
          fits ? std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - suffix.size())
               : std::string_view();
      long long n = 0;
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
      // A number counts when the pattern prints it as exactly this name (zero padding included).
      if (fits && ec == std::errc() && ptr == digits.data() + digits.size() &&
          yolo_path(static_cast<FrameIndex>(n - options_.file_number_offset)).filename() == e.path().filename()) {
        numbers_.insert(n);
      } else if (others.size() < 3) {
        others.push_back(name);
      }
    }
    coverage_.files = numbers_.size();
    if (!numbers_.empty()) {
      coverage_.first_number = *numbers_.begin(), coverage_.last_number = *numbers_.rbegin();
      return;
    }
    std::string what = "no file matches the label-file pattern '" + options_.pattern +
                       "' (the number = frame index + " + std::to_string(options_.file_number_offset) + ")";
    if (others.empty()) {
      what += "; the folder holds no files";
    } else {
      what += "; the folder holds e.g. '" + others[0] + "'";
      for (std::size_t i = 1; i < others.size(); ++i) what += ", '" + others[i] + "'";
      // Suggest the pattern of the first file: its last run of digits becomes the conversion.
      const std::string& f = others[0];
      const auto last = f.find_last_of("0123456789");
      if (last != std::string::npos) {
        auto first = last;
        while (first > 0 && std::isdigit(static_cast<unsigned char>(f[first - 1]))) --first;
        what += " - for those, give the pattern '" + f.substr(0, first) + "%d" + f.substr(last + 1) + "'";
      }
      what += " (ReplayOptions::pattern; geotrack extract --yolo-pattern)";
    }
    throw make_error({folder_.string(), 0, "pattern"}, what, options_.pattern);
  }

  ReplayDetector(ReplayFormat f, Options o) : format_(f), options_(std::move(o)) {
    if (options_.pattern.find("%lld") == std::string::npos) {
      // Normalise %d / %0Nd to the long long conversion used by yolo_path.
      const auto pos = options_.pattern.find('%');
      if (pos != std::string::npos) {
        const auto d = options_.pattern.find('d', pos);
        if (d != std::string::npos) options_.pattern.replace(d, 1, "lld");
      }
    }
  }
  ReplayFormat format_;
  Options options_;
  std::filesystem::path folder_;
  std::map<FrameIndex, Detections> table_;
  std::set<long long> numbers_;  ///< YOLO folder: the file numbers present
  Coverage coverage_;
};

}  // namespace geotrack::detection
