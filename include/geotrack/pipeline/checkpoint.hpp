// SPDX-License-Identifier: MIT
/// @file Checkpointed extraction: a checkpoint folder holds everything needed to resume a video
/// where a killed run stopped - the pipeline's state (Pipeline::save_state: registration reference,
/// failure policy, tracker), the input position (pipeline/ffmpeg_source.hpp), the frames skipped as
/// damaged, the run counters, and the track rows and homographies so far.
///
/// Layout of `DIR/`: `state` (small, rewritten atomically: temporary file, fsync, rename, fsync of
/// the folder) and two append-only journals, `rows.bin` and `homographies.bin`, whose committed
/// lengths and FNV-1a hashes the state records. A kill at any instant leaves either the previous or
/// the new checkpoint: bytes appended after the last committed state are cut off on load. Writing
/// a checkpoint costs the new rows and homographies plus the state (a few MB at 4K), not the whole
/// table: the work per checkpoint does not grow with the video.
///
/// In the background mode (`CheckpointStore(dir, true)`, what `geotrack extract` uses) a save
/// builds the bytes on the caller's thread and leaves the writes and flushes (fdatasync, fsync,
/// rename) to one committer thread, so the pipeline does not wait for the disk; the next save,
/// wait() and remove() wait for it first, and a failed commit is reported by the next save or
/// wait() (the previous checkpoint stays the committed one).
///
/// A checkpoint is resumed only by the same geotrack version on the same input with the same
/// configuration (CheckpointKey); anything else is refused with an Error saying what differs.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "geotrack/core/archive.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/md5.hpp"
#include "geotrack/core/tables.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/pipeline/ffmpeg_source.hpp"
#include "geotrack/version.hpp"

namespace geotrack::pipeline {

/// What a checkpoint must match to be resumed; each field is compared and named when it differs.
struct CheckpointKey {
  std::string version = GEOTRACK_VERSION_STRING;  ///< the geotrack version that wrote it
  std::string input;                              ///< fingerprint of the inputs (video, replayed detections)
  std::string configuration;                      ///< fingerprint of every setting that changes the outputs
};

/// Run counters carried across resumes, so that the final summary covers the whole video.
struct CheckpointCounters {
  std::int64_t frames = 0;  ///< frames processed
  std::uint64_t detections = 0, track_rows = 0, registration_failures = 0;
  std::uint64_t resumes = 0;  ///< how often the video was resumed
  double wall_s = 0;          ///< processing time so far (s)
};

/// A loaded checkpoint.
struct Checkpoint {
  CheckpointKey key;
  InputPosition position;
  CheckpointCounters counters;
  std::vector<FrameIssue> issues;      ///< frames skipped so far (damaged, missing)
  std::string pipeline_state;          ///< what Pipeline::save_state wrote
  TrackTable rows;                     ///< track rows of the processed frames
  io::FrameHomographies homographies;  ///< ref_from_cur of the processed frames after the reference
};

namespace detail {
inline constexpr std::string_view kCheckpointMagic = "geotrack checkpoint";
inline constexpr std::uint32_t kCheckpointFormat = 1;
inline constexpr std::size_t kRowBytes = 8 + 8 + 8 * 8 + 4 + 8;
inline constexpr std::size_t kHomographyBytes = 8 + 9 * 8;

/// FNV-1a, 64 bit, continued from `h`.
[[nodiscard]] inline std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 14695981039346656037ULL) noexcept {
  for (const unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  return h;
}

/// Appends `bytes` to `path` and flushes them to the disk. @throws Error on I/O failure.
inline void append_durably(const std::filesystem::path& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw make_error({path.string()}, "cannot open checkpoint journal for appending");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      ::close(fd);
      throw make_error({path.string()}, "write error (disk full?)");
    }
    done += static_cast<std::size_t>(n);
  }
  const int rc = ::fdatasync(fd);
  ::close(fd);
  if (rc != 0) throw make_error({path.string()}, "cannot flush the checkpoint journal to disk");
}

