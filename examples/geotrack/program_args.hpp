// SPDX-License-Identifier: MIT
/// @file The program's command line as given (main.cpp records it; `batch --slurm-script` repeats
/// it in the job script).
#pragma once

#include <string>
#include <vector>

namespace geotrack::cli {

/// argv[0..argc) of this process (empty when the commands run without main, e.g. in tests).
inline std::vector<std::string>& program_args() {
  static std::vector<std::string> args;
  return args;
}

}  // namespace geotrack::cli
