// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the flight-log timestamp parser (io/flight_log.hpp, "YYYY-MM-DD
/// hh:mm:ss.sss"). Invariant: a stamp that parses formats back to a stamp of the same instant.
#include "fuzz_support.hpp"
#include "geotrack/io/flight_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  return fuzz::run("", [&] {
    const auto t = io::parse_timestamp_ms(fuzz::as_text(data, size));
    if (!t) return;
    const std::string s = io::format_timestamp_ms(*t);
    const auto back = io::parse_timestamp_ms(s);
    GEOTRACK_FUZZ_CHECK(back && *back == *t, s);
  });
}