/// Writes `bytes` to `path` atomically and durably (temporary file, fsync, rename, fsync folder).
inline void write_durably(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw make_error({tmp.string()}, "cannot create the checkpoint state");
  std::size_t done = 0;
  bool ok = true;
  while (ok && done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    ok = n >= 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  ::close(fd);
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw make_error({tmp.string()}, "write error (disk full?)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw make_error({path.string()}, "cannot rename the checkpoint state into place: " + ec.message());
  if (const int dfd = ::open(path.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}
}  // namespace detail

/// The checkpoint folder of one video. Not thread-safe; one writer per folder.
class CheckpointStore {
 public:
  /// @param background commit on a committer thread (see the file's comment); false: save()
  /// returns once the checkpoint is durable.
  explicit CheckpointStore(std::filesystem::path dir, bool background = false)
      : dir_(std::move(dir)), background_(background) {}
  CheckpointStore(const CheckpointStore&) = delete;
  CheckpointStore& operator=(const CheckpointStore&) = delete;
  /// Waits for a commit in flight (its error, if any, is dropped: the previous checkpoint stays).
  ~CheckpointStore() {
    if (pending_.valid()) pending_.wait();
  }

  [[nodiscard]] const std::filesystem::path& dir() const noexcept { return dir_; }
  [[nodiscard]] std::filesystem::path state_path() const { return dir_ / "state"; }
  /// Whether a committed checkpoint is there.
  [[nodiscard]] bool exists() const { return std::filesystem::exists(state_path()); }

  /// Loads the checkpoint and prepares appending to it.
  /// @throws Error naming the state file and what differs from `expected` (version, input,
  /// configuration), or what is damaged (a truncated or altered state or journal).
  [[nodiscard]] Checkpoint load(const CheckpointKey& expected) {
    const std::string bytes = io::read_file(state_path());
    const std::string label = state_path().string();
    if (bytes.size() < 32) throw make_error({label}, "checkpoint state is damaged (too short)");
    const std::string_view body(bytes.data(), bytes.size() - 32);
    Md5 md5;
    md5.update(body);
    if (md5.hex() != std::string_view(bytes).substr(bytes.size() - 32))
      throw make_error({label}, "checkpoint state is damaged (checksum mismatch); rerun with --restart");
    ArchiveReader a(body, label);
    if (a.get_string("magic") != detail::kCheckpointMagic) throw make_error({label}, "not a geotrack checkpoint");
    if (const auto f = a.get<std::uint32_t>("format"); f != detail::kCheckpointFormat)
      throw make_error({label, 0, "format"}, "checkpoint format not supported by this geotrack", std::to_string(f));
    Checkpoint c;
    c.key.version = a.get_string("version");
    c.key.input = a.get_string("input");
    c.key.configuration = a.get_string("configuration");
    if (c.key.version != expected.version)
      throw make_error({label, 0, "version"},
                       "the checkpoint was written by geotrack " + c.key.version + ", this is " + expected.version +
                           "; finish it with that version or rerun with --restart",
                       c.key.version);
    if (c.key.input != expected.input)
      throw make_error(
          {label, 0, "input"},
          "the checkpoint was written for another input (the video or its detections changed); rerun with --restart");
    if (c.key.configuration != expected.configuration)
      throw make_error(
          {label, 0, "configuration"},
          "the checkpoint was written with another configuration; rerun with the same options or with --restart");
    auto& p = c.position;
    p.last_frame = a.get<FrameIndex>("position.last_frame");
    p.last_pts = a.get<std::int64_t>("position.last_pts");
    p.last_md5 = a.get_string("position.last_md5");
    auto& n = c.counters;
    n.frames = a.get<std::int64_t>("counters.frames");
    n.detections = a.get<std::uint64_t>("counters.detections");
    n.track_rows = a.get<std::uint64_t>("counters.track_rows");
    n.registration_failures = a.get<std::uint64_t>("counters.registration_failures");
    n.resumes = a.get<std::uint64_t>("counters.resumes");
    n.wall_s = a.get<double>("counters.wall_s");
    const auto issues = a.get<std::uint64_t>("issues");
    for (std::uint64_t i = 0; i < issues; ++i) {
      FrameIssue x;
      x.frame = a.get<FrameIndex>("issue.frame");
      x.what = a.get_string("issue.what");
      c.issues.push_back(std::move(x));
    }
    rows_bytes_ = a.get<std::uint64_t>("rows.bytes"), rows_hash_ = a.get<std::uint64_t>("rows.hash");
    hs_bytes_ = a.get<std::uint64_t>("homographies.bytes"), hs_hash_ = a.get<std::uint64_t>("homographies.hash");
    c.pipeline_state = a.get_string("pipeline");
    if (!a.at_end()) throw make_error({label}, "checkpoint state is damaged (trailing bytes)");
    c.key = expected;
    read_rows(c.rows);
    read_homographies(c.homographies);
    rows_saved_ = c.rows.size();
    last_h_frame_ = c.homographies.empty() ? std::numeric_limits<FrameIndex>::min() : c.homographies.rbegin()->first;
    loaded_ = true;
    return c;
  }

  /// Forgets any checkpoint in the folder (the next save starts a new one).
  void start_fresh() {
    remove();
    rows_bytes_ = hs_bytes_ = 0;
    rows_hash_ = hs_hash_ = detail::fnv1a({});
    rows_saved_ = 0;
    last_h_frame_ = std::numeric_limits<FrameIndex>::min();
    loaded_ = true;
  }

  /// Commits a checkpoint: appends the rows and homographies added since the last save (rows are
  /// append-only; homographies of frames after the last saved one), then writes the state.
  /// @pre load() or start_fresh() was called on this store.
  /// @throws Error on I/O failure (the previous checkpoint stays valid).
  void save(const CheckpointKey& key, const InputPosition& pos, const CheckpointCounters& counters,
            const std::vector<FrameIssue>& issues, std::string_view pipeline_state, const TrackTable& rows,
            const io::FrameHomographies& hs) {
    if (!loaded_) throw make_error({dir_.string()}, "CheckpointStore::save before load or start_fresh");
    wait();  // one commit at a time; a failed one is reported here
    Commit c{dir_, rows_bytes_, hs_bytes_, {}, {}, {}};
    if (rows.size() > rows_saved_) {
      ArchiveWriter w;
      for (std::size_t i = rows_saved_; i < rows.size(); ++i) {
        w.put(rows.frame[i]), w.put(rows.id[i]);
        w.put(rows.cx[i]), w.put(rows.cy[i]), w.put(rows.w[i]), w.put(rows.h[i]);
        w.put(rows.cx_s[i]), w.put(rows.cy_s[i]), w.put(rows.w_s[i]), w.put(rows.h_s[i]);
        w.put(rows.class_id[i]), w.put(rows.score[i]);
      }
      c.rows = w.take();
      rows_bytes_ += c.rows.size(), rows_hash_ = detail::fnv1a(c.rows, rows_hash_);
      rows_saved_ = rows.size();
    }
    {
      ArchiveWriter w;
      for (auto it = hs.upper_bound(last_h_frame_); it != hs.end(); ++it) {
        w.put(it->first);
        for (int i = 0; i < 9; ++i) w.put(it->second.data()[i]);
        last_h_frame_ = it->first;
      }
      c.homographies = w.take();
      hs_bytes_ += c.homographies.size(), hs_hash_ = detail::fnv1a(c.homographies, hs_hash_);
    }
    ArchiveWriter a;
    a.put_string(detail::kCheckpointMagic);
    a.put(detail::kCheckpointFormat);
    a.put_string(key.version), a.put_string(key.input), a.put_string(key.configuration);
    a.put(pos.last_frame), a.put(pos.last_pts), a.put_string(pos.last_md5);
    a.put(counters.frames), a.put(counters.detections), a.put(counters.track_rows);
    a.put(counters.registration_failures), a.put(counters.resumes), a.put(counters.wall_s);
    a.put<std::uint64_t>(issues.size());
    for (const auto& x : issues) a.put(x.frame), a.put_string(x.what);
    a.put(rows_bytes_), a.put(rows_hash_), a.put(hs_bytes_), a.put(hs_hash_);
    a.put_string(pipeline_state);
    c.state = a.take();
    Md5 md5;
    md5.update(c.state);
    c.state += md5.hex();
    if (background_) {
      pending_ = std::async(std::launch::async, [c = std::move(c)] { c.write(); });
      return;
    }
    try {
      c.write();
    } catch (...) {
      failed_ = std::current_exception();
      throw;
    }
  }

  /// Waits for a background commit in flight. @throws Error when a commit failed (the store then
  /// keeps failing: the previous checkpoint is the committed one, and the run should stop).
  void wait() {
    if (failed_) std::rethrow_exception(failed_);
    if (!pending_.valid()) return;
    try {
      pending_.get();
    } catch (...) {
      failed_ = std::current_exception();
      throw;
    }
  }

  /// Removes the checkpoint folder (after the outputs are written; a commit in flight is waited
  /// for first and its error dropped).
  void remove() {
    if (pending_.valid()) pending_.wait();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

 private:
  /// The bytes of one checkpoint and where they go: the journals' new bytes (appended after their
  /// committed lengths) and the state, written in that order, each flushed to the disk.
  struct Commit {
    std::filesystem::path dir;
    std::uint64_t rows_from, homographies_from;
    std::string rows, homographies, state;
    void write() const {
      std::filesystem::create_directories(dir);
      if (!rows.empty()) {
        truncate_to(dir / "rows.bin", rows_from);
        detail::append_durably(dir / "rows.bin", rows);
      }
      if (!homographies.empty()) {
        truncate_to(dir / "homographies.bin", homographies_from);
        detail::append_durably(dir / "homographies.bin", homographies);
      }
      detail::write_durably(dir / "state", state);
    }
  };

  /// Cuts off bytes appended after the last committed state (a kill between append and commit).
  static void truncate_to(const std::filesystem::path& p, std::uint64_t n) {
    std::error_code ec;
    if (std::filesystem::exists(p, ec) && std::filesystem::file_size(p, ec) > n) std::filesystem::resize_file(p, n);
  }

  std::string read_journal(const std::filesystem::path& p, std::uint64_t bytes, std::uint64_t hash) const {
    std::string data = std::filesystem::exists(p) ? io::read_file(p) : std::string();
    if (data.size() < bytes)
      throw make_error({p.string()}, "checkpoint journal is shorter than its state says (" +
                                         std::to_string(data.size()) + " of " + std::to_string(bytes) +
                                         " bytes); rerun with --restart");
    data.resize(static_cast<std::size_t>(bytes));
    if (detail::fnv1a(data) != hash)
      throw make_error({p.string()}, "checkpoint journal is damaged (hash mismatch); rerun with --restart");
    truncate_to(p, bytes);
    return data;
  }

  void read_rows(TrackTable& t) const {
    const auto p = dir_ / "rows.bin";
    const std::string data = read_journal(p, rows_bytes_, rows_hash_);
    if (data.size() % detail::kRowBytes != 0)
      throw make_error({p.string()}, "checkpoint journal is damaged (partial row)");
    ArchiveReader r(data, p.string());
    t.reserve(data.size() / detail::kRowBytes);
    while (!r.at_end()) {
      TrackRow row;
      row.frame = r.get<FrameIndex>("frame"), row.id = r.get<TrackId>("id");
      row.box = {r.get<double>("xc"), r.get<double>("yc"), r.get<double>("w"), r.get<double>("h")};
      row.stabilized = {r.get<double>("xc_s"), r.get<double>("yc_s"), r.get<double>("w_s"), r.get<double>("h_s")};
      row.class_id = r.get<ClassId>("class"), row.score = r.get<double>("conf");
      t.push_back(row);
    }
  }

  void read_homographies(io::FrameHomographies& hs) const {
    const auto p = dir_ / "homographies.bin";
    const std::string data = read_journal(p, hs_bytes_, hs_hash_);
    if (data.size() % detail::kHomographyBytes != 0)
      throw make_error({p.string()}, "checkpoint journal is damaged (partial record)");
    ArchiveReader r(data, p.string());
    while (!r.at_end()) {
      const auto k = r.get<FrameIndex>("frame");
      Homography H;
      for (int i = 0; i < 9; ++i) H.data()[i] = r.get<double>("H");
      hs[k] = H;
    }
  }

  std::filesystem::path dir_;
  bool background_ = false;
  std::future<void> pending_;  ///< the background commit in flight
  std::exception_ptr failed_;  ///< a failed background commit
  bool loaded_ = false;
  std::uint64_t rows_bytes_ = 0, rows_hash_ = detail::fnv1a({}), hs_bytes_ = 0, hs_hash_ = detail::fnv1a({});
  std::size_t rows_saved_ = 0;
  FrameIndex last_h_frame_ = std::numeric_limits<FrameIndex>::min();
};

/// A fingerprint of an input file or folder for CheckpointKey::input: the size and the MD5 of the
/// first and last MiB of a file (cheap on a 10 GB video, and changed by any copy that is not
/// complete); for a folder (YOLO labels), the MD5 of its sorted file names and sizes.
/// @throws Error when the path does not exist.
[[nodiscard]] inline std::string input_fingerprint(const std::filesystem::path& p) {
  namespace fs = std::filesystem;
  if (!fs::exists(p)) throw make_error({p.string()}, "input not found");
  Md5 h;
  if (fs::is_directory(p)) {
    std::vector<std::pair<std::string, std::uintmax_t>> files;
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (e.is_regular_file()) files.emplace_back(fs::relative(e.path(), p).string(), e.file_size());
    std::sort(files.begin(), files.end());
    for (const auto& [name, size] : files) h.update(name + " " + std::to_string(size) + "\n");
    return "dir:" + std::to_string(files.size()) + ":" + h.hex();
  }
  const auto size = fs::file_size(p);
  std::ifstream in(p, std::ios::binary);
  constexpr std::size_t kChunk = 1 << 20;
  std::string buf(std::min<std::uintmax_t>(kChunk, size), '\0');
  in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
  h.update(buf);
  if (size > kChunk) {
    in.seekg(static_cast<std::streamoff>(size - std::min<std::uintmax_t>(kChunk, size - kChunk)));
    buf.assign(std::min<std::uintmax_t>(kChunk, size - kChunk), '\0');
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h.update(buf);
  }
  if (!in) throw make_error({p.string()}, "cannot read the input to fingerprint it");
  return "file:" + std::to_string(size) + ":" + h.hex();
}

}  // namespace geotrack::pipeline
