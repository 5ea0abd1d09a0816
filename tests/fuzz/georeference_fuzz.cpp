// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the whole post-processing of a track file (`geotrack georeference`): the
/// bytes are a track file, run through traffic::postprocess with the geo chain (with and without
/// the extraction stages and gap interpolation), then the rows that cannot be placed are dropped
/// and the dataset CSV is written and read back. Invariants: only geotrack::Error leaves it; no
/// allocation sized by the frame numbers (kinematics, timestamps); every row written has a finite
/// position.
#include "fuzz_support.hpp"
#include "geotrack/geo/chain.hpp"
#include "geotrack/io/dataset_csv.hpp"
#include "geotrack/io/tracks.hpp"
#include "geotrack/traffic/postprocess.hpp"
#include "geotrack/traffic/unlocated.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  static const geo::Chain chain = [] {
    Homography h;
    h << 1.156, 1.491, 1099.6, -1.472, 1.159, 4612.1, 1.08e-06, 3.31e-06, 1.0003;  // the sample's, rounded
    return geo::Chain(h,
                      geo::OrthoAffine{126.66123893518977, 37.389706156852831, 3.4e-07, -2.7e-07, 2.3e-13, -1.3e-13});
  }();
  return fuzz::run("tracks.txt", [&] {
    const TrackTable tracks = io::parse_tracks("tracks.txt", std::string(fuzz::as_text(data, size)));
    std::vector<FrameIndex> frames;
    std::vector<std::string> stamps;
    for (std::size_t i = 0; i < tracks.size() && i < 64; ++i)
      frames.push_back(tracks.frame[i]), stamps.emplace_back("2022-10-07 17:52:13.500");
    const traffic::FrameTimestamps ts(frames, stamps);
    for (const bool extraction : {false, true}) {
      traffic::PostprocessOptions o;
      o.visibility = {3840, 2160, 4};
      o.output_filter.min_rows = 2;
      o.run_extraction = extraction;
      o.interpolate = extraction;
      traffic::DatasetTable d = traffic::postprocess(tracks, chain, o, {.timestamps = &ts});
      (void)traffic::drop_unlocated_rows(d);
      const std::string csv = io::format_dataset(d);
      const auto path = fuzz::write_scratch("out_georef.csv", csv);
      const traffic::DatasetTable back =
          fuzz::must_parse("dataset written back", [&] { return io::read_dataset(path); });
      GEOTRACK_FUZZ_CHECK(back.size() == d.size(), "");
      for (std::size_t i = 0; i < back.size(); ++i)
        GEOTRACK_FUZZ_CHECK(traffic::is_located(back, i), "a row without a position was written");
    }
  });
}
