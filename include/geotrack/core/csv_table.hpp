// SPDX-License-Identifier: MIT
/// @file A header-driven CSV table: columns looked up by name, numbers parsed on demand with errors
/// naming file, line and column. For files whose columns vary (the dataset CSV with its optional
/// columns, aggregated datasets, ID maps).
#pragma once

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"

namespace geotrack {

class CsvTable {
 public:
  /// Reads a comma-separated file whose first line is the header.
  /// @throws Error for an empty file or a row with a different field count (file and line named).
  explicit CsvTable(const std::filesystem::path& path) : file_(path.string()) {
    LineReader r(path);
    std::string_view line;
    if (!r.next(line)) throw make_error({file_}, "empty CSV file (no header)");
    for (auto f : split(line, ',')) header_.emplace_back(f);
    while (r.next(line)) {
      if (trim(line).empty()) continue;
      auto f = split(line, ',');
      if (f.size() != header_.size())
        throw make_error(r.where(),
                         "expected " + value_text(header_.size()) + " fields, found " + value_text(f.size()));
      std::vector<std::string> row;
      row.reserve(f.size());
      for (auto x : f) row.emplace_back(x);
      rows_.push_back(std::move(row));
      lines_.push_back(r.line_number());
    }
  }
  [[nodiscard]] const std::vector<std::string>& header() const noexcept { return header_; }
  [[nodiscard]] std::size_t size() const noexcept { return rows_.size(); }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  /// Index of a column, or nullopt.
  [[nodiscard]] std::optional<std::size_t> find(std::string_view name) const {
    for (std::size_t i = 0; i < header_.size(); ++i)
      if (header_[i] == name) return i;
    return std::nullopt;
  }
  [[nodiscard]] bool has(std::string_view name) const { return find(name).has_value(); }
  /// Index of a required column. @throws Error naming the file and the column.
  [[nodiscard]] std::size_t require(std::string_view name) const {
    if (auto i = find(name)) return *i;
    throw make_error({file_, 1, std::string(name)}, "required column missing");
  }
  [[nodiscard]] const std::string& text(std::size_t row, std::size_t col) const { return rows_[row][col]; }
  /// A numeric column; empty fields are NaN. @throws Error naming file, line, column and value.
  [[nodiscard]] std::vector<double> numbers(std::string_view name) const {
    const std::size_t c = require(name);
    std::vector<double> out(rows_.size());
    for (std::size_t i = 0; i < rows_.size(); ++i)
      out[i] = rows_[i][c].empty() ? std::numeric_limits<double>::quiet_NaN()
                                   : parse_double(rows_[i][c], {file_, lines_[i], std::string(name)});
    return out;
  }
  /// An integer column. @throws Error naming file, line, column and value (empty fields too).
  [[nodiscard]] std::vector<std::int64_t> integers(std::string_view name) const {
    const std::size_t c = require(name);
    std::vector<std::int64_t> out(rows_.size());
    for (std::size_t i = 0; i < rows_.size(); ++i)
      out[i] = parse_int(rows_[i][c], {file_, lines_[i], std::string(name)});
    return out;
  }
  /// 1-based file line of a data row.
  [[nodiscard]] std::int64_t line_of(std::size_t row) const { return lines_[row]; }

 private:
  std::string file_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::int64_t> lines_;
};

namespace io {
using geotrack::CsvTable;  ///< its name before core/
}  // namespace io

}  // namespace geotrack
