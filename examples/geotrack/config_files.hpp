// SPDX-License-Identifier: MIT
/// @file The small files the geotrack program reads itself (not through a library reader): batch
/// manifests, the registration key files of `register`, the Ultralytics-style tracker YAML of
/// `track` and the probe-vehicle reference CSV of `compare-probe`. In a header so that the fuzz
/// harnesses (tests/fuzz/) reach them too.
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/types.hpp"
#include "geotrack/io/text.hpp"
#include "geotrack/registration/config.hpp"

namespace geotrack::cli {

/// One video of a batch manifest: its path (relative paths resolved against the manifest's
/// folder) and where it was listed.
struct ManifestEntry {
  std::filesystem::path video;
  SourceLocation where;
};

/// Reads a manifest: one video path per line, '#' comments and blank lines skipped, order kept.
/// @throws Error naming the file when it cannot be read.
[[nodiscard]] inline std::vector<ManifestEntry> read_manifest(const std::filesystem::path& input) {
  std::vector<ManifestEntry> out;
  io::LineReader r(input);
  std::string_view line;
  while (r.next(line)) {
    const auto t = io::trim(line);
    if (t.empty() || t.front() == '#') continue;
    std::filesystem::path p{std::string(t)};
    if (p.is_relative()) p = input.parent_path() / p;
    out.push_back({p, r.where("video")});
  }
  return out;
}

/// Applies a YAML or JSON mapping of registration keys (registration/config.hpp's set_config_value).
/// @throws Error naming the file, line and key.
inline void apply_registration_config_file(registration::RegistrationConfig& c, const std::string& path) {
  if (!std::filesystem::exists(path)) throw make_error({path, 0, ""}, "configuration file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw make_error({path, e.mark.line + 1, ""}, std::string("cannot parse the configuration: ") + e.msg);
  }
  if (root.IsNull()) return;
  if (!root.IsMap()) throw make_error({path, 0, ""}, "the configuration must be a mapping of registration keys");
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw make_error({path, kv.first.Mark().line + 1, ""}, "a key must be a plain name");
    const std::string key = kv.first.as<std::string>();
    if (!kv.second.IsScalar())
      throw make_error({path, kv.second.Mark().line + 1, key}, "expected a single value");
    registration::set_config_value(c, key, kv.second.Scalar(), {path, kv.second.Mark().line + 1, ""});
  }
}

/// Applies the keys of an Ultralytics-style tracker YAML (botsort.yaml / bytetrack.yaml) to `a`
/// (fields `tracker`, `gmc`, `opt`), except the keys in `given` (set on the command line).
/// @throws Error naming the file and key.
template <class TArgs>
void apply_tracker_config_file(const std::string& path, TArgs& a, const std::set<std::string>& given) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw make_error({path}, std::string("cannot read YAML: ") + e.what());
  }
  if (!root.IsMap() && !root.IsNull()) throw make_error({path}, "a tracker configuration must be a mapping of keys");
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw make_error({path, kv.first.Mark().line + 1, ""}, "a key must be a plain name");
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    const auto num = [&](double& dst) {
      if (!given.count(key)) dst = v.as<double>();
    };
    try {
      if (key == "tracker_type") {
        if (!given.count("tracker")) a.tracker = v.as<std::string>();
      } else if (key == "track_high_thresh") num(a.opt.track_high_thresh);
      else if (key == "track_low_thresh") num(a.opt.track_low_thresh);
      else if (key == "new_track_thresh") num(a.opt.new_track_thresh);
      else if (key == "match_thresh") num(a.opt.match_thresh);
      else if (key == "frame_rate") num(a.opt.frame_rate);
      else if (key == "track_buffer") {
        if (!given.count(key)) a.opt.track_buffer = v.as<int>();
      } else if (key == "fuse_score") a.opt.fuse_score = v.as<bool>();
      else if (key == "update_on_empty_frame") {
        if (!given.count(key)) a.opt.update_on_empty_frame = v.as<bool>();
      } else if (key == "gmc_method") {
        if (!given.count("gmc")) {
          const std::string m = v.as<std::string>();
          a.gmc = (m == "sparseOptFlow" || m == "sparse") ? "sparse" : (m == "none" || m == "None") ? "none" : m;
        }
      } else if (key == "proximity_thresh" || key == "appearance_thresh" || key == "with_reid") {
        if (key == "with_reid" && v.as<bool>()) throw make_error({path, 0, key}, "re-identification is not supported", "true");
      } else {
        throw make_error({path, 0, key}, "unknown tracker option");
      }
    } catch (const YAML::Exception& e) {
      throw make_error({path, 0, key}, std::string("bad value: ") + e.what());
    }
  }
}

/// Reference CSV with a header naming `x`, `y` (local CRS, m) and `speed` (km/h) columns
/// (Local_X / Local_Y / Vehicle_Speed are accepted too). @throws Error naming file, line and column.
inline void read_probe_reference(const std::string& path, std::vector<Vec2>& p, std::vector<double>& v) {
  io::LineReader r(path);
  std::string_view line;
  if (!r.next(line)) throw make_error({path}, "empty reference CSV");
  const auto h = io::split(line, ',');
  auto col = [&](std::initializer_list<std::string_view> names) {
    for (std::size_t i = 0; i < h.size(); ++i)
      for (auto n : names)
        if (h[i] == n) return i;
    throw make_error(r.where(std::string(*names.begin())), "reference CSV header lacks the column", line);
  };
  const std::size_t cx = col({"x", "Local_X"}), cy = col({"y", "Local_Y"}), cv = col({"speed", "Vehicle_Speed"});
  while (r.next(line)) {
    if (io::trim(line).empty()) continue;
    const auto f = io::split(line, ',');
    if (f.size() != h.size()) throw make_error(r.where(), "field count differs from the header");
    p.emplace_back(io::parse_double(f[cx], r.where("x")), io::parse_double(f[cy], r.where("y")));
    v.push_back(io::parse_double(f[cv], r.where("speed")));
  }
}

}  // namespace geotrack::cli
