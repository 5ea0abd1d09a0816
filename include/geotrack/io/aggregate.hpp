// SPDX-License-Identifier: MIT
/// @file Aggregation of per-video dataset CSVs (paper §3.6.3, Table dataset_columns): the CSVs of
/// one (date, location, session) recorded by several drones are merged into one file with
/// `Local_Time` (hh:mm:ss.sss, from Timestamp) and `Drone_ID` after Vehicle_ID, vehicle IDs offset
/// so they are unique, and Timestamp / Frame_Number dropped. Fields are copied verbatim.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"

namespace geotrack::io {

/// One input: a per-video CSV and the drone that recorded it.
struct AggregateInput {
  std::filesystem::path csv;
  std::int64_t drone_id = 1;  ///< 1..10 in Songdo
};

/// Result: the merged text and the id offset given to each input.
struct AggregateResult {
  std::string csv;
  std::vector<std::int64_t> id_offsets;
  std::size_t rows = 0;
};

/// Merges the inputs in the given order; input k's ids are shifted by the largest id of inputs
/// 0..k-1 (so 1-based ids stay 1-based and unique). All inputs must have the same header and a
/// Timestamp column.
/// @throws Error naming file and line for a different header, no Timestamp, a bad id (or one that
/// overflows once offset) or a timestamp that is not `YYYY-MM-DD hh:mm:ss.sss`.
[[nodiscard]] inline AggregateResult aggregate_csvs(const std::vector<AggregateInput>& inputs) {
  AggregateResult out;
  std::string header0;
  std::int64_t offset = 0;
  for (const auto& in : inputs) {
    LineReader r(in.csv);
    std::string_view line;
    if (!r.next(line)) throw make_error({in.csv.string()}, "empty CSV (no header)");
    const auto h = split(line, ',');
    if (header0.empty())
      header0 = std::string(line);
    else if (line != header0)
      throw make_error(r.where(), "header differs from the first input's", line);
    std::ptrdiff_t c_id = -1, c_ts = -1, c_fr = -1;
    for (std::size_t i = 0; i < h.size(); ++i) {
      if (h[i] == "Vehicle_ID") c_id = static_cast<std::ptrdiff_t>(i);
      if (h[i] == "Timestamp") c_ts = static_cast<std::ptrdiff_t>(i);
      if (h[i] == "Frame_Number") c_fr = static_cast<std::ptrdiff_t>(i);
    }
    if (c_id != 0) throw make_error(r.where("Vehicle_ID"), "the first column must be Vehicle_ID", line);
    if (c_ts < 0)
      throw make_error(r.where("Timestamp"), "no Timestamp column (write the CSVs with a flight log)", line);
    if (out.csv.empty()) {
      out.csv = "Vehicle_ID,Local_Time,Drone_ID";
      for (std::size_t i = 1; i < h.size(); ++i)
        if (static_cast<std::ptrdiff_t>(i) != c_ts && static_cast<std::ptrdiff_t>(i) != c_fr)
          out.csv += ',' + std::string(h[i]);
      out.csv += '\n';
    }
    out.id_offsets.push_back(offset);
    std::int64_t max_id = offset;
    while (r.next(line)) {
      if (trim(line).empty()) continue;
      const auto f = split(line, ',');
      if (f.size() != h.size())
        throw make_error(r.where(), "expected " + value_text(h.size()) + " fields, found " + value_text(f.size()));
      std::int64_t id = 0;
      if (__builtin_add_overflow(parse_int(f[0], r.where("Vehicle_ID")), offset, &id))
        throw make_error(r.where("Vehicle_ID"), "vehicle id out of range once offset by " + value_text(offset), f[0]);
      max_id = std::max(max_id, id);
      const std::string_view ts = f[static_cast<std::size_t>(c_ts)];
      if (ts.size() < 19 || ts[10] != ' ' || ts[13] != ':' || ts[16] != ':')
        throw make_error(r.where("Timestamp"), "expected YYYY-MM-DD hh:mm:ss.sss", ts);
      out.csv += std::to_string(id) + ',' + std::string(ts.substr(11)) + ',' + std::to_string(in.drone_id);
      for (std::size_t i = 1; i < f.size(); ++i)
        if (static_cast<std::ptrdiff_t>(i) != c_ts && static_cast<std::ptrdiff_t>(i) != c_fr)
          out.csv += ',' + std::string(f[i]);
      out.csv += '\n';
      ++out.rows;
    }
    offset = max_id;
  }
  return out;
}

}  // namespace geotrack::io
