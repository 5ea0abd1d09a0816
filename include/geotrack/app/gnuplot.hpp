// SPDX-License-Identifier: MIT
/// @file A small driver for gnuplot through a pipe: a script (with inline data blocks) is rendered
/// to PNG (pngcairo) and optionally SVG; each output is written to a temporary file and renamed
/// into place, so a failed render never leaves a half-written figure.
#pragma once

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <string_view>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "geotrack/core/error.hpp"

namespace geotrack::app::plot {

/// Colours of the vehicle classes as in the paper's figures (0 car blue, 1 bus red, 2 truck
/// orange, 3 motorcycle green; 4 pedestrian, 5 bicycle and others from a fixed list).
[[nodiscard]] inline std::string class_color(long c) {
  static const char* colors[] = {"#1f77b4", "#d62728", "#ff7f0e", "#2ca02c", "#9467bd",
                                 "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return colors[static_cast<std::size_t>(c < 0 ? 7 : c % 10)];
}

/// Quotes a string for a gnuplot single-quoted literal ('' stands for ').
[[nodiscard]] inline std::string quote(std::string_view s) {
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// A gnuplot script under construction. Data goes into named data blocks (`$name << EOD`).
class Script {
 public:
  /// Appends a command line.
  Script& operator()(std::string_view line) {
    body_ << line << '\n';
    return *this;
  }
  /// Starts data block `$name`; write rows with row() and close it with end_block().
  Script& begin_block(std::string_view name) {
    body_ << '$' << name << " << EOD\n";
    return *this;
  }
  template <class... T>
  Script& row(const T&... v) {
    bool first = true;
    ((body_ << (first ? "" : " ") << v, first = false), ...);
    body_ << '\n';
    return *this;
  }
  Script& raw(std::string_view text) {
    body_ << text;
    return *this;
  }
  Script& end_block() {
    body_ << "EOD\n";
    return *this;
  }
  [[nodiscard]] std::string str() const { return body_.str(); }

 private:
  std::ostringstream body_;
};

/// Output settings of one figure.
struct Output {
  int width_px = 1200;    ///< PNG width (px); the SVG uses the same size
  int height_px = 800;    ///< PNG height (px)
  double font_scale = 1;  ///< pngcairo fontscale
  bool svg = false;       ///< also write the .svg of the same stem beside the PNG
};

/// Runs gnuplot on a script that writes to `output`. @throws Error when gnuplot is missing or fails.
inline void run_gnuplot(const std::string& script) {
  FILE* p = ::popen("gnuplot", "w");
  if (!p) throw Error("cannot start gnuplot (install gnuplot-nox)");
  std::fwrite(script.data(), 1, script.size(), p);
  const int status = ::pclose(p);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw Error(code == 127 ? std::string("gnuplot not found (install the Debian package gnuplot-nox)")
                            : "gnuplot failed with exit status " + std::to_string(code));
  }
}

/// Renders `script` (without terminal/output lines) to `png` and, if asked, to the .svg beside it.
inline void render(const std::filesystem::path& png, const Script& script, const Output& out = {}) {
  if (png.has_parent_path()) std::filesystem::create_directories(png.parent_path());
  struct Target {
    std::string terminal;
    std::filesystem::path final_path;
  };
  std::vector<Target> targets;
  char term[256];
  std::snprintf(term, sizeof term, "pngcairo size %d,%d enhanced font 'DejaVu Sans,10' fontscale %.2f", out.width_px,
                out.height_px, out.font_scale);
  targets.push_back({term, png});
  if (out.svg) {
    std::snprintf(term, sizeof term, "svg size %d,%d enhanced font 'DejaVu Sans,10' background '#ffffff'", out.width_px,
                  out.height_px);
    targets.push_back({term, std::filesystem::path(png).replace_extension(".svg")});
  }
  for (const auto& t : targets) {
    std::filesystem::path tmp = t.final_path;
    tmp += ".tmp." + std::to_string(::getpid());
    std::string s =
        "set terminal " + t.terminal + "\nset output " + quote(tmp.string()) + "\n" + script.str() + "\nunset output\n";
    try {
      run_gnuplot(s);
    } catch (...) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw;
    }
    std::error_code ec;
    std::filesystem::rename(tmp, t.final_path, ec);
    if (ec) throw make_error({t.final_path.string()}, "cannot rename the figure into place: " + ec.message());
  }
}

}  // namespace geotrack::app::plot
