// SPDX-License-Identifier: MIT
/// @file Shared helpers of the footage commands: location maps (JSON), printing findings.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/io/dji_srt.hpp"
#include "geotrack/io/flight_log.hpp"
#include "geotrack/wrangling/clips.hpp"
#include "geotrack/wrangling/findings.hpp"

namespace geotrack::cli {

/// Reads a location map `{"A": [lat, lon], ...}` (the songdo_intersections.json format).
/// @throws Error naming the file and the offending key.
inline std::vector<wrangling::Location> read_location_map(const std::filesystem::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(io::read_file(path));
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for numbers such as 1e999
    throw make_error({path.string()}, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object()) throw make_error({path.string()}, "expected an object {\"label\": [lat, lon], ...}");
  std::vector<wrangling::Location> out;
  for (const auto& [label, v] : j.items()) {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      throw make_error({path.string(), 0, label}, "expected [latitude, longitude] in degrees", v.dump());
    out.push_back({label, v[0].get<double>(), v[1].get<double>()});
  }
  return out;
}

using io::read_any_flight_log;

/// Prints findings as a table (or nothing); returns the number of errors.
inline int print_findings(const wrangling::Findings& f, bool json) {
  int errors = 0;
  if (json) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& x : f) {
      a.push_back({{"kind", x.kind},
                   {"severity", std::string(wrangling::to_string(x.severity))},
                   {"first_frame", x.first_frame},
                   {"last_frame", x.last_frame},
                   {"vehicle_id", x.vehicle_id},
                   {"message", x.message}});
      errors += x.severity == wrangling::Severity::error;
    }
    std::printf("%s\n", a.dump(2).c_str());
    return errors;
  }
  for (const auto& x : f) {
    errors += x.severity == wrangling::Severity::error;
    if (x.vehicle_id >= 0)
      std::printf("%-8s %-22s vehicle %-8lld %s\n", std::string(wrangling::to_string(x.severity)).c_str(),
                  x.kind.c_str(), static_cast<long long>(x.vehicle_id), x.message.c_str());
    else
      std::printf("%-8s %-22s frames %lld-%lld  %s\n", std::string(wrangling::to_string(x.severity)).c_str(),
                  x.kind.c_str(), static_cast<long long>(x.first_frame), static_cast<long long>(x.last_frame),
                  x.message.c_str());
  }
  std::printf("%zu finding(s), %d error(s)\n", f.size(), errors);
  return errors;
}

}  // namespace geotrack::cli
