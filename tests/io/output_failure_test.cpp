// SPDX-License-Identifier: MIT
/// @file Output under failure (docs/security.md): every writer, past a file-size limit (RLIMIT_FSIZE,
/// what `ulimit -f` sets) and on a full file system (a 64 KiB tmpfs, when this process may mount
/// one), throws an Error naming the file and the system's reason, leaves no partial or temporary
/// file, and keeps the earlier output intact.
#include <doctest/doctest.h>

#include <sys/mount.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <functional>
#include <string>

#include "geotrack/core/text.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/io/mot.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/io/transforms.hpp"
#include "geotrack/io/yolo.hpp"
#include "test_support.hpp"

using namespace geotrack;
namespace fs = std::filesystem;

namespace {
/// Every writer of io/, each writing about 200 KB to `path`.
std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> writers() {
  TrackTable t;
  for (int i = 0; i < 2000; ++i)
    t.push_back({i / 10, i % 10 + 1, Box{1.5 * i, 2.5, 40, 20}, Box{1.5 * i, 2.5, 40, 20}, 0, 0.9, 40, 20, false});
  traffic::DatasetTable d;
  d.resize(2000);
  for (std::size_t i = 0; i < d.size(); ++i)
    d.vehicle_id[i] = static_cast<TrackId>(i), d.ortho_x[i] = 1234.5 + static_cast<double>(i);
  io::FrameHomographies hs;
  for (FrameIndex k = 0; k < 1000; ++k) hs[k] = Homography::Identity() * 1.000001;
  io::FlightLog log(2000);
  for (std::size_t i = 0; i < log.size(); ++i)
    log[i].frame = static_cast<FrameIndex>(i), log[i].timestamp = "2022-10-07 17:52:13.500";
  std::vector<io::MotTrackRow> mot(3000, io::MotTrackRow{0, 1, Box{10, 10, 5, 5}, 0.5, 0});
  Detections dets(3000, Detection{Box{100, 100, 10, 10}, 1, 0.5});
  std::map<FrameIndex, tracking::Affine2> warps;
  for (FrameIndex k = 0; k < 2000; ++k) warps[k] = tracking::identity_warp();
  return {{"tracks", [t](const fs::path& p) { io::write_tracks(p, t); }},
          {"dataset", [d](const fs::path& p) { io::write_dataset(p, d); }},
          {"vid_transf", [hs](const fs::path& p) { io::write_vid_transf(p, hs); }},
          {"flight log", [log](const fs::path& p) { io::write_flight_log(p, log); }},
          {"mot", [mot](const fs::path& p) { io::write_mot_tracks(p, mot); }},
          {"yolo", [dets](const fs::path& p) { io::write_yolo_labels(p, dets, 3840, 2160, true); }},
          {"warps", [warps](const fs::path& p) { io::write_warps(p, warps); }},
          {"text", [](const fs::path& p) { io::write_file_atomic(p, std::string(300000, 'x')); }}};
}

/// Runs every writer onto a file holding "earlier output\n" and checks the failure contract.
void check_writers_fail(const fs::path& dir, const std::string& reason) {
  for (const auto& [name, write] : writers()) {
    INFO(name);
    const fs::path p = dir / (name + ".out");
    CHECK_THROWS_WITH_AS(write(p), doctest::Contains(reason.c_str()), Error);
    try {
      write(p);
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find(p.string()) != std::string::npos);  // names the file
    }
    CHECK(io::read_file(p) == "earlier output\n");  // the earlier output is intact
  }
  for (const auto& e : fs::directory_iterator(dir)) CHECK(e.path().string().find(".tmp.") == std::string::npos);
}

/// Lowers this process's file-size limit for its lifetime (SIGXFSZ ignored: writes fail with EFBIG).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &old_);
    rlimit r = old_;
    r.rlim_cur = bytes;
    ok_ = setrlimit(RLIMIT_FSIZE, &r) == 0;
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  [[nodiscard]] bool ok() const noexcept { return ok_; }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
  bool ok_ = false;
};
}  // namespace

TEST_CASE("output under failure: a file-size limit gives a clear error and no partial file and keeps earlier outputs") {
  test::TempDir dir;
  for (const auto& [name, write] : writers()) io::write_file_atomic(dir / (name + ".out"), "earlier output\n");
  {
    FileSizeLimit limit(16 * 1024);
    REQUIRE(limit.ok());
    check_writers_fail(dir.path(), "File too large");
  }
  // Under the limit again, the same writers succeed.
  for (const auto& [name, write] : writers()) {
    write(dir / (name + ".out"));
    CHECK(fs::file_size(dir / (name + ".out")) > 16 * 1024);
  }
}

TEST_CASE(
    "output under failure: a full file system gives a clear error and no partial file and keeps earlier outputs") {
  test::TempDir dir;
  const fs::path mnt = dir / "small-disk";
  fs::create_directories(mnt);
  if (::geteuid() != 0 || ::mount("geotrack-test", mnt.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=64k") != 0) {
    std::cout
        << "GEOTRACK-SKIPPED: cannot mount a small tmpfs here (needs root and CAP_SYS_ADMIN): the full-disk case is "
           "covered by the file-size limit case"
        << std::endl;
    return;
  }
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  for (const auto& [name, write] : writers()) io::write_file_atomic(mnt / (name + ".out"), "earlier output\n");
  check_writers_fail(mnt, "No space left on device");
}
