// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the DJI subtitle reader (io/dji_srt.hpp), both layouts. Invariants: what
/// `geotrack srt2csv` writes (the flight-log CSV) reads back as the same log, and the log written
/// back as a Mavic 3 style SRT parses back with the same frames, timestamps and full-precision
/// fields.
#include "fuzz_support.hpp"
#include "geotrack/io/dji_srt.hpp"

namespace {
bool same_opt(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || geotrack::fuzz::same(*a, *b));
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in.srt", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const io::FlightLog log = io::read_dji_srt(path);
    const auto csv = fuzz::scratch_dir() / "out_srt.csv";
    io::write_flight_log(csv, log);
    const io::FlightLog back = fuzz::must_parse("srt2csv output read back", [&] { return io::read_flight_log(csv); });
    GEOTRACK_FUZZ_CHECK(back.size() == log.size(), "");
    for (std::size_t i = 0; i < log.size(); ++i) {
      GEOTRACK_FUZZ_CHECK(back[i].frame == log[i].frame && back[i].timestamp == log[i].timestamp,
                          "row " + std::to_string(i));
      GEOTRACK_FUZZ_CHECK(same_opt(back[i].latitude, log[i].latitude) &&
                              same_opt(back[i].longitude, log[i].longitude) &&
                              same_opt(back[i].rel_alt, log[i].rel_alt) && same_opt(back[i].iso, log[i].iso),
                          "row " + std::to_string(i));
    }
    const auto srt = fuzz::scratch_dir() / "out.srt";
    io::write_dji_srt(srt, log);
    const io::FlightLog again = fuzz::must_parse("SRT written back", [&] { return io::read_dji_srt(srt); });
    GEOTRACK_FUZZ_CHECK(again.size() == log.size(), std::to_string(again.size()) + " vs " + std::to_string(log.size()));
    for (std::size_t i = 0; i < log.size(); ++i) {
      GEOTRACK_FUZZ_CHECK(again[i].frame == log[i].frame && again[i].timestamp == log[i].timestamp,
                          "row " + std::to_string(i));
      GEOTRACK_FUZZ_CHECK(same_opt(again[i].latitude, log[i].latitude) &&
                              same_opt(again[i].longitude, log[i].longitude) && same_opt(again[i].fnum, log[i].fnum) &&
                              same_opt(again[i].ev, log[i].ev),
                          "row " + std::to_string(i));
    }
  });
}
