// SPDX-License-Identifier: MIT
/// @file The report as one self-contained HTML file: the template with the styles, the vendored
/// libraries, the page script, the data (JSON) and the background (data: URI) inlined, so it
/// opens from disk with no network and no server.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/report/assets.hpp"
#include "geotrack/report/json_out.hpp"

namespace geotrack::report {

/// Replaces each `{{NAME}}` of `tmpl` by its value in one pass (values are not scanned again).
/// @throws Error when the template names a placeholder without a value.
[[nodiscard]] inline std::string fill_template(std::string_view tmpl,
                                               const std::vector<std::pair<std::string, std::string_view>>& values) {
  std::string out;
  std::size_t total = tmpl.size();
  for (const auto& [k, v] : values) total += v.size();
  out.reserve(total);
  std::size_t pos = 0;
  while (true) {
    const std::size_t a = tmpl.find("{{", pos);
    if (a == std::string_view::npos) break;
    const std::size_t b = tmpl.find("}}", a + 2);
    if (b == std::string_view::npos) break;
    const std::string_view name = tmpl.substr(a + 2, b - a - 2);
    const std::string_view* value = nullptr;
    for (const auto& [k, v] : values)
      if (k == name) value = &v;
    if (value == nullptr) throw Error("report template: no value for {{" + std::string(name) + "}}");
    out.append(tmpl.substr(pos, a - pos));
    out.append(*value);
    pos = b + 2;
  }
  out.append(tmpl.substr(pos));
  return out;
}

/// Text safe inside an inline `<script>`: `</script` cannot occur (it would end the element).
/// @throws Error when a vendored script contains it (it never does; checked, not assumed).
[[nodiscard]] inline std::string_view checked_script(std::string_view js, const char* name) {
  if (js.find("</script") != std::string_view::npos)
    throw Error(std::string("report asset ") + name + " contains </script");
  return js;
}

/// The whole page of one video's report (`data_json` from build_report_data) or of a batch
/// (`kind` "batch", data = the index); `background_uri` may be empty.
[[nodiscard]] inline std::string render_page(std::string_view title, std::string_view kind, std::string_view data_json,
                                             std::string_view background_uri) {
  const std::string safe_data = script_safe(data_json);
  const std::string esc_title = markup_escape(title);
  const std::string lic = markup_escape(assets::licenses);
  return fill_template(assets::template_html, {{"TITLE", esc_title},
                                               {"KIND", kind},
                                               {"UPLOT_CSS", assets::uplot_css},
                                               {"REPORT_CSS", assets::report_css},
                                               {"UPLOT_JS", checked_script(assets::uplot_js, "uPlot")},
                                               {"FLATBUSH_JS", checked_script(assets::flatbush_js, "Flatbush")},
                                               {"REPORT_JS", checked_script(assets::report_js, "report.js")},
                                               {"DATA", safe_data},
                                               {"BACKGROUND", background_uri},
                                               {"LICENSES", lic}});
}

}  // namespace geotrack::report
