// SPDX-License-Identifier: MIT
/// @file Fuzz harness of the option and configuration values parsed from text: CRS names
/// (geo/crs.hpp, `--target-crs` / `georef.transformation.target_crs`), smoothing boundary modes,
/// and `key=value` registration settings (registration/config.hpp). The first line is the key,
/// the rest the value. Invariants: only geotrack::Error leaves them; a CRS that is accepted maps
/// a point near its origin to finite coordinates.
#include "fuzz_support.hpp"
#include "geotrack/geo/crs.hpp"
#include "geotrack/registration/config.hpp"
#include "geotrack/traffic/smoothing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace geotrack;
  const std::string_view s = fuzz::as_text(data, size);
  fuzz::run("", [&] {
    const geo::TransverseMercatorCrs crs = geo::crs_from_name(s);
    const auto& o = crs.options();
    const Vec2 xy = crs.forward(o.lat0_deg, o.lon0_deg + 0.5);
    GEOTRACK_FUZZ_CHECK(xy.allFinite(), "an accepted CRS maps a point near its origin to a non-finite position");
    (void)crs.inverse(xy);
  });
  fuzz::run("", [&] { (void)traffic::smoothing::parse_boundary(s); });
  const std::size_t nl = s.find('\n');
  fuzz::run("", [&] {
    registration::RegistrationConfig c;
    registration::set_config_value(c, s.substr(0, nl),
                                   nl == std::string_view::npos ? std::string_view{} : s.substr(nl + 1));
    registration::validate(c);
  });
  return 0;
}
