// SPDX-License-Identifier: MIT
/// @file The report's page assets, compiled into the program from examples/geotrack/report/
/// (template.html, report.css, report.js) and vendor/ (uPlot, Flatbush and their licences) by
/// cmake/GeotrackEmbedAssets.cmake, so a report needs no file beside the program.
#pragma once

#include <string_view>

namespace geotrack::cli::report::assets {
extern const std::string_view template_html;  ///< the page, with {{...}} placeholders
extern const std::string_view report_css;
extern const std::string_view report_js;
extern const std::string_view uplot_js;
extern const std::string_view uplot_css;
extern const std::string_view flatbush_js;
extern const std::string_view licenses;  ///< vendor/VERSIONS.md and the licence texts
}  // namespace geotrack::cli::report::assets
