// SPDX-License-Identifier: MIT
/// @file The batch report (docs/cluster.md, "The report"): one status record per video, written
/// atomically by the shard that processes it (`<report dir>/batch_status/<stem>-<hash>.json`, so
/// shards never write the same file), and the report over all videos of the batch that every shard
/// rewrites at its end from those records: `batch_report.json` and the readable
/// `batch_report.txt` (video, status, frames processed, error message, time).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <iterator>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "geotrack/core/md5.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::app {

/// A video's outcome in the report.
enum class VideoState : std::uint8_t {
  ok,         ///< every stage finished, the video decoded completely
  damaged,    ///< finished, with frames skipped as damaged or not decodable
  truncated,  ///< finished on the frames that decoded; the video ends early
  failed,     ///< a stage stopped with an error (no outputs of it)
  running,    ///< started and not finished (the process was killed, or is still at work)
  pending,    ///< not started yet
};
/// The status words of the report, in VideoState's order.
inline constexpr const char* kStatuses[] = {"ok", "damaged", "truncated", "failed", "running", "pending"};
[[nodiscard]] constexpr std::string_view to_string(VideoState s) noexcept { return kStatuses[static_cast<int>(s)]; }
/// A status word; an unknown word (a record of another version) reads as pending.
[[nodiscard]] inline VideoState parse_video_state(std::string_view s) noexcept {
  for (int i = 0; i < static_cast<int>(std::size(kStatuses)); ++i)
    if (s == kStatuses[i]) return static_cast<VideoState>(i);
  return VideoState::pending;
}
/// True for the outcomes a rerun retries (failed, damaged, truncated).
[[nodiscard]] constexpr bool is_bad(VideoState s) noexcept {
  return s == VideoState::failed || s == VideoState::damaged || s == VideoState::truncated;
}

/// One video's record.
struct VideoStatus {
  std::string video;  ///< the video's path as discovered
  VideoState status = VideoState::pending;
  std::string stage;          ///< the stage that failed or is running ('' when done)
  long long frames = 0;       ///< frames processed (extract, over all resumed runs)
  long long last_frame = -1;  ///< the last frame processed (where a truncated video stopped)
  long long frames_in_container = -1;
  std::string skipped_frames;  ///< ranges of frames skipped as damaged, e.g. "30-35, 41"
  long long skipped_count = 0;
  std::string message;            ///< the error, or why the video stopped early
  double wall_s = 0;              ///< time spent on this video by the last attempt (s)
  std::string started, finished;  ///< local ISO times of the last attempt
  int attempts = 0;               ///< how many times a batch started this video
  std::string shard, host, job;   ///< who processed it last (job: SLURM_JOB_ID/_ARRAY_JOB_ID_TASK)
};

[[nodiscard]] inline nlohmann::json to_json(const VideoStatus& s) {
  return {{"video", s.video},
          {"status", std::string(to_string(s.status))},
          {"stage", s.stage},
          {"frames", s.frames},
          {"last_frame", s.last_frame},
          {"frames_in_container", s.frames_in_container},
          {"skipped_frames", s.skipped_frames},
          {"skipped_count", s.skipped_count},
          {"message", s.message},
          {"wall_s", s.wall_s},
          {"started", s.started},
          {"finished", s.finished},
          {"attempts", s.attempts},
          {"shard", s.shard},
          {"host", s.host},
          {"job", s.job}};
}

[[nodiscard]] inline VideoStatus status_from_json(const nlohmann::json& j) {
  VideoStatus s;
  const auto get = [&](const char* k, auto& v) {
    if (j.contains(k) && !j[k].is_null()) v = j[k].get<std::decay_t<decltype(v)>>();
  };
  std::string status;
  get("video", s.video), get("status", status), get("stage", s.stage), get("frames", s.frames);
  get("last_frame", s.last_frame), get("frames_in_container", s.frames_in_container);
  get("skipped_frames", s.skipped_frames), get("skipped_count", s.skipped_count), get("message", s.message);
  get("wall_s", s.wall_s), get("started", s.started), get("finished", s.finished), get("attempts", s.attempts);
  get("shard", s.shard), get("host", s.host), get("job", s.job);
  s.status = parse_video_state(status);
  return s;
}

/// Now as local ISO 8601 (seconds).
[[nodiscard]] inline std::string iso_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S%z", &tm);
  return buf;
}

/// The host name and the scheduler's job id, for the records.
[[nodiscard]] inline std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}
[[nodiscard]] inline std::string job_id() {
  for (const char* v : {"SLURM_ARRAY_JOB_ID", "SLURM_JOB_ID", "PBS_JOBID", "JOB_ID", "AWS_BATCH_JOB_ID", "LSB_JOBID"}) {
    if (const char* x = std::getenv(v); x && *x) {
      std::string s = std::string(v) + "=" + x;
      if (const char* t = std::getenv("SLURM_ARRAY_TASK_ID"); t && std::string(v).rfind("SLURM_ARRAY", 0) == 0)
        s += "_" + std::string(t);
      return s;
    }
  }
  return "";
}

