// SPDX-License-Identifier: MIT
/// @file The per-location cache of H_master->ortho (geo-trax's master-frame
/// cache): a text file of three lines - the 9 values (`%.20g`, comma-separated), the MD5 key,
/// and a stats line - recomputed when the key (the MD5 of the image bytes) differs.
#pragma once

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "geotrack/core/md5.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"
#include "geotrack/core/types.hpp"

namespace geotrack::io {

struct CachedHomography {
  Homography matrix = Homography::Identity();
  std::string key;    ///< MD5 hex of the images' bytes
  std::string stats;  ///< free text: inliers, matches, time
};

/// The cache key of a registration: MD5 of the source image's bytes followed by the
/// destination image's bytes (so changing either invalidates the entry).
/// @throws Error when a file cannot be read.
[[nodiscard]] inline std::string image_pair_key(const std::filesystem::path& src, const std::filesystem::path& dst) {
  Md5 m;
  m.update(read_file(src));
  m.update(read_file(dst));
  return m.hex();
}

/// Reads a cache file; nullopt when it does not exist.
/// @throws Error naming the file and line for a malformed entry.
[[nodiscard]] inline std::optional<CachedHomography> read_homography_cache(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  LineReader r(path);
  std::string_view line;
  CachedHomography c;
  if (!r.next(line)) throw make_error({path.string()}, "empty homography cache file");
  const auto f = split(line, ',');
  if (f.size() != 9) throw make_error(r.where(), "expected 9 comma-separated values, found " + value_text(f.size()));
  for (int i = 0; i < 9; ++i) {
    const auto where = r.where(std::string{'h', static_cast<char>('1' + i)});
    c.matrix(i / 3, i % 3) = parse_double(f[static_cast<std::size_t>(i)], where);
    if (!std::isfinite(c.matrix(i / 3, i % 3)))
      throw make_error(where, "value is not finite", f[static_cast<std::size_t>(i)]);
  }
  if (!r.next(line) || trim(line).size() != 32) throw make_error(r.where("md5"), "expected a 32-digit MD5 line", line);
  c.key = std::string(trim(line));
  if (r.next(line)) c.stats = std::string(trim(line));
  return c;
}

/// Writes a cache file atomically.
inline void write_homography_cache(const std::filesystem::path& path, const CachedHomography& c) {
  std::string s;
  for (int i = 0; i < 9; ++i) s += (i ? "," : "") + format_g(c.matrix(i / 3, i % 3), 20);
  write_file_atomic(path, s + "\n" + c.key + "\n" + c.stats + "\n");
}

}  // namespace geotrack::io
