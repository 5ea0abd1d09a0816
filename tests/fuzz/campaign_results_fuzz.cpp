// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the campaign result files (campaign/results.hpp, `geotrack sweep --compare`
/// and `--plot`): parse, summarise, write the summary CSV. Invariants: only geotrack::Error leaves
/// the reader; the result written back (to_json) parses back to the same scenes and trial counts.
#include "fuzz_support.hpp"
#include "geotrack/campaign/results.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_result.json", fuzz::as_text(data, size));
  return fuzz::run(path.string(), [&] {
    const campaign::CombinationResult r = campaign::read_combination(path);
    const std::vector<double> eps{0.5, 1, 2};
    const auto s = campaign::summarize(r, eps);
    GEOTRACK_FUZZ_CHECK(s.hea.size() == eps.size(), "");
    (void)campaign::summary_csv({{1, r}}, eps);
    const campaign::Json j = campaign::to_json(r);
    const auto back = fuzz::must_parse(
        "written back", [&] { return campaign::combination_from_json(campaign::Json::parse(j.dump()), "w.json"); });
    GEOTRACK_FUZZ_CHECK(back.scenes.size() == r.scenes.size() && back.dropped == r.dropped, "");
    for (std::size_t i = 0; i < r.scenes.size(); ++i)
      GEOTRACK_FUZZ_CHECK(back.scenes[i].name == r.scenes[i].name && back.scenes[i].size() == r.scenes[i].size(), "");
  });
}
