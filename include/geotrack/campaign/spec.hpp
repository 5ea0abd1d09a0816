// SPDX-License-Identifier: MIT
/// @file Sweep specifications in the reference's JSON format (stabilo-optimize): an object whose
/// keys are parameters and whose values are lists of candidate values; a list element may be an
/// object of per-detector values (`{"orb": 2.0, "sift": 3}`), resolved by the combination's
/// `detector_name`. The Cartesian product is expanded in file order, the last key varying fastest
/// (the reference's `itertools.product`, which gives the run numbers of its RUNS.json).
#pragma once

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geotrack/core/error.hpp"
#include "geotrack/core/numeric.hpp"
#include "geotrack/core/text.hpp"

namespace geotrack::campaign {

using Json = nlohmann::ordered_json;

/// The registration parameters of one combination, typed (names as in the reference's JSON).
struct RegistrationParams {
  std::string detector_name = "orb";               ///< orb, sift, rsift, brisk, kaze, akaze
  std::string matcher_name = "bf";                 ///< bf, flann
  std::string filter_type = "ratio";               ///< ratio, none, distance
  std::string transformation_type = "projective";  ///< projective, affine, similarity
  bool clahe = false;
  double downsample_ratio = 0.5;  ///< (0, 1]
  int max_features = 2000;        ///< K per frame
  double ref_multiplier = 2.0;    ///< K_ref = round(multiplier * K)
  bool mask_use = true;
  double filter_ratio = 0.9;               ///< ratio-test / distance-filter ratio
  int ransac_method = 38;                  ///< cv::findHomography legacy method code
  double ransac_epipolar_threshold = 2.0;  ///< reprojection threshold (px)
  int ransac_max_iter = 5000;
  double ransac_confidence = 0.999999;
  bool gpu = false;  ///< accepted for compatibility; must be false
};

/// Whether two parameter sets detect the same features on a frame (same detector, CLAHE,
/// resize ratio, K and mask use); they may differ in the reference's K_ref, matching, filtering
/// and the robust fit.
[[nodiscard]] inline bool same_detection(const RegistrationParams& a, const RegistrationParams& b) noexcept {
  return a.detector_name == b.detector_name && a.clahe == b.clahe && a.downsample_ratio == b.downsample_ratio &&
         a.max_features == b.max_features && a.mask_use == b.mask_use;
}

/// Whether two combinations compute the same reference features (the same detection with the
/// same K_ref = max_features x ref_multiplier).
[[nodiscard]] inline bool same_reference(const RegistrationParams& a, const RegistrationParams& b) noexcept {
  return same_detection(a, b) && a.ref_multiplier == b.ref_multiplier;
}

/// One expanded combination: run number (1-based), campaign settings and registration parameters.
struct Combination {
  int run = 0;             ///< 1-based index in the expansion (the reference's run number)
  int trials = 100;        ///< N trials per scene
  std::uint32_t seed = 0;  ///< generator seed of the run
  RegistrationParams reg;
  Json params;  ///< the registration parameters as JSON (the output's `params`)
};

/// Every key the reference's specification may hold, in its canonical order.
inline const std::vector<std::string>& spec_keys() {
  static const std::vector<std::string> k = {"N",
                                             "seed",
                                             "detector_name",
                                             "matcher_name",
                                             "filter_type",
                                             "transformation_type",
                                             "clahe",
                                             "downsample_ratio",
                                             "max_features",
                                             "ref_multiplier",
                                             "mask_use",
                                             "filter_ratio",
                                             "ransac_method",
                                             "ransac_epipolar_threshold",
                                             "ransac_max_iter",
                                             "ransac_confidence",
                                             "gpu"};
  return k;
}

namespace detail {

inline Error spec_error(const std::string& file, const std::string& field, const std::string& what,
                        const Json& value = Json()) {
  return make_error({file, 0, field}, what, value.is_null() ? std::string() : value.dump());
}

inline double get_number(const std::string& file, const std::string& key, const Json& v) {
  if (!v.is_number()) throw spec_error(file, key, "expected a number", v);
  return v.get<double>();
}
inline int get_int(const std::string& file, const std::string& key, const Json& v) {
  if (!v.is_number_integer() && !(v.is_number_float() && v.get<double>() == std::floor(v.get<double>())))
    throw spec_error(file, key, "expected an integer", v);
  const double d = v.get<double>();
  if (!(std::abs(d) <= 2147483647.0)) throw spec_error(file, key, "integer out of range", v);
  return static_cast<int>(d);
}
inline bool get_bool(const std::string& file, const std::string& key, const Json& v) {
  if (!v.is_boolean()) throw spec_error(file, key, "expected true or false", v);
  return v.get<bool>();
}
inline std::string get_string(const std::string& file, const std::string& key, const Json& v) {
  if (!v.is_string()) throw spec_error(file, key, "expected a string", v);
  return v.get<std::string>();
}

/// Fills typed fields from a resolved combination and checks ranges and names.
inline void fill_params(const std::string& file, const Json& c, Combination& out) {
  RegistrationParams& r = out.reg;
  for (const auto& [key, v] : c.items()) {
    if (key == "N") {
      out.trials = get_int(file, key, v);
      if (out.trials < 1) throw spec_error(file, key, "must be >= 1", v);
    } else if (key == "seed") {
      const double s = get_number(file, key, v);
      if (s < 0 || s > 4294967295.0 || s != std::floor(s))
        throw spec_error(file, key, "must be an integer in [0, 2^32)", v);
      out.seed = static_cast<std::uint32_t>(s);
    } else if (key == "detector_name") {
      r.detector_name = get_string(file, key, v);
      static const char* ok[] = {"orb", "sift", "rsift", "brisk", "kaze", "akaze"};
      if (std::find(std::begin(ok), std::end(ok), r.detector_name) == std::end(ok))
        throw spec_error(file, key, "unknown detector (orb, sift, rsift, brisk, kaze, akaze)", v);
    } else if (key == "matcher_name") {
      r.matcher_name = get_string(file, key, v);
      if (r.matcher_name != "bf" && r.matcher_name != "flann")
        throw spec_error(file, key, "unknown matcher (bf, flann)", v);
    } else if (key == "filter_type") {
      r.filter_type = get_string(file, key, v);
      if (r.filter_type != "ratio" && r.filter_type != "none" && r.filter_type != "distance")
        throw spec_error(file, key, "unknown filter (ratio, none, distance)", v);
    } else if (key == "transformation_type") {
      r.transformation_type = get_string(file, key, v);
      if (r.transformation_type != "projective" && r.transformation_type != "affine" &&
          r.transformation_type != "similarity")
        throw spec_error(file, key, "unknown transformation (projective, affine, similarity)", v);
    } else if (key == "clahe") {
      r.clahe = get_bool(file, key, v);
    } else if (key == "downsample_ratio") {
      r.downsample_ratio = get_number(file, key, v);
      if (!(r.downsample_ratio > 0 && r.downsample_ratio <= 1)) throw spec_error(file, key, "must be in (0, 1]", v);
    } else if (key == "max_features") {
      r.max_features = get_int(file, key, v);
      if (r.max_features < 1) throw spec_error(file, key, "must be >= 1", v);
    } else if (key == "ref_multiplier") {
      r.ref_multiplier = get_number(file, key, v);
      if (!(r.ref_multiplier > 0)) throw spec_error(file, key, "must be > 0", v);
    } else if (key == "mask_use") {
      r.mask_use = get_bool(file, key, v);
    } else if (key == "filter_ratio") {
      r.filter_ratio = get_number(file, key, v);
      if (!(r.filter_ratio > 0 && r.filter_ratio <= 1)) throw spec_error(file, key, "must be in (0, 1]", v);
    } else if (key == "ransac_method") {
      r.ransac_method = get_int(file, key, v);
    } else if (key == "ransac_epipolar_threshold") {
      r.ransac_epipolar_threshold = get_number(file, key, v);
      if (!(r.ransac_epipolar_threshold > 0)) throw spec_error(file, key, "must be > 0 px", v);
    } else if (key == "ransac_max_iter") {
      r.ransac_max_iter = get_int(file, key, v);
      if (r.ransac_max_iter < 1) throw spec_error(file, key, "must be >= 1", v);
    } else if (key == "ransac_confidence") {
      r.ransac_confidence = get_number(file, key, v);
      if (!(r.ransac_confidence > 0 && r.ransac_confidence < 1)) throw spec_error(file, key, "must be in (0, 1)", v);
    } else if (key == "gpu") {
      r.gpu = get_bool(file, key, v);
      if (r.gpu) throw spec_error(file, key, "GPU registration is not available in geotrack; use false", v);
    }
  }
}

}  // namespace detail

/// Most combinations a specification may expand to (every one is kept in memory and listed in
/// RUNS.json; at ~1 s per combination and scene this is already weeks of computing).
inline constexpr std::size_t kMaxSpecCombinations = 100000;

/// Expands a parsed specification. `file` labels error messages.
/// @throws Error naming the file, key and value for: a top level that is not an object, an unknown
/// key, a value that is not a non-empty list, a per-detector object without the combination's
/// detector, a value of the wrong type or out of range; and naming the count when the product has
/// more than `max_combinations` combinations (the reference's comprehensive grid has 550 502 400).
[[nodiscard]] inline std::vector<Combination> expand_spec(const Json& spec, const std::string& file = "spec",
                                                          std::size_t max_combinations = kMaxSpecCombinations) {
  if (!spec.is_object()) throw detail::spec_error(file, "", "a sweep specification must be a JSON object");
  const auto& known = spec_keys();
  std::vector<std::pair<std::string, const Json*>> axes;
  for (const auto& [key, v] : spec.items()) {
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw detail::spec_error(file, key, "unknown parameter");
    if (!v.is_array() || v.empty()) throw detail::spec_error(file, key, "expected a non-empty list of values", v);
    axes.emplace_back(key, &v);
  }
  double count = 1;  // in double: the product of a hostile file overflows any integer
  for (const auto& a : axes) count *= static_cast<double>(a.second->size());
  if (count > static_cast<double>(max_combinations))
    throw detail::spec_error(file, "",
                             "the specification expands to " +
                                 (count < 9e18 ? std::to_string(static_cast<long long>(count)) : python_repr(count)) +
                                 " combinations, more than " + std::to_string(max_combinations) +
                                 " (split it into smaller specifications)");
  std::vector<Combination> out;
  std::vector<std::size_t> idx(axes.size(), 0);
  int run = 0;
  while (true) {
    Json raw = Json::object();
    for (std::size_t a = 0; a < axes.size(); ++a) raw[axes[a].first] = (*axes[a].second)[idx[a]];
    // Resolve per-detector objects.
    const std::string det = raw.contains("detector_name") && raw["detector_name"].is_string()
                                ? raw["detector_name"].get<std::string>()
                                : std::string("orb");
    for (auto& [key, v] : raw.items()) {
      if (!v.is_object()) continue;
      if (key == "detector_name") throw detail::spec_error(file, key, "detector_name cannot be an object", v);
      if (!v.contains(det)) throw detail::spec_error(file, key, "per-detector values lack detector '" + det + "'", v);
      Json resolved = v[det];
      v = resolved;
    }
    Combination c;
    c.run = ++run;
    detail::fill_params(file, raw, c);
    c.params = Json::object();
    for (const auto& [key, v] : raw.items())
      if (key != "N" && key != "seed") c.params[key] = v;
    out.push_back(std::move(c));
    std::size_t a = axes.size();
    while (a > 0) {
      --a;
      if (++idx[a] < axes[a].second->size()) break;
      idx[a] = 0;
      if (a == 0) return out;
    }
    if (axes.empty()) return out;
  }
}

/// Reads and expands a specification file. @throws Error naming the file for unreadable or
/// malformed JSON (with the parser's position) and for every case of expand_spec.
[[nodiscard]] inline std::vector<Combination> load_spec(const std::filesystem::path& path,
                                                        std::size_t max_combinations = kMaxSpecCombinations) {
  const std::string text = io::read_file(path);
  Json spec;
  try {
    spec = Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for numbers such as 1e999
    throw make_error({path.string()}, std::string("malformed JSON: ") + e.what());
  }
  return expand_spec(spec, path.string(), max_combinations);
}

}  // namespace geotrack::campaign