/// The records of a batch in `dir` (the report folder).
class BatchRecords {
 public:
  explicit BatchRecords(std::filesystem::path dir) : dir_(std::move(dir)) {}
  [[nodiscard]] const std::filesystem::path& dir() const noexcept { return dir_; }
  [[nodiscard]] std::filesystem::path report_json() const { return dir_ / "batch_report.json"; }
  [[nodiscard]] std::filesystem::path report_txt() const { return dir_ / "batch_report.txt"; }

  /// The record file of a video: its stem and a hash of its absolute path (two videos with the
  /// same name in different folders get different records).
  [[nodiscard]] std::filesystem::path record_path(const std::filesystem::path& video) const {
    Md5 h;
    h.update(std::filesystem::absolute(video).lexically_normal().string());
    return dir_ / "batch_status" / (video.stem().string() + "-" + h.hex().substr(0, 10) + ".json");
  }
  /// The video's record, if one was written. A damaged record file counts as none.
  [[nodiscard]] std::optional<VideoStatus> read(const std::filesystem::path& video) const {
    const auto p = record_path(video);
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) return std::nullopt;
    try {
      return status_from_json(nlohmann::json::parse(io::read_file(p)));
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  void write(const std::filesystem::path& video, const VideoStatus& s) const {
    io::write_file_atomic(record_path(video), to_json(s).dump(2) + "\n");
  }

  /// Writes batch_report.json and batch_report.txt over `videos` (all shards: records of videos
  /// not processed yet read as pending) and returns the readable summary.
  std::string write_report(const std::vector<std::filesystem::path>& videos) const {
    std::vector<VideoStatus> all;
    std::map<std::string, int> counts;
    for (const char* s : kStatuses) counts[s] = 0;
    for (const auto& v : videos) {
      VideoStatus s = read(v).value_or(VideoStatus{});
      s.video = v.string();
      ++counts[std::string(to_string(s.status))];
      all.push_back(std::move(s));
    }
    nlohmann::json j;
    j["generated"] = iso_now();
    j["videos_total"] = all.size();
    j["counts"] = counts;
    j["complete"] =
        counts["ok"] + counts["damaged"] + counts["truncated"] + counts["failed"] == static_cast<int>(all.size());
    j["videos"] = nlohmann::json::array();
    for (const auto& s : all) j["videos"].push_back(to_json(s));
    io::write_file_atomic(report_json(), j.dump(2) + "\n");
    const std::string txt = summary(all, counts);
    io::write_file_atomic(report_txt(), txt);
    return txt;
  }

  /// The readable table: a line per video that is not ok first, then the counts.
  [[nodiscard]] static std::string summary(const std::vector<VideoStatus>& all,
                                           const std::map<std::string, int>& counts) {
    std::string out = "geotrack batch report (" + iso_now() + "): " + std::to_string(all.size()) + " videos:";
    const char* sep = " ";
    for (const char* s : kStatuses)
      if (counts.at(s) > 0) out += sep + std::to_string(counts.at(s)) + " " + s, sep = ", ";
    out += "\n";
    std::size_t w = 5;
    for (const auto& s : all) w = std::max(w, s.video.size());
    char line[512];
    std::snprintf(line, sizeof line, "%-*s  %-9s  %8s  %9s  %s\n", static_cast<int>(std::min<std::size_t>(w, 200)),
                  "video", "status", "frames", "time [s]", "message");
    out += line;
    std::vector<const VideoStatus*> order;
    for (const auto& s : all) order.push_back(&s);
    std::stable_sort(order.begin(), order.end(), [](const VideoStatus* a, const VideoStatus* b) {
      return (a->status == VideoState::ok) < (b->status == VideoState::ok);
    });
    for (const VideoStatus* s : order) {
      std::string msg = s->message;
      if (!s->skipped_frames.empty()) msg = "skipped frames " + s->skipped_frames + (msg.empty() ? "" : "; " + msg);
      if (s->status == VideoState::truncated && s->last_frame >= 0)
        msg = "stopped after frame " + std::to_string(s->last_frame) + ": " + msg;
      if (!s->stage.empty() && (s->status == VideoState::failed || s->status == VideoState::running))
        msg = s->stage + ": " + msg;
      std::snprintf(line, sizeof line, "%-*s  %-9s  %8lld  %9.1f  ", static_cast<int>(std::min<std::size_t>(w, 200)),
                    s->video.c_str(), kStatuses[static_cast<int>(s->status)], s->frames, s->wall_s);
      out += line + msg + "\n";
    }
    return out;
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace geotrack::app
