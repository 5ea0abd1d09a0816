// SPDX-License-Identifier: MIT
/// @file The ground-control file of the `gcp` georeferencing tier (docs/formats.md): a CSV whose
/// header names its columns, either points on the reference frame with their position
/// (`x_px,y_px,lon_deg,lat_deg` or `x_px,y_px,easting_m,northing_m` in the local CRS) or known
/// distances between two reference-frame pixels (`x1_px,y1_px,x2_px,y2_px,distance_m`). Lines
/// starting with '#' and blank lines are skipped; without a header, 4 fields are lon/lat points
/// and 5 fields a distance.
#pragma once

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::io {

/// One control point as read: reference px and either (lon, lat) degrees or (easting, northing) m.
struct GcpRow {
  Vec2 px{0, 0};
  Vec2 position{0, 0};  ///< (lon, lat) deg when `lonlat`, else (easting, northing) m
  bool lonlat = true;
  std::int64_t line = 0;  ///< for messages
};
/// One known distance as read.
struct DistanceRow {
  Vec2 a_px{0, 0}, b_px{0, 0};
  double metres = 0;
  std::int64_t line = 0;
};
struct GcpFile {
  std::vector<GcpRow> points;
  std::vector<DistanceRow> distances;
};

/// @throws Error naming file, line and column for an unknown header, a row with another field
/// count than the header, a bad number, a latitude outside [-90, 90] or a distance <= 0.
[[nodiscard]] inline GcpFile read_gcp_file(const std::filesystem::path& path) {
  LineReader r(path);
  GcpFile out;
  std::string_view line;
  enum class Kind { unknown, lonlat, en, distance } kind = Kind::unknown;
  std::array<int, 5> col{0, 1, 2, 3, 4};
  std::vector<std::string> names;
  auto lower = [](std::string_view s) {
    std::string o(s);
    for (auto& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return o;
  };
  bool first = true;
  while (r.next(line)) {
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    const auto f = split(t, ',');
    if (first) {
      first = false;
      const bool header =
          !f.empty() && !f[0].empty() && (std::isalpha(static_cast<unsigned char>(f[0][0])) || f[0][0] == '_');
      if (header) {
        for (auto v : f) names.push_back(lower(v));
        auto find = [&](std::initializer_list<const char*> alts) {
          for (std::size_t i = 0; i < names.size(); ++i)
            for (const char* a : alts)
              if (names[i] == a) return static_cast<int>(i);
          return -1;
        };
        const int x = find({"x", "x_px", "px_x", "u"}), y = find({"y", "y_px", "px_y", "v"});
        const int lon = find({"lon", "lon_deg", "longitude", "lng"}), lat = find({"lat", "lat_deg", "latitude"});
        const int e = find({"easting", "easting_m", "e", "e_m", "local_x"}),
                  n = find({"northing", "northing_m", "n", "n_m", "local_y"});
        const int x1 = find({"x1", "x1_px"}), y1 = find({"y1", "y1_px"}), x2 = find({"x2", "x2_px"}),
                  y2 = find({"y2", "y2_px"});
        const int d = find({"distance", "distance_m", "d_m", "metres", "meters"});
        if (x >= 0 && y >= 0 && lon >= 0 && lat >= 0)
          kind = Kind::lonlat, col = {x, y, lon, lat, -1};
        else if (x >= 0 && y >= 0 && e >= 0 && n >= 0)
          kind = Kind::en, col = {x, y, e, n, -1};
        else if (x1 >= 0 && y1 >= 0 && x2 >= 0 && y2 >= 0 && d >= 0)
          kind = Kind::distance, col = {x1, y1, x2, y2, d};
        else
          throw make_error(r.where("header"),
                           "expected the columns x_px,y_px,lon_deg,lat_deg or x_px,y_px,easting_m,northing_m or "
                           "x1_px,y1_px,x2_px,y2_px,distance_m",
                           t);
        continue;
      }
      kind = f.size() == 5 ? Kind::distance : Kind::lonlat;
      if (kind == Kind::distance)
        names = {"x1_px", "y1_px", "x2_px", "y2_px", "distance_m"};
      else
        names = {"x_px", "y_px", "lon_deg", "lat_deg"};
    }
    const std::size_t want = kind == Kind::distance ? 5 : 4;
    const std::size_t expected = std::max(want, names.size());
    if (f.size() != expected)
      throw make_error(r.where(),
                       "expected " + value_text(expected) + " fields like the header, found " + value_text(f.size()));
    auto num = [&](int c) {
      const auto i = static_cast<std::size_t>(c);
      return parse_double(f[i], r.where(i < names.size() ? names[i] : std::string("column ") + std::to_string(i + 1)));
    };
    if (kind == Kind::distance) {
      DistanceRow d{{num(col[0]), num(col[1])}, {num(col[2]), num(col[3])}, num(col[4]), r.where().line};
      if (!(d.metres > 0))
        throw make_error(r.where(names[static_cast<std::size_t>(col[4])]), "a distance must be > 0 m",
                         f[static_cast<std::size_t>(col[4])]);
      out.distances.push_back(d);
    } else {
      GcpRow g{{num(col[0]), num(col[1])}, {num(col[2]), num(col[3])}, kind == Kind::lonlat, r.where().line};
      if (g.lonlat && !(std::abs(g.position.y()) <= 90))
        throw make_error(r.where(names[static_cast<std::size_t>(col[3])]), "latitude must be in [-90, 90] deg",
                         f[static_cast<std::size_t>(col[3])]);
      out.points.push_back(g);
    }
  }
  return out;
}

}  // namespace geotrack::io
