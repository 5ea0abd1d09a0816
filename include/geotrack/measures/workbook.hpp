// SPDX-License-Identifier: MIT
/// @file The counts as an .xlsx workbook in the layout of a count report (libxlsxwriter, Debian
/// libxlsxwriter-dev; target geotrack::xlsx): a turning-movement sheet for all vehicles, one in
/// passenger car units and one per class (rows: intervals; columns: approach x movement with the
/// approach over its movements; row and column totals; the peak hour's rows marked, its volume,
/// factor and heavy-vehicle share below), the OD matrix and a summary. Written to a temporary file,
/// then renamed.
#pragma once

#include <xlsxwriter.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/measures/tables.hpp"

namespace geotrack::measures {

struct WorkbookInfo {
  std::string title = "Turning-movement counts";  ///< the sheets' first row
  std::string site;                               ///< e.g. the dataset's name
};

namespace detail {

/// One turning-movement sheet: `select` picks the cells (and `weight` what they add).
template <class Select, class Weight>
void movement_sheet(lxw_workbook* wb, const char* name, const Counts& c, const std::vector<Gate>& gates,
                    const WorkbookInfo& info, const std::string& unit, Select select, Weight weight) {
  lxw_worksheet* ws = workbook_add_worksheet(wb, name);
  lxw_format* bold = workbook_add_format(wb);
  format_set_bold(bold);
  lxw_format* head = workbook_add_format(wb);
  format_set_bold(head), format_set_align(head, LXW_ALIGN_CENTER), format_set_border(head, LXW_BORDER_THIN);
  format_set_bg_color(head, 0xDDEBF7);
  lxw_format* cell = workbook_add_format(wb);
  format_set_border(cell, LXW_BORDER_THIN), format_set_num_format(cell, unit == "PCU" ? "0.0" : "0");
  lxw_format* peak = workbook_add_format(wb);
  format_set_border(peak, LXW_BORDER_THIN), format_set_num_format(peak, unit == "PCU" ? "0.0" : "0");
  format_set_bg_color(peak, 0xFFF2CC);
  lxw_format* total = workbook_add_format(wb);
  format_set_bold(total), format_set_border(total, LXW_BORDER_THIN);
  format_set_num_format(total, unit == "PCU" ? "0.0" : "0");
  // columns: approach x movement seen among the selected complete journeys
  std::map<std::string, std::set<int>> cols;
  for (const CountCell& k : c.cells)
    if (k.entry_gate >= 0 && k.exit_gate >= 0 && select(k))
      cols[approach_name(gates, k.entry_gate)].insert(static_cast<int>(k.movement));
  std::vector<std::pair<std::string, int>> order;
  for (const auto& [a, ms] : cols)
    for (int m : ms) order.emplace_back(a, m);
  worksheet_write_string(ws, 0, 0, (info.title + (info.site.empty() ? "" : ": " + info.site)).c_str(), bold);
  worksheet_write_string(
      ws, 1, 0, (unit + ", " + value_text(c.bin_s / 60) + "-minute intervals from the start").c_str(), nullptr);
  const lxw_row_t h = 3;
  worksheet_merge_range(ws, h, 0, h + 1, 0, "Interval start", head);
  worksheet_merge_range(ws, h, 1, h + 1, 1, "Interval end", head);
  lxw_col_t col = 2;
  for (const auto& [a, ms] : cols) {
    const auto width = static_cast<lxw_col_t>(ms.size());
    if (width > 1)
      worksheet_merge_range(ws, h, col, h, static_cast<lxw_col_t>(col + width - 1), a.c_str(), head);
    else
      worksheet_write_string(ws, h, col, a.c_str(), head);
    for (int m : ms) worksheet_write_string(ws, h + 1, col++, to_string(static_cast<Movement>(m)), head);
  }
  const lxw_col_t total_col = col;
  worksheet_merge_range(ws, h, total_col, h + 1, total_col, "Total", head);
  worksheet_merge_range(ws, h, total_col + 1, h + 1, total_col + 1, "Peak hour", head);
  std::vector<std::vector<double>> v(c.intervals, std::vector<double>(order.size(), 0));
  for (const CountCell& k : c.cells) {
    if (k.entry_gate < 0 || k.exit_gate < 0 || !select(k)) continue;
    const auto it = std::find(order.begin(), order.end(),
                              std::pair(approach_name(gates, k.entry_gate), static_cast<int>(k.movement)));
    v[k.interval][static_cast<std::size_t>(it - order.begin())] += weight(k);
  }
  const auto clock = [](double s) {
    char b[64];
    const auto t = static_cast<long>(std::llround(s));
    std::snprintf(b, sizeof b, "%02ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    return std::string(b);
  };
  std::vector<double> col_total(order.size(), 0);
  double all = 0;
  lxw_row_t row = h + 2;
  for (std::size_t i = 0; i < c.intervals; ++i, ++row) {
    const bool in_peak = c.peak.found && i >= c.peak.first_interval && i < c.peak.first_interval + c.peak.intervals;
    lxw_format* f = in_peak ? peak : cell;
    const double t0 = c.origin_s + static_cast<double>(i) * c.bin_s;
    worksheet_write_string(ws, row, 0, clock(t0).c_str(), f);
    worksheet_write_string(ws, row, 1, clock(t0 + c.bin_s).c_str(), f);
    double sum = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      worksheet_write_number(ws, row, static_cast<lxw_col_t>(2 + k), v[i][k], f);
      sum += v[i][k], col_total[k] += v[i][k];
    }
    all += sum;
    worksheet_write_number(ws, row, total_col, sum, f);
    worksheet_write_string(ws, row, total_col + 1, in_peak ? "peak" : "", f);
  }
  worksheet_write_string(ws, row, 0, "Total", total);
  worksheet_write_string(ws, row, 1, "", total);
  for (std::size_t k = 0; k < order.size(); ++k)
    worksheet_write_number(ws, row, static_cast<lxw_col_t>(2 + k), col_total[k], total);
  worksheet_write_number(ws, row, total_col, all, total);
  row += 2;
  if (c.peak.found) {
    const double t0 = c.origin_s + static_cast<double>(c.peak.first_interval) * c.bin_s;
    worksheet_write_string(ws, row, 0, "Peak hour", bold);
    worksheet_write_string(ws, row++, 1, (clock(t0) + " - " + clock(t0 + 3600)).c_str(), nullptr);
    worksheet_write_string(ws, row, 0, "Peak-hour factor", bold);
    worksheet_write_number(ws, row++, 1, c.peak.peak_hour_factor, nullptr);
    worksheet_write_string(ws, row, 0, "Heavy vehicles", bold);
    worksheet_write_number(ws, row++, 1, c.peak.heavy_share, nullptr);
  } else {
    worksheet_write_string(ws, row++, 0, "No peak hour: the recording is shorter than an hour", nullptr);
  }
  worksheet_set_column(ws, 0, 1, 13, nullptr);
  worksheet_set_column(ws, 2, total_col + 1, 10, nullptr);
  worksheet_freeze_panes(ws, h + 2, 2);
}

}  // namespace detail

/// Writes the count workbook (sheets "All vehicles", "PCU", one per class seen, "OD matrix",
/// "Summary"). @throws Error naming the file when it cannot be written.
inline void write_count_workbook(const std::filesystem::path& path, const Counts& c, const std::vector<Gate>& gates,
                                 const JourneySet& js, const WorkbookInfo& info = {}) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  lxw_workbook* wb = workbook_new(tmp.string().c_str());
  if (!wb) throw make_error({path.string()}, "cannot create the workbook");
  const auto all = [](const CountCell&) { return true; };
  const auto vehicles = [](const CountCell& k) { return static_cast<double>(k.vehicles); };
  detail::movement_sheet(wb, "All vehicles", c, gates, info, "Vehicles", all, vehicles);
  detail::movement_sheet(wb, "PCU", c, gates, info, "PCU", all, [](const CountCell& k) { return k.pcu; });
  std::set<ClassId> classes;
  for (const CountCell& k : c.cells) classes.insert(k.vehicle_class);
  for (ClassId cls : classes) {
    const std::string name = class_name(cls);
    detail::movement_sheet(
        wb, name.c_str(), c, gates, info, "Vehicles (" + name + ")",
        [cls](const CountCell& k) { return k.vehicle_class == cls; }, vehicles);
  }
  // the OD matrix
  lxw_worksheet* od = workbook_add_worksheet(wb, "OD matrix");
  lxw_format* bold = workbook_add_format(wb);
  format_set_bold(bold);
  const OdTable t = od_table(c, gates);
  worksheet_write_string(od, 0, 0, "Entry\\Exit", bold);
  for (std::size_t k = 0; k < t.columns.size(); ++k)
    worksheet_write_string(od, 0, static_cast<lxw_col_t>(k + 1), t.columns[k].c_str(), bold);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    worksheet_write_string(od, static_cast<lxw_row_t>(r + 1), 0, t.rows[r].c_str(), bold);
    for (std::size_t k = 0; k < t.columns.size(); ++k)
      worksheet_write_number(od, static_cast<lxw_row_t>(r + 1), static_cast<lxw_col_t>(k + 1),
                             static_cast<double>(t.vehicles[r][k]), nullptr);
  }
  worksheet_set_column(od, 0, 0, 20, nullptr);
  lxw_worksheet* sum = workbook_add_worksheet(wb, "Summary");
  const std::pair<const char*, double> rows[] = {
      {"complete journeys", static_cast<double>(c.complete)},
      {"seen only entering", static_cast<double>(c.entry_only)},
      {"seen only leaving", static_cast<double>(c.exit_only)},
      {"crossed no gate", static_cast<double>(c.no_gate)},
      {"track pieces joined", static_cast<double>(js.joins)},
      {"interval (s)", c.bin_s},
      {"heavy-vehicle share", c.heavy_share},
  };
  lxw_row_t r = 0;
  for (const auto& [k, v] : rows) {
    worksheet_write_string(sum, r, 0, k, bold);
    if (std::isfinite(v)) worksheet_write_number(sum, r, 1, v, nullptr);
    ++r;
  }
  worksheet_set_column(sum, 0, 0, 22, nullptr);
  if (const lxw_error err = workbook_close(wb); err != LXW_NO_ERROR) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw make_error({path.string()}, std::string("cannot write the workbook: ") + lxw_strerror(err));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw make_error({path.string()}, "cannot rename the workbook into place: " + ec.message());
}

}  // namespace geotrack::measures
