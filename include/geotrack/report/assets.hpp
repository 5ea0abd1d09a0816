// SPDX-License-Identifier: MIT
/// @file The report's page assets: src/report/ (template.html, report.css, report.js) and its
/// vendor/ folder (uPlot, Flatbush and their licences), turned into the generated header
/// `geotrack/report/asset_texts.hpp` by cmake/GeotrackReportAssets.cmake, so a report needs no
/// file beside the program or the library.
#pragma once

#include <string_view>

#include "geotrack/report/asset_texts.hpp"

namespace geotrack::report::assets {
inline constexpr std::string_view template_html = detail::k_template_html;  ///< the page, with {{...}} placeholders
inline constexpr std::string_view report_css = detail::k_report_css;        ///< the page's styles
inline constexpr std::string_view report_js = detail::k_report_js;          ///< the page's script
inline constexpr std::string_view uplot_js = detail::k_uplot_js;            ///< uPlot (vendored)
inline constexpr std::string_view uplot_css = detail::k_uplot_css;          ///< uPlot's styles (vendored)
inline constexpr std::string_view flatbush_js = detail::k_flatbush_js;      ///< Flatbush (vendored)
inline constexpr std::string_view licenses = detail::k_licenses;  ///< vendor/VERSIONS.md and the licence texts
}  // namespace geotrack::report::assets
