// SPDX-License-Identifier: MIT
/// @file Writing a report: one video's page (`geotrack report`, and `batch` after each video) and
/// the batch's index page linking every video's report with its key figures.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/report/html.hpp"
#include "geotrack/report/report_data.hpp"

namespace geotrack::report {

/// `target` relative to the folder `from` (empty: the current folder, as the parent of a bare file
/// name), as a URL path (forward slashes; space, #, ?, % encoded).
[[nodiscard]] inline std::string relative_href(const fs::path& target, const fs::path& from) {
  std::error_code ec;
  fs::path rel = fs::relative(fs::absolute(target), from.empty() ? fs::current_path() : fs::absolute(from), ec);
  if (ec || rel.empty()) rel = fs::absolute(target);
  std::string out;
  for (const char c : rel.generic_string()) {
    if (c == ' ')
      out += "%20";
    else if (c == '#')
      out += "%23";
    else if (c == '?')
      out += "%3F";
    else if (c == '%')
      out += "%25";
    else
      out += c;
  }
  return out;
}

/// Builds one video's report and writes it atomically to `out`. @throws Error for bad inputs
/// (naming file, line, field); `out` keeps its old content then.
inline ReportSummary write_report(const RunFiles& files, ReportOptions opt, const fs::path& out) {
  if (opt.csv_href.empty()) opt.csv_href = relative_href(files.csv, out.parent_path());
  const ReportData data = build_report_data(files, opt);
  io::write_file_atomic(
      out, render_page(opt.title.empty() ? files.stem : opt.title, "video", data.json, data.background_uri));
  return data.summary;
}

/// The summary as JSON (what batch records in `<stem>_run.json` for its index).
[[nodiscard]] inline nlohmann::json to_json(const ReportSummary& s) {
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"vehicles", s.vehicles},
          {"rows", s.rows},
          {"display_rows", s.kept},
          {"frames", s.frames},
          {"fps", num(s.fps)},
          {"duration_s", num(s.duration_s)},
          {"mean_speed_kmh", num(s.mean_speed_kmh)},
          {"findings", s.findings},
          {"errors", s.errors},
          {"warnings", s.warnings},
          {"registration_failures", s.registration_failures},
          {"background", s.background}};
}

/// One row of the batch index.
struct BatchEntry {
  std::string video;        ///< the video's path
  std::string report_href;  ///< link relative to the index ('' = no report yet)
  nlohmann::json run;       ///< the video's `<stem>_run.json` (null when not processed yet)
};

/// Writes the batch index page atomically.
inline void write_batch_index(const fs::path& out, const std::string& title, const std::vector<BatchEntry>& entries) {
  nlohmann::json j;
  j["meta"] = {{"title", title},
               {"generator", std::string("geotrack ") + GEOTRACK_VERSION_STRING},
               {"generated_utc", detail::utc_now()}};
  j["videos"] = nlohmann::json::array();
  for (const auto& e : entries) j["videos"].push_back({{"video", e.video}, {"report", e.report_href}, {"run", e.run}});
  io::write_file_atomic(out, render_page(title, "batch", j.dump(), ""));
}

}  // namespace geotrack::report
