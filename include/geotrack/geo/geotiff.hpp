// SPDX-License-Identifier: MIT
/// @file GeoTIFF georeferencing tags (ModelPixelScale 33550, ModelTiepoint 33922,
/// ModelTransformation 34264, GeoKeyDirectory 34735 for the raster type) read from the first IFD
/// of a classic or BigTIFF file, either byte order, by a small self-contained parser: no libtiff
/// link is needed, and only the tag directory is read (never the pixels).
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/geo/ortho.hpp"

namespace geotrack::geo {

namespace detail {
class TiffBytes {
 public:
  TiffBytes(const std::filesystem::path& p) : path_(p.string()), in_(p, std::ios::binary) {
    if (!in_) throw make_error({path_}, "cannot open GeoTIFF file for reading");
  }
  void bytes(std::uint64_t off, void* dst, std::size_t n) {
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(off));
    in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
    if (!in_)
      throw make_error({path_}, "not a TIFF file or truncated (read past the end at offset " + value_text(off) + ")");
  }
  template <class T>
  T get(std::uint64_t off) {
    unsigned char b[sizeof(T)];
    bytes(off, b, sizeof(T));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<std::uint64_t>(b[big_ ? sizeof(T) - 1 - i : i]) << (8 * i);
    T out;
    if constexpr (sizeof(T) == 8)
      std::memcpy(&out, &v, 8);
    else if constexpr (sizeof(T) == 4) {
      const auto u = static_cast<std::uint32_t>(v);
      std::memcpy(&out, &u, 4);
    } else {
      const auto u = static_cast<std::uint16_t>(v);
      std::memcpy(&out, &u, 2);
    }
    return out;
  }
  bool big_ = false;
  std::string path_;

 private:
  std::ifstream in_;
};
}  // namespace detail

/// Reads the georeferencing tags. @throws Error naming the file when it is not a TIFF, is
/// truncated, or a tag has an unexpected type.
[[nodiscard]] inline GeoTiffTags read_geotiff_tags(const std::filesystem::path& path) {
  detail::TiffBytes f(path);
  char magic[2];
  f.bytes(0, magic, 2);
  if (magic[0] == 'I' && magic[1] == 'I')
    f.big_ = false;
  else if (magic[0] == 'M' && magic[1] == 'M')
    f.big_ = true;
  else
    throw make_error({f.path_}, "not a TIFF file (bad byte-order mark)");
  const auto version = f.get<std::uint16_t>(2);
  const bool bigtiff = version == 43;
  if (version != 42 && !bigtiff) throw make_error({f.path_}, "not a TIFF file (version " + value_text(version) + ")");
  const std::uint64_t ifd = bigtiff ? f.get<std::uint64_t>(8) : f.get<std::uint32_t>(4);
  const std::uint64_t count = bigtiff ? f.get<std::uint64_t>(ifd) : f.get<std::uint16_t>(ifd);
  const std::uint64_t first = ifd + (bigtiff ? 8 : 2), entry_size = bigtiff ? 20 : 12, inline_size = bigtiff ? 8 : 4;
  GeoTiffTags tags;
  for (std::uint64_t e = 0; e < count; ++e) {
    const std::uint64_t at = first + e * entry_size;
    const auto tag = f.get<std::uint16_t>(at);
    const auto type = f.get<std::uint16_t>(at + 2);
    const std::uint64_t n = bigtiff ? f.get<std::uint64_t>(at + 4) : f.get<std::uint32_t>(at + 4);
    const std::uint64_t value_at = at + (bigtiff ? 12 : 8);
    static constexpr int type_size[] = {0, 1, 1, 2, 4, 8, 1, 1, 2, 4, 8, 4, 8, 4, 0, 0, 8, 8, 8};
    const int ts = type < 19 ? type_size[type] : 0;
    if (ts == 0) continue;
    const std::uint64_t data = n * static_cast<std::uint64_t>(ts) <= inline_size
                                   ? value_at
                                   : (bigtiff ? f.get<std::uint64_t>(value_at) : f.get<std::uint32_t>(value_at));
    auto integer = [&](std::uint64_t i) -> std::uint64_t {
      if (type == 3) return f.get<std::uint16_t>(data + 2 * i);
      if (type == 4) return f.get<std::uint32_t>(data + 4 * i);
      if (type == 16) return f.get<std::uint64_t>(data + 8 * i);
      throw make_error({f.path_, 0, "tag " + value_text(tag)}, "expected an integer type", value_text(type));
    };
    auto doubles = [&](std::vector<double>& out) {
      if (type != 12)
        throw make_error({f.path_, 0, "tag " + value_text(tag)}, "expected DOUBLE values (type 12)", value_text(type));
      if (n > 1u << 20)
        throw make_error({f.path_, 0, "tag " + value_text(tag)}, "implausible value count", value_text(n));
      out.resize(n);
      for (std::uint64_t i = 0; i < n; ++i) out[i] = f.get<double>(data + 8 * i);
    };
    if (tag == 256)
      tags.width = static_cast<std::uint32_t>(integer(0));
    else if (tag == 257)
      tags.height = static_cast<std::uint32_t>(integer(0));
    else if (tag == 33550)
      doubles(tags.model_pixel_scale);
    else if (tag == 33922)
      doubles(tags.model_tiepoint);
    else if (tag == 34264)
      doubles(tags.model_transformation);
    else if (tag == 34735 && type == 3 && n >= 4) {  // header (4 shorts), then keys of 4 shorts
      const std::uint64_t keys = f.get<std::uint16_t>(data + 6);
      for (std::uint64_t k = 0; k < keys && 4 + 4 * k + 3 < n; ++k) {
        const std::uint64_t base = data + 2 * (4 + 4 * k);
        if (f.get<std::uint16_t>(base) == 1025 && f.get<std::uint16_t>(base + 2) == 0)  // GTRasterTypeGeoKey, inline
          tags.raster_is_point = f.get<std::uint16_t>(base + 6) == 2;
      }
    }
  }
  return tags;
}

}  // namespace geotrack::geo
