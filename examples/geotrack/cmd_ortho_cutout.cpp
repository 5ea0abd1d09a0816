// SPDX-License-Identifier: MIT
/// @file `geotrack ortho-cutout`: square cut-outs per location from a large orthophoto GeoTIFF,
/// georeferencing kept (exports/ortho_cutout.hpp, GDAL). Like cmd_export.cpp, only this file sees
/// GDAL's headers (CMakeLists.txt); without GDAL the command says so.
#include <algorithm>
#include <cstdio>

#include "command.hpp"
#include "wrangling_common.hpp"
#if GEOTRACK_HAVE_GIS
#include "geotrack/exports/ortho_cutout.hpp"
#endif

namespace cmd_ortho_cutout {  // not anonymous: the program is a unity build (CMakeLists.txt)

struct Args {
  std::string ortho, centres, out = "cutouts";
  std::vector<std::string> only;
  double size_m = 200;
  bool allow_clipped = true;
};

void run(const Args& a) {
  using namespace geotrack;
  auto locs = cli::read_location_map(a.centres);
  if (!a.only.empty()) {
    std::erase_if(locs, [&](const wrangling::Location& l) {
      return std::find(a.only.begin(), a.only.end(), l.label) == a.only.end();
    });
    if (locs.empty()) throw make_error({a.centres, 0, "--only"}, "none of the labels is in the location map");
  }
#if GEOTRACK_HAVE_GIS
  std::vector<exports::CutoutLocation> in;
  for (const auto& l : locs) in.push_back({l.label, l.lat_deg, l.lon_deg});
  const auto cuts = exports::ortho_cutouts(a.ortho, in, a.out, {.size_m = a.size_m});
  std::size_t written = 0;
  for (const auto& c : cuts) {
    if (c.status != Status::ok) {
      if (!cli::global_options().quiet)
        std::printf("%s: outside the orthophoto (pixel %.1f, %.1f): not written\n", c.label.c_str(), c.centre_px,
                    c.centre_py);
      continue;
    }
    ++written;
    if (!cli::global_options().quiet)
      std::printf("%s: %s  %dx%d px from (%d, %d)%s\n", c.label.c_str(), c.file.string().c_str(), c.width, c.height,
                  c.x0, c.y0, c.clipped ? "  (clipped at the orthophoto's edge)" : "");
  }
  if (written == 0) throw make_error({a.ortho}, "no location lies on the orthophoto");
#else
  (void)locs;
  throw Error("ortho-cutout needs GDAL: this geotrack was built without it (install libgdal-dev and reconfigure)");
#endif
}

void setup(CLI::App& app) {
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand(
      "ortho-cutout", "Square cut-outs per location from a large orthophoto GeoTIFF, georeferencing kept (GDAL)");
  c->add_option("ORTHO", a->ortho, "Orthophoto GeoTIFF (any CRS GDAL knows; rotated geotransforms kept)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--centres", a->centres,
                "Location map JSON {\"label\": [lat, lon]} (songdo_intersections.json format; required)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--size", a->size_m, "Side of each square cut-out (m, along the raster's pixel axes; default 200)")
      ->check(CLI::PositiveNumber);
  c->add_option("--only", a->only, "Only these labels (default: every location of the map)");
  c->add_option("-o,--out", a->out, "Output folder: <label>.tif per location (default cutouts)");
  c->callback([a] { run(*a); });
}

GEOTRACK_REGISTER_COMMAND("ortho-cutout", setup);

}  // namespace cmd_ortho_cutout
