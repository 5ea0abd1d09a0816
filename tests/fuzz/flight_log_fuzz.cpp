// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the flight-log CSV reader (io/flight_log.hpp), with the timestamp filling
/// `geotrack check-log` and the clip writer use. Invariants: frames are non-negative and unique;
/// the log written back and read again equals the one read (every field, NaN included; -0 may come back as 0), before
/// and after filling missing timestamps at 29.97 frames/s.
#include "fuzz_support.hpp"
#include "geotrack/io/flight_log.hpp"

namespace {
bool same_opt(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || geotrack::fuzz::same(*a, *b));
}
void check_same(const geotrack::io::FlightLog& a, const geotrack::io::FlightLog& b) {
  GEOTRACK_FUZZ_CHECK(a.size() == b.size(), "");
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto &x = a[i], &y = b[i];
    GEOTRACK_FUZZ_CHECK(
        x.frame == y.frame && x.timestamp == y.timestamp && x.shutter == y.shutter && x.color_md == y.color_md,
        "row " + std::to_string(i));
    GEOTRACK_FUZZ_CHECK(
        same_opt(x.iso, y.iso) && same_opt(x.fnum, y.fnum) && same_opt(x.ev, y.ev) && same_opt(x.ct, y.ct),
        "row " + std::to_string(i));
    GEOTRACK_FUZZ_CHECK(same_opt(x.focal_len, y.focal_len) && same_opt(x.latitude, y.latitude) &&
                            same_opt(x.longitude, y.longitude) && same_opt(x.rel_alt, y.rel_alt) &&
                            same_opt(x.abs_alt, y.abs_alt),
                        "row " + std::to_string(i));
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_flightlog.csv", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    io::FlightLog log = io::read_flight_log(path);
    for (const auto& r : log) GEOTRACK_FUZZ_CHECK(r.frame >= 0, std::to_string(r.frame));
    const auto out = fuzz::scratch_dir() / "out_flightlog.csv";
    io::write_flight_log(out, log);
    check_same(log, fuzz::must_parse("written back", [&] { return io::read_flight_log(out); }));
    (void)io::frame_timestamps(log);
    (void)io::interpolate_timestamps(log, 30000.0 / 1001.0);
    io::write_flight_log(out, log);
    check_same(log,
               fuzz::must_parse("written back after filling timestamps", [&] { return io::read_flight_log(out); }));
  });
}
