// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the files the geotrack program parses itself (examples/geotrack/
/// config_files.hpp; geotrack/app/batch_inputs.hpp, register.hpp, track.hpp): batch manifests, registration key files
/// (`register --config`), tracker YAML (`track --config`) and probe reference CSVs
/// (`compare-probe`), all from the same bytes.
/// Invariants: only geotrack::Error leaves them, naming the file; the registration configuration
/// and the tracker options that load pass or fail their validation with an Error.
#include "config_files.hpp"
#include "geotrack/app/batch_inputs.hpp"
#include "fuzz_support.hpp"
#include "register_app.hpp"
#include "track_app.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const auto path = fuzz::write_scratch("in_cli.yaml", fuzz::as_text(data, size));
  fuzz::run(path.string(), [&] {
    for (const auto& e : app::read_manifest(path)) GEOTRACK_FUZZ_CHECK(e.where.line >= 1, "");
  });
  fuzz::run(path.string(), [&] {
    registration::RegistrationConfig c;
    cli::apply_registration_config_file(c, path.string());
    fuzz::run("", [&] { registration::validate(c); });
  });
  fuzz::run(path.string(), [&] {
    cli::TrackArgs a;
    cli::apply_tracker_config_file(path.string(), a, {});
    fuzz::run("", [&] {  // validates the six trackers' options, then builds the chosen one
      cli::apply_tracker_overrides(a, {});
      app::AnyTracker t(a.cfg, {}, /*external_warps=*/true);
    });
  });
  fuzz::run(path.string(), [&] {
    std::vector<Vec2> p;
    std::vector<double> v;
    cli::read_probe_reference(path.string(), p, v);
    GEOTRACK_FUZZ_CHECK(p.size() == v.size(), "");
  });
  return 0;
}
