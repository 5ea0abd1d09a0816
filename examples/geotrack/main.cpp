// SPDX-License-Identifier: MIT
/// @file Entry point of the geotrack program: builds the CLI from the registered subcommands.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>

#include "command.hpp"
#include "program_args.hpp"
#include "geotrack/core/error.hpp"
#include "geotrack/core/memory.hpp"
#include "geotrack/version.hpp"

int main(int argc, char** argv) {
  // Past a file-size limit (ulimit -f) a write fails with EFBIG instead of killing the process, so
  // the writer reports it and keeps the previous output (io::AtomicWriter).
  std::signal(SIGXFSZ, SIG_IGN);
  // Frame-sized buffers stay in the heap between frames (no munmap/page-fault churn).
  (void)geotrack::keep_frame_buffers_in_heap();
  CLI::App app{
      "geotrack: georeferenced vehicle trajectories from high-altitude drone video.\n"
      "Detect, track, stabilise (register every frame to a reference frame), georeference and\n"
      "write the dataset CSV (Fonod et al., TR-C 2025). Run `geotrack <command> --help`."};
  app.set_version_flag("--version", std::string("geotrack ") + GEOTRACK_VERSION_STRING);
  auto& g = geotrack::cli::global_options();
  geotrack::cli::program_args().assign(argv, argv + argc);
  app.add_flag("-q,--quiet", g.quiet, "No progress bar and no run summary");
  app.add_flag("-v,--verbose", g.verbose, "Extra diagnostics on stderr");
  app.require_subcommand(1);
  app.fallthrough();

  auto entries = geotrack::cli::command_registry();
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& e : entries) e.setup(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const geotrack::Error& e) {
    std::fprintf(stderr, "geotrack: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "geotrack: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
