// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the geo-trax track file reader (io/tracks.hpp). Invariant: a parsed table
/// written back (float32 `%g`) and parsed again is stable: the second and third generations are
/// equal column for column, and every row keeps a non-negative frame.
#include "fuzz_support.hpp"
#include "geotrack/io/tracks.hpp"

namespace {
void check_same(const geotrack::TrackTable& a, const geotrack::TrackTable& b) {
  using geotrack::fuzz::same;
  GEOTRACK_FUZZ_CHECK(a.size() == b.size(), std::to_string(a.size()) + " vs " + std::to_string(b.size()));
  GEOTRACK_FUZZ_CHECK(same(a.frame, b.frame) && same(a.id, b.id) && same(a.class_id, b.class_id), "");
  GEOTRACK_FUZZ_CHECK(same(a.cx, b.cx) && same(a.cy, b.cy) && same(a.w, b.w) && same(a.h, b.h), "");
  GEOTRACK_FUZZ_CHECK(same(a.cx_s, b.cx_s) && same(a.cy_s, b.cy_s) && same(a.w_s, b.w_s) && same(a.h_s, b.h_s), "");
  GEOTRACK_FUZZ_CHECK(same(a.score, b.score) && same(a.length_px, b.length_px) && same(a.width_px, b.width_px), "");
  GEOTRACK_FUZZ_CHECK(same(a.interpolated, b.interpolated) && a.has_interpolated_column == b.has_interpolated_column,
                      "");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  return fuzz::run("tracks.txt", [&] {
    const TrackTable t1 = io::parse_tracks("tracks.txt", std::string(fuzz::as_text(data, size)));
    for (std::size_t i = 0; i < t1.size(); ++i) GEOTRACK_FUZZ_CHECK(t1.frame[i] >= 0, std::to_string(t1.frame[i]));
    const TrackTable t2 =
        fuzz::must_parse("written back", [&] { return io::parse_tracks("w.txt", io::format_tracks(t1)); });
    const TrackTable t3 =
        fuzz::must_parse("written twice", [&] { return io::parse_tracks("w.txt", io::format_tracks(t2)); });
    check_same(t2, t3);
    GEOTRACK_FUZZ_CHECK(t1.size() == t2.size(), "");
  });
}
