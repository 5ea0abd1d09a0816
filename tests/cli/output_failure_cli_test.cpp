// SPDX-License-Identifier: MIT
/// @file Output under failure through the program (docs/security.md): `ulimit -f` while
/// `geotrack georeference` and `geotrack srt2csv` write their CSV gives exit 1 with an error
/// naming the file and the reason (not a kill by SIGXFSZ), no partial or temporary file, and the
/// earlier output intact; bad and degenerate inputs give errors naming the file.
#include <doctest/doctest.h>

#include "geotrack/core/text.hpp"
#include "cli_support.hpp"
#include "test_support.hpp"

namespace {
using geotrack::test::data_path;

struct RunResult {
  int rc = -1;
  std::string out;
};

/// Runs `geotrack ARGS` in a shell whose file-size limit is `limit_kib` (ulimit -f, 1 KiB blocks).
RunResult run_limited(const std::string& args, int limit_kib) {
  geotrack::test::TempDir logs;
  const auto script = logs / "run.sh";
  geotrack::io::write_file_atomic(script, "ulimit -f " + std::to_string(limit_kib) + "\nexec '" +
                                              geotrack::test::geotrack_exe().string() + "' " + args + "\n");
  RunResult r;
  const std::string cmd = "bash '" + script.string() + "' > '" + (logs / "out.log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  r.rc = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
  r.out = geotrack::test::slurp(logs / "out.log");
  return r;
}

bool no_temporary_files(const std::filesystem::path& dir) {
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().string().find(".tmp.") != std::string::npos) return false;
  return true;
}
}  // namespace

TEST_CASE("cli output failure: georeference past ulimit -f keeps the earlier CSV") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  geotrack::test::TempDir dir;
  const auto out = dir / "U.csv";
  geotrack::io::write_file_atomic(out, "earlier output\n");
  const auto d = data_path("geotrax-U");
  const std::string args = "georeference " + (d / "results-full/U_video_cut.txt").string() + " --geo-transf " +
                           (d / "results-full/U_video_cut_geo_transf.txt").string() + " --ortho-params " +
                           (d / "U_ortho_affine_refit.txt").string() + " -q -o " + out.string();
  const RunResult r = run_limited(args, 256);  // the CSV is 2 MB
  INFO(r.out);
  CHECK(r.rc == 1);
  CHECK(r.out.find(out.string() + ": write error: File too large") != std::string::npos);
  CHECK(geotrack::io::read_file(out) == "earlier output\n");
  CHECK(no_temporary_files(dir.path()));
  const RunResult ok = run_limited(args, 1 << 20);
  CHECK(ok.rc == 0);
  CHECK(std::filesystem::file_size(out) > 1000000);
}

TEST_CASE("cli output failure: srt2csv past ulimit -f keeps the earlier CSV") {
  GEOTRACK_REQUIRE_DATA("dji-srt/U_video_cut.srt");
  geotrack::test::TempDir dir;
  const auto out = dir / "log.csv";
  geotrack::io::write_file_atomic(out, "earlier output\n");
  const RunResult r =
      run_limited("srt2csv " + data_path("dji-srt/U_video_cut.srt").string() + " -o " + out.string(), 4);
  INFO(r.out);
  CHECK(r.rc == 1);
  CHECK(r.out.find("File too large") != std::string::npos);
  CHECK(geotrack::io::read_file(out) == "earlier output\n");
  CHECK(no_temporary_files(dir.path()));
}

TEST_CASE("cli degenerate geometry: georeference refuses a singular or horizon-crossing geo homography") {
  GEOTRACK_REQUIRE_DATA("geotrax-U/results-full/U_video_cut.txt");
  geotrack::test::TempDir dir;
  const auto d = data_path("geotrax-U");
  for (const auto& [name, h, what] :
       {std::tuple<std::string, std::string, std::string>{"singular.txt", "1,2,3,2,4,6,0,0,1\n", "singular"},
        {"horizon.txt", "1,0,0,0,1,0,-0.0005,0,1\n", "line at infinity"},
        {"mirror.txt", "-1,0,3840,0,1,0,0,0,1\n", "orientation"},
        {"nan.txt", "1,0,0,0,1,0,0,0,nan\n", "not finite"}}) {
    geotrack::io::write_file_atomic(dir / name, h);
    const RunResult r = run_limited(
        "georeference " + (d / "results-full/U_video_cut.txt").string() + " --geo-transf " + (dir / name).string() +
            " --ortho-params " + (d / "U_ortho_affine_refit.txt").string() + " -q -o " + (dir / "out.csv").string(),
        1 << 20);
    INFO(name << ": " << r.out);
    CHECK(r.rc == 1);
    CHECK(r.out.find((dir / name).string()) != std::string::npos);
    CHECK(r.out.find(what) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "out.csv"));
  }
}
