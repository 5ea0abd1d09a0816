// SPDX-License-Identifier: MIT
/// @file `geotrack info`: version, library versions and CPU features of this build.
#include <GeographicLib/Constants.hpp>
#include <opencv2/core.hpp>

#include <cstdio>

#include "command.hpp"
#include "geotrack/version.hpp"

namespace cmd_info {  // not anonymous: the program is a unity build (CMakeLists.txt)

void setup(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print the versions of geotrack and its libraries, and the CPU features");
  cmd->callback([] {
    std::printf("geotrack %s\n", GEOTRACK_VERSION_STRING);
    std::printf("OpenCV %s (%d threads)\n", CV_VERSION, cv::getNumThreads());
    std::printf("Eigen %d.%d.%d\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION);
    std::printf("GeographicLib %s\n", GEOGRAPHICLIB_VERSION_STRING);
    std::printf("CPU: AVX2 %s, AVX-512F %s, AVX-512 VPOPCNTDQ %s\n", __builtin_cpu_supports("avx2") ? "yes" : "no",
                __builtin_cpu_supports("avx512f") ? "yes" : "no",
                __builtin_cpu_supports("avx512vpopcntdq") ? "yes" : "no");
  });
}

GEOTRACK_REGISTER_COMMAND("info", setup);

}  // namespace cmd_info
